//! The simplified hand model of Fig. 7: ten points in hand coordinates, from the DLR-HIT finger
//! kinematics in the open pinch pre-shape.

use nalgebra::Vector3;
use rosie_drivers::{Finger, HandJoints, HandKinematics};
use serde::{Deserialize, Serialize};

use crate::motion::HAND_TABLE_MARGIN;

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
    /// The ring finger's middle joint and tip in hand coordinates (m). **Deviation:** the
    /// three-finger pinch leaves the ring finger open in the pre-shape, beside the forefinger,
    /// where the paper's ten points have nothing; in clutter it was the finger that touched a
    /// neighbour most often. Both points count in the collision sums (not in the delta charge,
    /// which stays the paper's per-point charge over its ten).
    #[serde(default)]
    pub ring: [Vector3<f64>; 2],
    /// The hand centre in the palm frame (m): where the hand frame's origin sits.
    pub centre_in_palm: Vector3<f64>,
    /// Palm to the farthest fingertip along the approach (m): the paper's "fingerlength".
    pub finger_length: f64,
    /// Width of the palm (m): the paper's "palmwidth" in the table rule (9).
    pub palm_width: f64,
    /// How far the hand's body (palm box and finger capsules, `rosie_drivers::body`) reaches
    /// past the hand centre along its z (m): the lowest surface of a top grasp below the centre.
    pub body_past_centre: f64,
    /// How far it reaches along its -y (m): the lowest surface of a side grasp below the centre
    /// (the hand's y points up in a side grasp).
    pub body_below_centre: f64,
    /// How far above the table a grasp keeps the hand's body (m): the table's range on the
    /// hand in the motion controller ([`HAND_TABLE_MARGIN`]), so the table never slows a planned
    /// approach.
    pub table_margin: f64,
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
        let ring = c(Finger::Ring);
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
        // The body's extremes in hand coordinates: finger capsule ends and palm box corners.
        let r = k.finger_radius;
        let ends = chains
            .iter()
            .flat_map(|c| c.segments.iter().flat_map(|(a, b)| [*a, *b]))
            .map(|p| p - centre_in_palm);
        let (mut past, mut below) = (f64::MIN, f64::MIN);
        for p in ends {
            past = past.max(p.z + r);
            below = below.max(-p.y + r);
        }
        let he = k.palm_half_extents;
        // The box spans palm z from -2 he.z to 0 and palm y from -he.y to he.y.
        past = past.max(-centre_in_palm.z);
        below = below.max(he.y + centre_in_palm.y);
        Self {
            points: palm.map(|p| p - centre_in_palm),
            ring: [ring.origin[2], ring.tip()].map(|p| p - centre_in_palm),
            centre_in_palm,
            finger_length,
            palm_width: 2.0 * k.palm_half_extents.y,
            body_past_centre: past,
            body_below_centre: below,
            table_margin: HAND_TABLE_MARGIN,
        }
    }

    /// Largest z of the points in hand coordinates: how far the hand reaches past its centre.
    pub fn reach_past_centre(&self) -> f64 {
        self.collision_points()
            .map(|p| p.z)
            .fold(f64::MIN, f64::max)
    }

    /// Every point the collision sums count: the ten of Fig. 7 and the ring finger's two.
    pub fn collision_points(&self) -> impl Iterator<Item = &Vector3<f64>> {
        self.points.iter().chain(self.ring.iter())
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
        // The body's lowest surface in a side grasp: the palm box's edge, half its 11 cm
        // below the palm centre, which is 1.75 cm below the hand centre (between the thumb's
        // and the fore and middle fingers' bases).
        assert!(
            (h.body_below_centre - (0.055 + h.centre_in_palm.y)).abs() < 1e-12,
            "{}",
            h.body_below_centre
        );
        assert!((h.centre_in_palm.y - 0.0175).abs() < 0.005);
        // In a top grasp: past the farthest fingertip point by at least the capsule's radius.
        assert!(h.body_past_centre >= h.reach_past_centre() + 0.009 - 1e-12);
        assert!(h.body_past_centre < h.reach_past_centre() + 0.03);
    }
}
