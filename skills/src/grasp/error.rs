//! Why no grasp came out.

/// A grasp planning failure.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GraspError {
    #[error("the target's {what} is not finite")]
    NotFinite { what: &'static str },
    #[error("invalid grasp setting `{field}`: {reason}")]
    BadConfig { field: &'static str, reason: String },
    #[error("no reachable grasp among {checked} candidates (best cost {best_cost:.3})")]
    Unreachable { checked: usize, best_cost: f64 },
}
