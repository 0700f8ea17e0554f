//! The grasp parameters of the seed paper (Fig. 6), with the paper's names.

use std::f64::consts::FRAC_PI_2;

use serde::{Deserialize, Serialize};

/// One grasp, as the paper parametrises it (Fig. 6), with the paper's names.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GraspParams {
    /// alpha: the approach angle out of the table plane ("influences the steepness of the
    /// grasp"). Eq. (6) leaves two values for an upright object: 0 (from the side) and pi/2
    /// (from the top).
    pub alpha: f64,
    /// beta: the hand's rotation about the table normal ("influences the direction of the
    /// grasp"), in [-pi/2, 3pi/2): the whole turn, although eq. (8)'s symmetry of the Gaussian
    /// would halve it, because the hand, the neighbours and the arm are not symmetric. beta and
    /// beta + pi are twins: for a top grasp the same pinch line with thumb and fingers swapped,
    /// for a side grasp the approach from the opposite side. Measured in the planning frame,
    /// whose y axis points to where the hand comes from (the robot's side).
    pub beta: f64,
    /// delta: the distance from the hand centre to the object centre along the approach
    /// ("defines the final distance between hand center and the object center").
    pub delta: f64,
}

impl GraspParams {
    /// A side grasp (alpha = 0).
    pub fn is_side(&self) -> bool {
        self.alpha.abs() < 1e-9
    }

    /// A top grasp (alpha = pi/2).
    pub fn is_top(&self) -> bool {
        (self.alpha - FRAC_PI_2).abs() < 1e-9
    }
}

/// beta wrapped into [-pi/2, pi/2).
pub fn wrap_beta(beta: f64) -> f64 {
    let pi = std::f64::consts::PI;
    (beta + FRAC_PI_2).rem_euclid(pi) - FRAC_PI_2
}
