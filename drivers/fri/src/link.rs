//! What the remote counts about its link: every datagram that was refused, lost, late or out of
//! order. Atomics, so the loop thread counts without a lock and anyone holding a
//! [`LinkMonitor`] (a hardware check, a log) reads them while the arm runs.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

#[derive(Debug, Default)]
pub(crate) struct Counters {
    pub(crate) received: AtomicU64,
    pub(crate) rejected: AtomicU64,
    pub(crate) foreign: AtomicU64,
    pub(crate) out_of_order: AtomicU64,
    pub(crate) lost: AtomicU64,
    pub(crate) longest_loss: AtomicU64,
    pub(crate) answers_lost: AtomicU64,
    pub(crate) late_answers: AtomicU64,
    pub(crate) shaped: AtomicU64,
}

impl Counters {
    pub(crate) fn add(counter: &AtomicU64, n: u64) {
        counter.fetch_add(n, Ordering::Relaxed);
    }
}

/// A reader of a remote's link counters.
#[derive(Debug, Clone)]
pub struct LinkMonitor(pub(crate) Arc<Counters>);

/// The link's counters at one moment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct LinkReport {
    /// Measurements accepted.
    pub received: u64,
    /// Datagrams refused by the decoder (wrong size, id, enum values).
    pub rejected: u64,
    /// Datagrams from an address other than the controller's.
    pub foreign: u64,
    /// Measurements older than one already seen (reordered or duplicated), dropped.
    pub out_of_order: u64,
    /// Measurements that never came (gaps in the controller's counter).
    pub lost: u64,
    /// The longest run of measurements lost in a row.
    pub longest_loss: u64,
    /// Answers the controller did not receive (gaps in its reflected counter).
    pub answers_lost: u64,
    /// Measurements answered only at the next `read` (the cycle wrote nothing in time).
    pub late_answers: u64,
    /// Commands the safety check shortened to keep within the limits (after a lost answer).
    pub shaped: u64,
}

impl LinkMonitor {
    /// The counters now.
    pub fn report(&self) -> LinkReport {
        let c = &self.0;
        let r = |a: &AtomicU64| a.load(Ordering::Relaxed);
        LinkReport {
            received: r(&c.received),
            rejected: r(&c.rejected),
            foreign: r(&c.foreign),
            out_of_order: r(&c.out_of_order),
            lost: r(&c.lost),
            longest_loss: r(&c.longest_loss),
            answers_lost: r(&c.answers_lost),
            late_answers: r(&c.late_answers),
            shaped: r(&c.shaped),
        }
    }
}
