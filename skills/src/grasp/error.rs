//! Why no grasp came out.

/// A grasp planning failure.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GraspError {
    /// An input to the planner is NaN or infinite, so no cost can be evaluated.
    #[error("the target's {what} is not finite")]
    NotFinite {
        /// Which input: `"mean or covariance"` of the target, or `"table height"`.
        what: &'static str,
    },
    /// A [`GraspConfig`](super::GraspConfig) value the search cannot work with.
    #[error("invalid grasp setting `{field}`: {reason}")]
    BadConfig {
        /// The offending `GraspConfig` field, as spelled in the config.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// No grasp encloses the object: it is wider than the open hand across every closing axis
    /// the search tried.
    #[error(
        "no grasp encloses the object: it is {width:.3} m across its narrowest closing axis, the open hand takes {opening:.3} m"
    )]
    TooWide {
        /// The object's narrowest width across a closing axis the search tried (m).
        width: f64,
        /// The widest object the open hand closes around (m).
        opening: f64,
    },
    /// Every candidate given to the reachability check was refused (or the check budget,
    /// `GraspConfig::max_reach_checks`, ran out first).
    #[error("no reachable grasp among {checked} candidates (best cost {best_cost:.3})")]
    Unreachable {
        /// How many candidates were given to the reachability (IK) check.
        checked: usize,
        /// The lowest total cost among the local minima found, reachable or not (infinite when
        /// there were none).
        best_cost: f64,
    },
}
