//! A typed channel: what publishers hold.

use std::marker::PhantomData;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use crossbeam_queue::ArrayQueue;

use crate::encoding::Encoding;

/// A channel of messages of one encoding. Cloning is cheap; every clone publishes to the same
/// channel. [`Channel::log`] never blocks, never allocates and never encodes: it stamps the
/// message and moves it into the channel's own bounded lock-free queue, which the writer thread
/// drains; when the queue is full the message is dropped and counted ([`Channel::dropped`]).
pub struct Channel<E: Encoding> {
    pub(crate) id: u16,
    pub(crate) topic: Arc<str>,
    pub(crate) queue: Arc<ArrayQueue<(u64, E::Item)>>,
    pub(crate) epoch_ns: u64,
    pub(crate) dropped: Arc<AtomicU64>,
    pub(crate) _encoding: PhantomData<fn(E)>,
}

impl<E: Encoding> Clone for Channel<E> {
    fn clone(&self) -> Self {
        Self {
            id: self.id,
            topic: self.topic.clone(),
            queue: self.queue.clone(),
            epoch_ns: self.epoch_ns,
            dropped: self.dropped.clone(),
            _encoding: PhantomData,
        }
    }
}

impl<E: Encoding> std::fmt::Debug for Channel<E> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Channel")
            .field("topic", &self.topic)
            .field("id", &self.id)
            .finish()
    }
}

impl<E: Encoding> Channel<E> {
    /// Publish `item` stamped `at` on the run's clock (time since the run's epoch).
    pub fn log(&self, at: Duration, item: E::Item) {
        let time = self.unix_ns(at);
        if self.queue.push((time, item)).is_err() {
            self.dropped.fetch_add(1, Ordering::Relaxed);
        }
    }

    /// The recording's time of `at` on the run's clock: ns since 1970 (for a message's own
    /// timestamp field, which Foxglove reads beside the log time).
    pub fn unix_ns(&self, at: Duration) -> u64 {
        self.epoch_ns
            .saturating_add(u64::try_from(at.as_nanos()).unwrap_or(u64::MAX))
    }

    /// The channel's topic.
    pub fn topic(&self) -> &str {
        &self.topic
    }

    /// Messages waiting in the queue for the writer.
    pub fn queued(&self) -> usize {
        self.queue.len()
    }

    /// Messages dropped so far because the queue was full.
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }
}
