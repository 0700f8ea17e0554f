//! Why perception could not give an answer.

/// A perception failure: bad input or a scene without a supporting plane.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PerceptionError {
    /// The cloud's dimensions do not match its number of points.
    #[error("the cloud claims {width} x {height} points but holds {len}")]
    SizeMismatch {
        /// Claimed columns (points per row).
        width: usize,
        /// Claimed rows (1 for an unorganised cloud).
        height: usize,
        /// Points actually held.
        len: usize,
    },
    /// The cloud's confidences are not one per point.
    #[error("the cloud holds {points} points but {confidences} confidences")]
    ConfidenceMismatch {
        /// Points held.
        points: usize,
        /// Confidences held.
        confidences: usize,
    },
    /// The camera pose (optical frame in the robot base) has a NaN or infinite translation or
    /// rotation, so the points cannot be moved into the robot frame.
    #[error("the camera pose is not finite")]
    BadPose,
    /// A [`PerceptionConfig`](super::PerceptionConfig) value the pipeline cannot work with.
    #[error("invalid perception setting `{field}`: {reason}")]
    BadConfig {
        /// The offending `PerceptionConfig` field, as spelled in the config.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    #[error(
        "no supporting plane: {valid} valid points, best horizontal candidate had {best_inliers} inliers (need {needed})"
    )]
    /// RANSAC found no plane within the tilt limit with enough inliers: the table is out of view,
    /// too small in the frame or too steep.
    NoPlane {
        /// Points that passed the validity and jump-edge tests and were searched.
        valid: usize,
        /// Inliers of the best horizontal hypothesis after refinement (0 when no hypothesis
        /// passed the tilt test).
        best_inliers: usize,
        /// Inliers required (`PerceptionConfig::min_plane_inliers`).
        needed: usize,
    },
}
