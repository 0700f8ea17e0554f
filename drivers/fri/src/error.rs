//! Typed failures of the FRI codec and of the link. A datagram from the wire is untrusted: each
//! way it can be wrong is its own variant, saying which field and what it held.

/// Why a datagram was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DecodeError {
    /// FRI rejects a datagram whose length is not exactly the expected size.
    #[error("{datagram} datagram of {found} bytes: FRI's is exactly {expected}")]
    Length {
        /// `"measurement"` or `"command"`.
        datagram: &'static str,
        /// Bytes received.
        found: usize,
        /// The datagram's size.
        expected: usize,
    },
    /// The header's `packetSize` disagrees with the datagram's size.
    #[error("{datagram} datagram: header packetSize {field}, but the datagram is {expected} bytes")]
    PacketSize {
        /// `"measurement"` or `"command"`.
        datagram: &'static str,
        /// The header's value.
        field: u16,
        /// The datagram's size.
        expected: usize,
    },
    /// The header's `datagramId` is not this datagram's.
    #[error("{datagram} datagram: datagramId {found:#06x}, expected {expected:#06x}")]
    DatagramId {
        /// `"measurement"` or `"command"`.
        datagram: &'static str,
        /// The header's value.
        found: u16,
        /// The id this datagram must carry.
        expected: u16,
    },
    /// An enumerated field holds a value the protocol does not define.
    #[error("measurement datagram: {field} at byte {offset} is {value}, not a defined value")]
    Enum {
        /// The field's name in FRI's structs (`"intf.state"`, `"robot.control"`, ...).
        field: &'static str,
        /// Its byte offset.
        offset: usize,
        /// What it held (as the signed 16-bit value FRI's enums are).
        value: i16,
    },
}
