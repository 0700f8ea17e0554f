//! The simplified hand model of Fig. 7: ten points in hand coordinates, from the DLR-HIT finger
//! kinematics in the open pinch pre-shape.

use nalgebra::Vector3;
use rosie_drivers::{Finger, HandJoints, HandKinematics};
use serde::{Deserialize, Serialize};

/// The ten hand points and the hand's dimensions.
///
/// The points: P0 the palm centre, P1 the thumb's base (the junction of thumb and fingers, "a
/// critical collision point"), then for thumb, fore and middle finger (the three of the pinch)
/// the middle joint and the fingertip, and for fore and middle the base joint. The hand frame is
/// the palm frame of [`HandKinematics`] (x from the thumb toward the fingers, z the
/// approach direction) moved along z to the hand centre: the middle of the pinch, between the
/// thumb's and the fingers' tips. So "the z-axis starts at P0 and points towards the object", and
/// delta is the distance from that centre (where the object should end up) to the object's
/// centre.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HandModel {
    /// P0..P9 in hand coordinates (m).
    pub points: [Vector3<f64>; 10],
    /// The hand centre in the palm frame (m): where the hand frame's origin sits.
    pub centre_in_palm: Vector3<f64>,
    /// Palm to the farthest fingertip along the approach (m): the paper's "fingerlength".
    pub finger_length: f64,
    /// Width of the palm (m): the paper's "palmwidth" in the table rule (9).
    pub palm_width: f64,
}

/// Names of the ten points, for logs.
pub const POINT_NAMES: [&str; 10] = [
    "palm centre",
    "thumb base",
    "thumb middle joint",
    "thumb tip",
    "fore base",
    "fore middle joint",
    "fore tip",
    "middle base",
    "middle middle joint",
    "middle tip",
];

impl HandModel {
    /// The model of a hand with kinematics `k` in the pre-shape `joints`.
    pub fn from_kinematics(k: &HandKinematics, joints: &HandJoints) -> Self {
        let chains = k.fingers(joints);
        let c = |f: Finger| &chains[f.index()];
        let (thumb, fore, middle) = (c(Finger::Thumb), c(Finger::Fore), c(Finger::Middle));
        let palm = [
            Vector3::zeros(),
            thumb.origin[1],
            thumb.origin[2],
            thumb.tip(),
            fore.origin[1],
            fore.origin[2],
            fore.tip(),
            middle.origin[1],
            middle.origin[2],
            middle.tip(),
        ];
        let fingers_tip = (fore.tip() + middle.tip()) * 0.5;
        let centre_in_palm = (thumb.tip() + fingers_tip) * 0.5;
        let finger_length = palm.iter().map(|p| p.z).fold(0.0, f64::max);
        Self {
            points: palm.map(|p| p - centre_in_palm),
            centre_in_palm,
            finger_length,
            palm_width: 2.0 * k.palm_half_extents.y,
        }
    }

    /// Largest z of the points in hand coordinates: how far the hand reaches past its centre.
    pub fn reach_past_centre(&self) -> f64 {
        self.points.iter().map(|p| p.z).fold(f64::MIN, f64::max)
    }
}

impl Default for HandModel {
    fn default() -> Self {
        Self::from_kinematics(&HandKinematics::default(), &HandJoints::pinch_open())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ten_points_from_the_kinematics_with_the_palm_behind_the_centre() {
        let h = HandModel::default();
        // P0 is the palm centre, on the z axis behind the hand centre.
        assert!(
            h.points[0].xy().norm() < 0.02 && h.points[0].z < -0.05,
            "{:?}",
            h.points[0]
        );
        // Thumb at -x, fingers at +x, tips straddling the centre.
        assert!(h.points[3].x < -0.01 && h.points[6].x > 0.01 && h.points[9].x > 0.01);
        assert!(
            (0.09..0.14).contains(&h.finger_length),
            "{}",
            h.finger_length
        );
        assert!((h.palm_width - 0.11).abs() < 1e-12);
    }
}
