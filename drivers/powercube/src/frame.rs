//! One frame of the PowerCube RS-232 protocol: the two header bytes, up to eight data bytes and
//! the block check character, between STX and ETX, with the control bytes escaped.
//!
//! The serial line carries exactly what a CAN frame of the same protocol carries (a module id and
//! at most eight data bytes), so a [`Frame`] is that pair plus the direction, and the byte-level
//! details live here and nowhere else:
//!
//! ```text
//! STX  H0  H1  D0 .. Dn-1  BCC  ETX        H0 = (id >> 3) | group,  H1 = ((id & 7) << 5) | n
//! ```
//!
//! - **group** in `H0` says who sent the frame: `0x04` host to module, `0x08` module to host.
//!   The reference host library (Schunk/Amtec libm5api, `RS232Device.cpp`, `RSID_SENDDAT 0x04` /
//!   `RSID_RECVDAT 0x08`) writes `0x04` and accepts a frame as a module's answer when `H0 & 0x08`
//!   is set; it then files it under the CAN acknowledge identifier `0x0A0 + id`. So the ack form
//!   of the first header byte is `(id >> 3) | 8`: module 12 answers with `0x09`, where the host
//!   wrote `0x05`. The module id is 5 bits (0..=31), rebuilt as `((H0 & 3) << 3) | (H1 >> 5)`.
//! - **n** is the data length, 0..=8 (a CAN payload). The host side packs it into the low five
//!   bits of `H1`; we read the same five bits and refuse more than eight.
//! - **BCC**: libm5api sums the two header bytes and the data bytes into a 16-bit sum `s` and
//!   sends the low byte of `s + (s >> 8)`. That is our reading of the hardware notes' "BCC = id +
//!   sum(data), then bcc += bcc >> 8": "id" is the two id bytes `H0 H1` as sent (which also carry
//!   the length), not the bare module number. (An older third-party driver adds the bare module
//!   number in 8-bit arithmetic instead, where the `>> 8` step can never matter; we follow the
//!   vendor's library.) The reference library does not check the BCC of what it receives; we
//!   check it with the same rule, so a real module computing it differently shows up as
//!   [`FrameError::Checksum`] naming both values.
//! - **Escaping**: every byte between STX and ETX (header, data and BCC) that is `0x02`, `0x03`
//!   or `0x10` is sent as `0x10` followed by the byte plus `0x80` (`0x82`, `0x83`, `0x90`), so a
//!   bare STX or ETX only ever marks a frame boundary.
//!
//! Frames are at most 11 bytes before escaping; nothing here allocates more than that per frame.

use std::fmt;

pub use crate::decoder::FrameDecoder;
use crate::module_id::ModuleId;

/// Start of a frame.
pub const STX: u8 = 0x02;
/// End of a frame.
pub const ETX: u8 = 0x03;
/// Escape: the next byte is a control byte plus `0x80`.
pub const DLE: u8 = 0x10;
/// Most data bytes in one frame (a CAN payload).
pub const MAX_DATA: usize = 8;
/// Most bytes between STX and ETX once escapes are undone: two header bytes, data, BCC.
pub const MAX_UNESCAPED: usize = 2 + MAX_DATA + 1;
/// Most bytes of an encoded frame on the wire: STX, every inner byte escaped, ETX.
pub const MAX_ENCODED: usize = 2 + 2 * MAX_UNESCAPED;

/// Group bits of the first header byte in a frame from the host to a module.
const GROUP_TO_MODULE: u8 = 0x04;
/// Group bits of the first header byte in a frame from a module to the host.
const GROUP_FROM_MODULE: u8 = 0x08;

/// Who sent a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// From the host (this driver) to a module: group bits `0x04`.
    ToModule,
    /// From a module to the host (its answer): group bits `0x08`.
    FromModule,
}

impl Direction {
    fn group(self) -> u8 {
        match self {
            Direction::ToModule => GROUP_TO_MODULE,
            Direction::FromModule => GROUP_FROM_MODULE,
        }
    }
}

/// Up to eight data bytes, stored inline.
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct Payload {
    bytes: [u8; MAX_DATA],
    len: u8,
}

impl Payload {
    /// The bytes, or an error when there are more than eight.
    pub fn new(data: &[u8]) -> Result<Self, FrameError> {
        let mut bytes = [0; MAX_DATA];
        let slot = bytes
            .get_mut(..data.len())
            .ok_or(FrameError::DataTooLong { len: data.len() })?;
        slot.copy_from_slice(data);
        // `data.len() <= 8` here, so the cast is exact.
        Ok(Payload {
            bytes,
            len: data.len() as u8,
        })
    }

    /// The first `len` bytes of `bytes` (`len` clamped to eight).
    pub(crate) fn from_array(bytes: [u8; MAX_DATA], len: usize) -> Self {
        Payload {
            bytes,
            len: len.min(MAX_DATA) as u8,
        }
    }

    /// The data bytes.
    pub fn as_slice(&self) -> &[u8] {
        // `len <= MAX_DATA` is an invariant of every constructor.
        self.bytes.get(..usize::from(self.len)).unwrap_or(&[])
    }
}

impl fmt::Debug for Payload {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:02x?}", self.as_slice())
    }
}

/// One frame: direction, module and data.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Frame {
    /// Who sent it.
    pub direction: Direction,
    /// The module it is addressed to, or that sent it.
    pub module: ModuleId,
    /// The data bytes (command byte first).
    pub payload: Payload,
}

impl Frame {
    /// The two header bytes.
    pub fn header(&self) -> [u8; 2] {
        let id = self.module.get();
        [
            (id >> 3) | self.direction.group(),
            ((id & 7) << 5) | self.payload.len,
        ]
    }

    /// The frame as sent on the wire: STX, escaped header, data and BCC, ETX.
    pub fn encode(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(MAX_ENCODED);
        self.encode_into(&mut out);
        out
    }

    /// Appends the frame as sent on the wire to `out`.
    pub fn encode_into(&self, out: &mut Vec<u8>) {
        let header = self.header();
        let data = self.payload.as_slice();
        out.push(STX);
        for &b in header
            .iter()
            .chain(data)
            .chain(std::iter::once(&bcc(header, data)))
        {
            if matches!(b, STX | ETX | DLE) {
                out.push(DLE);
                out.push(b | 0x80);
            } else {
                out.push(b);
            }
        }
        out.push(ETX);
    }

    /// Parses the unescaped bytes between STX and ETX (header, data, BCC).
    pub fn from_unescaped(bytes: &[u8]) -> Result<Frame, FrameError> {
        let (&h0, rest) = bytes.split_first().ok_or(FrameError::TooShort { len: 0 })?;
        let (&h1, rest) = rest
            .split_first()
            .ok_or(FrameError::TooShort { len: bytes.len() })?;
        let (&check, data) = rest
            .split_last()
            .ok_or(FrameError::TooShort { len: bytes.len() })?;
        let direction = match h0 & 0xFC {
            GROUP_TO_MODULE => Direction::ToModule,
            GROUP_FROM_MODULE => Direction::FromModule,
            _ => return Err(FrameError::Header { byte: h0 }),
        };
        let declared = usize::from(h1 & 0x1F);
        if declared > MAX_DATA {
            return Err(FrameError::DataTooLong { len: declared });
        }
        if declared != data.len() {
            return Err(FrameError::Length {
                declared,
                actual: data.len(),
            });
        }
        let module = ModuleId::from_bits(((h0 & 0x03) << 3) | (h1 >> 5));
        let computed = bcc([h0, h1], data);
        if computed != check {
            return Err(FrameError::Checksum {
                module: module.get(),
                received: check,
                computed,
            });
        }
        Ok(Frame {
            direction,
            module,
            payload: Payload::new(data)?,
        })
    }
}

/// The block check character over the two header bytes and the data: the 16-bit sum `s` of all
/// of them, then the low byte of `s + (s >> 8)`.
pub fn bcc(header: [u8; 2], data: &[u8]) -> u8 {
    // At most 10 bytes of at most 255: the sum fits 16 bits with room to spare.
    let sum: u16 = header
        .iter()
        .chain(data)
        .fold(0u16, |s, &b| s.wrapping_add(u16::from(b)));
    (sum.wrapping_add(sum >> 8) & 0xFF) as u8
}

/// What is wrong with a frame (or a module id), and where.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FrameError {
    /// More data bytes than a frame holds.
    #[error("{len} data bytes, at most 8 fit one frame")]
    DataTooLong {
        /// How many there were (or the header declared).
        len: usize,
    },
    /// Fewer than the three bytes (header and BCC) every frame has.
    #[error("frame of {len} bytes between STX and ETX, at least 3 (header, BCC) expected")]
    TooShort {
        /// Unescaped bytes between STX and ETX.
        len: usize,
    },
    /// More bytes before ETX than the longest frame has.
    #[error("no ETX after {limit} unescaped bytes: frame too long, dropped")]
    TooLong {
        /// The longest frame (11 unescaped bytes).
        limit: usize,
    },
    /// A new STX arrived before the frame's ETX.
    #[error("frame cut off by a new STX after {received} unescaped bytes")]
    Unterminated {
        /// Unescaped bytes received of the cut-off frame.
        received: usize,
    },
    /// An escape byte followed by something other than 0x82, 0x83 or 0x90.
    #[error(
        "escape 0x10 followed by 0x{byte:02x} at byte {offset} after STX (0x82, 0x83 or 0x90 expected)"
    )]
    Escape {
        /// The byte after the escape.
        byte: u8,
        /// Its position, counted in wire bytes after the STX.
        offset: usize,
    },
    /// The first header byte has neither the host's nor a module's group bits.
    #[error("header byte 0x{byte:02x}: neither a host (0x04) nor a module (0x08) frame")]
    Header {
        /// The first header byte.
        byte: u8,
    },
    /// The header's length field disagrees with the bytes received.
    #[error("header declares {declared} data bytes, frame has {actual}")]
    Length {
        /// Data length in the header.
        declared: usize,
        /// Data bytes actually between header and BCC.
        actual: usize,
    },
    /// The BCC does not match the frame.
    #[error(
        "BCC mismatch in a frame of module {module}: received 0x{received:02x}, computed 0x{computed:02x}"
    )]
    Checksum {
        /// The module id in the frame's header.
        module: u8,
        /// The BCC in the frame.
        received: u8,
        /// The BCC computed over its header and data.
        computed: u8,
    },
}
