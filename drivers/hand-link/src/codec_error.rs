//! What can be wrong with a received datagram.
//!
//! The link runs over UDP on a shared network, so a datagram may be truncated, corrupted, sent by
//! another program, or speak another version of this protocol. Each of those is a distinct
//! variant naming the field and byte offset at fault, so a counter of rejected datagrams can be
//! explained from the last error alone, without a packet capture.

/// Why a datagram was rejected. Offsets are in bytes from the start of the datagram.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CodecError {
    /// The datagram is not the fixed size of its kind.
    #[error("{datagram} datagram of {actual} bytes, expected exactly {expected}")]
    WrongSize {
        /// Which datagram was being decoded (`"state"` or `"command"`).
        datagram: &'static str,
        /// The size this protocol version fixes for it.
        expected: usize,
        /// The size received.
        actual: usize,
    },
    /// The first four bytes are not the protocol's magic: not a datagram of this protocol.
    #[error(
        "bad magic {found:02x?} at offset 0, expected {expected:02x?} (not a hand-link datagram)"
    )]
    BadMagic {
        /// The four bytes found.
        found: [u8; 4],
        /// The magic this protocol uses.
        expected: [u8; 4],
    },
    /// A datagram of another version of this protocol.
    #[error("protocol version {found} at offset 4, this side speaks version {supported}")]
    UnsupportedVersion {
        /// The version in the datagram.
        found: u16,
        /// The one version this implementation speaks.
        supported: u16,
    },
    /// The CRC-32 at the end does not match the bytes before it: the datagram was corrupted.
    #[error(
        "CRC-32 mismatch at offset {offset}: datagram says {stored:#010x}, bytes give {computed:#010x}"
    )]
    CrcMismatch {
        /// Where the CRC is stored.
        offset: usize,
        /// The CRC in the datagram.
        stored: u32,
        /// The CRC of the bytes received.
        computed: u32,
    },
    /// A kind code the decoder does not accept (a command where a state was expected, or an
    /// unknown code).
    #[error("{datagram} datagram with kind {found:#06x} at offset 6, which it cannot carry")]
    UnexpectedKind {
        /// Which datagram was being decoded.
        datagram: &'static str,
        /// The kind code found.
        found: u16,
    },
    /// A float field holds NaN or an infinity.
    #[error("{field}[{index}] at offset {offset} is not finite (f32 bits {bits:#010x})")]
    NonFinite {
        /// The field (`"joint position"`, `"force limit"`, ...).
        field: &'static str,
        /// The element's index within the field (0 for a scalar).
        index: usize,
        /// Where the value is.
        offset: usize,
        /// The value found, as its IEEE-754 bits (so the error compares equal to itself even
        /// for a NaN).
        bits: u32,
    },
    /// Bits or bytes this version reserves (to be zero) are set.
    #[error("{field} at offset {offset} has reserved bits set: {value:#x}")]
    ReservedBits {
        /// The field holding them.
        field: &'static str,
        /// Where the field is.
        offset: usize,
        /// The offending bits (for a byte run, the first non-zero byte).
        value: u32,
    },
    /// Fewer bytes than a field needs. The decoders check the size first, so this means a bug in
    /// this crate's layout tables, reported rather than panicking.
    #[error("field at offset {offset} runs past the end of the datagram")]
    Truncated {
        /// Where the field starts.
        offset: usize,
    },
}
