//! Why perception could not give an answer.

/// A perception failure: bad input or a scene without a supporting plane.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PerceptionError {
    #[error("the cloud claims {width} x {height} points but holds {len}")]
    SizeMismatch {
        width: usize,
        height: usize,
        len: usize,
    },
    #[error("the camera pose is not finite")]
    BadPose,
    #[error("invalid perception setting `{field}`: {reason}")]
    BadConfig { field: &'static str, reason: String },
    #[error(
        "no supporting plane: {valid} valid points, best horizontal candidate had {best_inliers} inliers (need {needed})"
    )]
    NoPlane {
        valid: usize,
        best_inliers: usize,
        needed: usize,
    },
}
