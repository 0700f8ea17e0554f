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
        /// Which device refused the command (`"arm"`, `"pan-tilt"`, ...).
        device: &'static str,
        /// Zero-based joint or axis index (arm 0-6 from the base; pan-tilt 0 pan, 1 tilt).
        joint: usize,
        /// The offending commanded value, in the unit of `what` (rad, rad/s or rad/s²).
        value: f64,
        /// Magnitude of the bound that was exceeded, same unit as `value`.
        limit: f64,
        /// The quantity that was out of range: `"position"`, `"velocity"` or `"acceleration"`.
        what: &'static str,
    },
    /// The device stopped itself (e.g. the arm controller braked after a limit violation) and
    /// refuses commands until it is recovered.
    #[error("{device} is in a fault state: {reason}")]
    Faulted {
        /// Which device is faulted (e.g. `"arm"`).
        device: &'static str,
        /// Why it stopped, usually the text of the error that stopped it.
        reason: String,
    },
    /// No answer from the device in time (lost datagrams, a frame that never came).
    #[error("{device}: timed out after {after:?} waiting for {what}")]
    Timeout {
        /// Which device did not answer (`"camera"`, `"hand"`, ...).
        device: &'static str,
        /// What was awaited, phrased to follow "waiting for" (e.g. `"a frame"`).
        what: &'static str,
        /// How long the caller waited before giving up, on the device's clock.
        after: Duration,
    },
    /// The link to the device is gone.
    #[error("{device}: connection lost: {reason}")]
    ConnectionLost {
        /// Which device the link was to.
        device: &'static str,
        /// What the transport reported when the link went down.
        reason: String,
    },
    /// A command that does not make sense (NaN, negative force limit, wrong size).
    #[error("{device}: invalid command: {reason}")]
    InvalidCommand {
        /// Which device rejected the command.
        device: &'static str,
        /// What is wrong with it, with the offending value.
        reason: String,
    },
}
