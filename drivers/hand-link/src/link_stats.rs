//! What the link has seen, for diagnostics: datagrams are rejected silently on the hot path (a
//! corrupt datagram must not fail a caller that has a good reading from 2 ms ago), so the
//! counters and the last rejection are where a lossy or noisy link shows.

use crate::codec_error::CodecError;

/// Counters of a [`UdpHand`](crate::UdpHand)'s link since it was opened.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LinkStats {
    /// State datagrams accepted as the latest reading.
    pub received: u64,
    /// Datagrams from the controller that did not decode.
    pub corrupt: u64,
    /// Valid state datagrams ignored as duplicates or out of order.
    pub stale: u64,
    /// Datagrams from an address other than the controller's, ignored.
    pub foreign: u64,
    /// Times the controller's sequence jumped back beyond the reorder window: taken as a
    /// controller restart, and the new sequence accepted.
    pub controller_restarts: u64,
    /// Commands issued (move, stop, ping), each counted once.
    pub sent: u64,
    /// Re-sends of commands the controller had not acknowledged in time.
    pub resent: u64,
    /// Socket errors while receiving or re-sending.
    pub io_errors: u64,
    /// Why the last rejected datagram was rejected.
    pub last_rejection: Option<CodecError>,
}
