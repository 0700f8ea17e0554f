//! The frame every datagram shares: a 12-byte header (magic, version, kind, sequence) and a
//! trailing CRC-32, plus the little-endian field reader and writer the two datagrams are built
//! with.
//!
//! The checks run cheapest and most telling first: size (a datagram of the wrong kind or a
//! truncated one), magic (another program's datagram), version (a controller of another
//! generation), then the CRC (corruption), and only then the kind and the fields, so a
//! foreign or damaged datagram is rejected for the reason that explains it. Field access goes
//! through bounds-checked reads that return [`CodecError::Truncated`] instead of indexing, so no
//! input can panic the decoder even if a layout table here were wrong.

use crate::codec_error::CodecError;
use crate::sequence::Sequence;

/// The protocol's magic, the first four bytes of every datagram: ASCII `"HAND"`.
pub const MAGIC: [u8; 4] = *b"HAND";
/// The protocol version this crate speaks.
pub const VERSION: u16 = 1;
/// Header length: magic (4), version (u16), kind (u16), sequence (u32).
pub(crate) const HEADER_LEN: usize = 12;
/// Length of the trailing CRC-32.
pub(crate) const CRC_LEN: usize = 4;

/// The kind codes at offset 6.
pub(crate) mod kind {
    /// A state datagram (controller to remote).
    pub const STATE: u16 = 1;
    /// A move command (remote to controller).
    pub const MOVE: u16 = 2;
    /// A stop command.
    pub const STOP: u16 = 3;
    /// A no-op command, acknowledged like the others.
    pub const PING: u16 = 4;
}

/// CRC-32 (IEEE 802.3 polynomial, reflected, init and final xor 0xFFFFFFFF: the zlib/Ethernet
/// CRC) of `bytes`.
pub(crate) fn crc32(bytes: &[u8]) -> u32 {
    crc32fast::hash(bytes)
}

/// A datagram whose size, magic, version and CRC checked out: its kind, its sequence number and
/// a reader positioned after the header.
pub(crate) struct Opened<'a> {
    pub kind: u16,
    pub sequence: Sequence,
    pub fields: Reader<'a>,
}

/// Check the frame of a `size`-byte datagram named `datagram` (for messages).
pub(crate) fn open<'a>(
    bytes: &'a [u8],
    datagram: &'static str,
    size: usize,
) -> Result<Opened<'a>, CodecError> {
    if bytes.len() != size {
        return Err(CodecError::WrongSize {
            datagram,
            expected: size,
            actual: bytes.len(),
        });
    }
    let mut r = Reader::new(bytes);
    let magic = r.array4()?;
    if magic != MAGIC {
        return Err(CodecError::BadMagic {
            found: magic,
            expected: MAGIC,
        });
    }
    let version = r.u16()?;
    if version != VERSION {
        return Err(CodecError::UnsupportedVersion {
            found: version,
            supported: VERSION,
        });
    }
    let crc_at = size
        .checked_sub(CRC_LEN)
        .ok_or(CodecError::Truncated { offset: 0 })?;
    let body = bytes
        .get(..crc_at)
        .ok_or(CodecError::Truncated { offset: crc_at })?;
    let stored = Reader::at(bytes, crc_at).u32()?;
    let computed = crc32(body);
    if stored != computed {
        return Err(CodecError::CrcMismatch {
            offset: crc_at,
            stored,
            computed,
        });
    }
    let kind = r.u16()?;
    let sequence = Sequence::new(r.u32()?);
    Ok(Opened {
        kind,
        sequence,
        fields: Reader::at(body, HEADER_LEN),
    })
}

/// Little-endian reads from a datagram, each bounds-checked.
pub(crate) struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn new(bytes: &'a [u8]) -> Self {
        Self::at(bytes, 0)
    }

    fn at(bytes: &'a [u8], at: usize) -> Self {
        Self { bytes, at }
    }

    /// Offset of the next field.
    pub fn offset(&self) -> usize {
        self.at
    }

    fn take<const N: usize>(&mut self) -> Result<[u8; N], CodecError> {
        let offset = self.at;
        let end = offset
            .checked_add(N)
            .ok_or(CodecError::Truncated { offset })?;
        let field = self
            .bytes
            .get(offset..end)
            .and_then(|s| <[u8; N]>::try_from(s).ok())
            .ok_or(CodecError::Truncated { offset })?;
        self.at = end;
        Ok(field)
    }

    fn array4(&mut self) -> Result<[u8; 4], CodecError> {
        self.take::<4>()
    }

    pub fn u8(&mut self) -> Result<u8, CodecError> {
        Ok(u8::from_le_bytes(self.take()?))
    }

    pub fn u16(&mut self) -> Result<u16, CodecError> {
        Ok(u16::from_le_bytes(self.take()?))
    }

    pub fn u32(&mut self) -> Result<u32, CodecError> {
        Ok(u32::from_le_bytes(self.take()?))
    }

    pub fn u64(&mut self) -> Result<u64, CodecError> {
        Ok(u64::from_le_bytes(self.take()?))
    }

    /// A finite f32; NaN or an infinity is [`CodecError::NonFinite`] naming `field[index]`.
    pub fn finite_f32(&mut self, field: &'static str, index: usize) -> Result<f32, CodecError> {
        let offset = self.at;
        let v = f32::from_le_bytes(self.take()?);
        if v.is_finite() {
            Ok(v)
        } else {
            Err(CodecError::NonFinite {
                field,
                index,
                offset,
                bits: v.to_bits(),
            })
        }
    }

    /// `N` finite f32s.
    pub fn finite_f32s<const N: usize>(
        &mut self,
        field: &'static str,
    ) -> Result<[f32; N], CodecError> {
        let mut out = [0.0; N];
        for (i, v) in out.iter_mut().enumerate() {
            *v = self.finite_f32(field, i)?;
        }
        Ok(out)
    }

    /// `len` bytes that must all be zero (reserved, or the empty payload of a stop).
    pub fn zeros(&mut self, field: &'static str, len: usize) -> Result<(), CodecError> {
        for _ in 0..len {
            let offset = self.at;
            let b = self.u8()?;
            if b != 0 {
                return Err(CodecError::ReservedBits {
                    field,
                    offset,
                    value: u32::from(b),
                });
            }
        }
        Ok(())
    }
}

/// Little-endian writes into a datagram buffer of fixed size `N`, then the header's values and
/// the CRC. The layouts are constants sized to their buffers (the codec tests pin them byte by
/// byte), so a write past the end is a bug in this crate: it is dropped and caught by a debug
/// assertion rather than panicking a release build.
pub(crate) struct Writer<const N: usize> {
    buf: [u8; N],
    at: usize,
}

impl<const N: usize> Writer<N> {
    /// A buffer with the header of a `kind` datagram numbered `sequence` written.
    pub fn new(kind: u16, sequence: Sequence) -> Self {
        let mut w = Self { buf: [0; N], at: 0 };
        w.put(&MAGIC);
        w.u16(VERSION);
        w.u16(kind);
        w.u32(sequence.value());
        w
    }

    fn put(&mut self, bytes: &[u8]) {
        let end = self.at.saturating_add(bytes.len());
        match self.buf.get_mut(self.at..end) {
            Some(dst) => dst.copy_from_slice(bytes),
            None => debug_assert!(false, "layout writes past a {N}-byte datagram"),
        }
        self.at = end;
    }

    pub fn u8(&mut self, v: u8) {
        self.put(&[v]);
    }

    pub fn u16(&mut self, v: u16) {
        self.put(&v.to_le_bytes());
    }

    pub fn u32(&mut self, v: u32) {
        self.put(&v.to_le_bytes());
    }

    pub fn u64(&mut self, v: u64) {
        self.put(&v.to_le_bytes());
    }

    pub fn f32s(&mut self, vs: &[f32]) {
        for v in vs {
            self.put(&v.to_le_bytes());
        }
    }

    /// Skip `len` bytes, leaving them zero.
    pub fn zeros(&mut self, len: usize) {
        self.at = self.at.saturating_add(len);
    }

    /// The datagram with its CRC written in the last four bytes.
    pub fn seal(mut self) -> [u8; N] {
        debug_assert_eq!(
            self.at,
            N.saturating_sub(CRC_LEN),
            "layout does not fill the datagram"
        );
        let crc_at = N.saturating_sub(CRC_LEN);
        let crc = crc32(self.buf.get(..crc_at).unwrap_or(&[]));
        self.at = crc_at;
        self.u32(crc);
        self.buf
    }
}
