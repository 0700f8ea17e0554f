//! Why an inverse-kinematics call refused its input. Unreachable is not among them: a pose the
//! arm cannot take is an answer ([`Reach::Unreachable`](super::Reach::Unreachable)), not an error.

/// A malformed input to the inverse kinematics, refused before any iteration runs.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IkError {
    /// A pose, joint vector or weight handed in has a NaN or infinite component.
    #[error("{what} is not finite")]
    NotFinite {
        /// What was handed in (e.g. "hand pose").
        what: &'static str,
    },
    /// A gain, threshold or tolerance outside its meaningful range.
    #[error("invalid {what}: {reason}")]
    InvalidParameter {
        /// The parameter.
        what: &'static str,
        /// Why its value was refused.
        reason: String,
    },
    /// The weighted normal equations could not be factorised (they are regularised, so this
    /// should not happen; it is reported instead of commanding garbage).
    #[error("inverse kinematics failed: {0}")]
    Singular(&'static str),
}

/// `Err(NotFinite)` unless every value is finite.
pub(crate) fn finite<'a>(
    what: &'static str,
    values: impl IntoIterator<Item = &'a f64>,
) -> Result<(), IkError> {
    if values.into_iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(IkError::NotFinite { what })
    }
}

/// `Err(InvalidParameter)` unless `value` is finite and `> 0`.
pub(crate) fn positive(what: &'static str, value: f64) -> Result<(), IkError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(IkError::InvalidParameter {
            what,
            reason: format!("{value} is not a finite positive number"),
        })
    }
}
