//! Typed motion errors. A bad goal (NaN, a negative speed) is refused where it is handed in, so
//! the control loop itself never sees it and never panics; a hardware fault comes back as the
//! driver's error.

use rosie_drivers::DriverError;
use rosie_drivers::ik::IkError;

/// What can go wrong configuring or running the arm's motion controller.
///
/// A bad goal (NaN, a negative speed) is refused where it is handed in, so the control loop
/// itself never sees it and never panics; a hardware fault comes back as the driver's error.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MotionError {
    /// A pose, point or vector handed to the controller has a NaN or infinite component.
    #[error("{what} is not finite")]
    NotFinite {
        /// What was handed in (e.g. "goal position").
        what: &'static str,
    },
    /// A gain, speed, radius or tolerance outside its meaningful range.
    #[error("invalid {what}: {reason}")]
    InvalidParameter {
        /// The parameter.
        what: &'static str,
        /// Why its value was refused.
        reason: String,
    },
    /// More repellers than the controller handles in one cycle.
    #[error("{count} {what} repellers given, at most {max} are supported")]
    TooManyRepellers {
        /// Which kind ("planar" or "spherical").
        what: &'static str,
        /// How many were given.
        count: usize,
        /// The most of one kind: [`MAX_REPELLERS`](crate::motion::MAX_REPELLERS).
        max: usize,
    },
    /// The inverse kinematics refused its input or could not factorise its equations.
    #[error(transparent)]
    Ik(#[from] IkError),
    /// The arm refused a command or stopped answering.
    #[error(transparent)]
    Arm(#[from] DriverError),
}

/// `Err(NotFinite)` unless every value is finite.
pub(crate) fn finite<'a>(
    what: &'static str,
    values: impl IntoIterator<Item = &'a f64>,
) -> Result<(), MotionError> {
    if values.into_iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(MotionError::NotFinite { what })
    }
}

/// `Err(InvalidParameter)` unless `value` is finite and `> 0`.
pub(crate) fn positive(what: &'static str, value: f64) -> Result<(), MotionError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(MotionError::InvalidParameter {
            what,
            reason: format!("{value} is not a finite positive number"),
        })
    }
}
