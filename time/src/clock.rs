//! The clock trait: `now` and a way to wait for a deadline, object-safe so one `Arc<dyn Clock>`
//! is shared by every part of a run.

use std::future::Future;
use std::pin::Pin;
use std::time::Duration;

/// A sleep future returned by [`Clock::sleep_until`].
pub type Sleep = Pin<Box<dyn Future<Output = ()> + Send>>;

/// A monotonic time source that can also wake a sleeper.
///
/// `now` is the time since the clock's epoch (the start of the run). Deadlines are on the same
/// scale, so a caller computes `clock.now() + timeout` and sleeps until it.
pub trait Clock: Send + Sync {
    /// Current time since the clock's epoch.
    fn now(&self) -> Duration;
    /// A future that completes once `now() >= deadline`; ready at once for a past deadline.
    fn sleep_until(&self, deadline: Duration) -> Sleep;
}
