//! Wrapping u32 sequence numbers.
//!
//! Every datagram carries one, and both ends compare them to drop duplicates and datagrams that
//! arrive out of order. A u32 at 500 Hz wraps after about 99 days, which a long-running
//! controller reaches, so no comparison here is a plain `<`: "later" means "ahead by less than
//! half the number space" (serial-number arithmetic, as TCP compares its sequence numbers), and a
//! sequence far behind the last one seen is taken as the other end having restarted
//! ([`Sequence::is_stale_after`]), not as a datagram from two billion steps ago.

use std::fmt;

/// How far (in datagrams) a sequence number may lag the latest one seen and still count as a
/// late or duplicated datagram of the same session. Anything further behind is a restarted
/// sender: 1024 state datagrams are two seconds at 500 Hz, far longer than any datagram stays in
/// a network, and far shorter than the time a controller takes to restart.
pub const REORDER_WINDOW: u32 = 1024;

/// A datagram's sequence number. Wraps from `u32::MAX` to 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Sequence(u32);

impl Sequence {
    /// The sequence number `value`.
    pub const fn new(value: u32) -> Self {
        Self(value)
    }

    /// The number as it is on the wire.
    pub const fn value(self) -> u32 {
        self.0
    }

    /// The next number, wrapping.
    #[must_use]
    pub const fn next(self) -> Self {
        Self(self.0.wrapping_add(1))
    }

    /// How many steps `self` is ahead of `earlier` (negative when behind), in the wrapping sense:
    /// the result is in `i32::MIN..=i32::MAX`, so two numbers more than 2^31 apart compare the
    /// short way round.
    pub const fn since(self, earlier: Sequence) -> i32 {
        // Reinterpreting the wrapped difference as two's complement is exactly the serial-number
        // comparison; it cannot overflow.
        self.0.wrapping_sub(earlier.0) as i32
    }

    /// True when `self` comes strictly after `other`.
    pub const fn is_after(self, other: Sequence) -> bool {
        self.since(other) > 0
    }

    /// True when `self` lies in the wrapping range `first..=last` (which must be the short way
    /// from `first` forward to `last`).
    pub const fn is_within(self, first: Sequence, last: Sequence) -> bool {
        let span = last.0.wrapping_sub(first.0);
        self.0.wrapping_sub(first.0) <= span
    }

    /// True when a datagram numbered `self`, arriving after one numbered `latest`, is a duplicate
    /// or arrived out of order and should be ignored: it is not after `latest` but at most
    /// [`REORDER_WINDOW`] behind it. A number further behind means the sender restarted its
    /// count, and is accepted.
    pub const fn is_stale_after(self, latest: Sequence) -> bool {
        let behind = latest.0.wrapping_sub(self.0);
        behind <= REORDER_WINDOW
    }
}

/// A first sequence number for a new session of a sender: unpredictable, so that a restarted
/// remote does not mistake the acknowledgements of the previous session's commands (still in the
/// controller's state datagrams) for acknowledgements of its own, and a controller does not take
/// its first commands for late duplicates of the previous session's. Taken from the standard
/// library's per-process random hash keys; it needs no cryptographic quality.
pub(crate) fn session_start() -> Sequence {
    use std::hash::{BuildHasher, Hasher};
    let mut h = std::collections::hash_map::RandomState::new().build_hasher();
    h.write_u64(std::process::id().into());
    // Folding the 64-bit hash keeps all of its entropy in the 32 bits used.
    let x = h.finish();
    Sequence::new((x ^ (x >> 32)) as u32)
}

impl fmt::Display for Sequence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "#{}", self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comparisons_wrap_around_the_end_of_the_number_space() {
        let last = Sequence::new(u32::MAX);
        let first = last.next();
        assert_eq!(first, Sequence::new(0));
        assert!(first.is_after(last));
        assert!(!last.is_after(first));
        assert_eq!(first.since(last), 1);
        assert_eq!(last.since(first), -1);
        assert!(Sequence::new(2).is_within(Sequence::new(u32::MAX - 1), Sequence::new(5)));
        assert!(!Sequence::new(6).is_within(Sequence::new(u32::MAX - 1), Sequence::new(5)));
        assert!(
            !Sequence::new(u32::MAX - 2).is_within(Sequence::new(u32::MAX - 1), Sequence::new(5))
        );
    }

    #[test]
    fn duplicates_and_late_datagrams_are_stale_but_a_restart_is_not() {
        let latest = Sequence::new(3);
        assert!(latest.is_stale_after(latest), "a duplicate");
        assert!(
            Sequence::new(u32::MAX).is_stale_after(latest),
            "late, across the wrap"
        );
        assert!(!Sequence::new(4).is_stale_after(latest), "the next one");
        let restarted = Sequence::new(3u32.wrapping_sub(REORDER_WINDOW + 1));
        assert!(
            !restarted.is_stale_after(latest),
            "far behind: a restarted sender"
        );
    }
}
