//! Two tests a grasp must pass before its cost counts, both deviations from the paper (issue 14's
//! re-implementation found them missing), each checked on the candidate itself:
//!
//! - **the table**: no hand point below the table top plus the hand's margin. The table rule (9)
//!   only chooses alpha and bounds delta from the object's centre; the palm's centre sits 1.75 cm
//!   off the hand centre, so objects centred 5.5-7.25 cm up got side grasps with the palm's edge
//!   inside the table. Checking every point of the candidate covers every alpha, beta and delta.
//! - **the opening**: the object must fit between thumb and fingers. Nothing in eq. (13) stops a
//!   grasp of a 15 cm box with an 11.6 cm opening: its enclosure reward is as good as any. The
//!   object's width across the closing axis is taken as a uniform extent's with the Gaussian's
//!   spread along it (`2 sqrt(3) sigma`), the opening as the distance between the thumb's and the
//!   fingers' tips less a finger's thickness on each side.

use nalgebra::{Matrix3, Vector3};

use super::HandModel;
use super::cost::{hand_axes, hand_point};
use super::params::GraspParams;

/// Whether every hand point of grasp `g` about `q` (planning frame, its z the robot's) keeps the
/// hand's table margin above a table at `table_z`.
pub(crate) fn clears_table(
    hand: &HandModel,
    g: &GraspParams,
    q: &Vector3<f64>,
    table_z: f64,
) -> bool {
    hand.collision_points()
        .all(|p| hand_point(p, g, q).z >= table_z + hand.table_margin)
}

/// The width (m) of an object with covariance `sigma` (planning frame) across the closing axis
/// of grasp `g`.
pub(crate) fn width_across(g: &GraspParams, sigma: &Matrix3<f64>) -> f64 {
    let (_, x, _) = hand_axes(g.alpha, g.beta);
    2.0 * 3f64.sqrt() * (x.transpose() * sigma * x)[0].max(0.0).sqrt()
}

/// The widest object (m) the open hand closes around: the tips' distance across the closing axis
/// less a finger's thickness on each side (`body_past_centre` is the fingertip capsule's radius).
pub(crate) fn opening(hand: &HandModel) -> f64 {
    let p = &hand.points;
    let fingers = 0.5 * (p[6].x + p[9].x);
    (fingers - p[3].x).abs() - 2.0 * hand.body_past_centre
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_open_hand_takes_about_ten_centimetres() {
        let o = opening(&HandModel::default());
        // Tips 11.6 cm apart, 9 mm capsules.
        assert!((o - (0.1156 - 0.018)).abs() < 2e-3, "{o}");
    }

    #[test]
    fn width_is_measured_across_the_closing_axis() {
        // 12 cm along y, 4 cm along x (uniform extents).
        let sd = |w: f64| w / (2.0 * 3f64.sqrt());
        let sigma = Matrix3::from_diagonal(&Vector3::new(sd(0.04).powi(2), sd(0.12).powi(2), 1e-4));
        // A top grasp at beta 0 closes along x; at beta pi/2, along y.
        let top = |beta| GraspParams {
            alpha: std::f64::consts::FRAC_PI_2,
            beta,
            delta: 0.0,
        };
        assert!((width_across(&top(0.0), &sigma) - 0.04).abs() < 1e-9);
        assert!((width_across(&top(std::f64::consts::FRAC_PI_2), &sigma) - 0.12).abs() < 1e-9);
    }
}
