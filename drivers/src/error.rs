//! Typed hardware faults. A fault is a value the skill sees as a failure (after the device has
//! been brought to a safe stop), never a panic.

use std::future::Future;
use std::pin::Pin;
use std::time::Duration;

/// A boxed, `Send` future returned by the async-friendly device methods. Boxed so that the device
/// traits stay object-safe (`Box<dyn Hand>`), `Send` so a tokio task can hold it.
pub type DriverFuture<'a, T> = Pin<Box<dyn Future<Output = Result<T, DriverError>> + Send + 'a>>;

/// What can go wrong talking to (or simulating) a device.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DriverError {
    /// A command would leave the allowed range of a joint or axis.
    #[error("{device}: joint {joint} command {value:.4} outside the limit ±{limit:.4} ({what})")]
    LimitViolation {
        device: &'static str,
        joint: usize,
        value: f64,
        limit: f64,
        what: &'static str,
    },
    /// The device stopped itself (e.g. the arm controller braked after a limit violation) and
    /// refuses commands until it is recovered.
    #[error("{device} is in a fault state: {reason}")]
    Faulted {
        device: &'static str,
        reason: String,
    },
    /// No answer from the device in time (lost datagrams, a frame that never came).
    #[error("{device}: timed out after {after:?} waiting for {what}")]
    Timeout {
        device: &'static str,
        what: &'static str,
        after: Duration,
    },
    /// The link to the device is gone.
    #[error("{device}: connection lost: {reason}")]
    ConnectionLost {
        device: &'static str,
        reason: String,
    },
    /// A command that does not make sense (NaN, negative force limit, wrong size).
    #[error("{device}: invalid command: {reason}")]
    InvalidCommand {
        device: &'static str,
        reason: String,
    },
}
