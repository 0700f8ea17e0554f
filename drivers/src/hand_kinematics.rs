//! DLR-HIT finger kinematics, in the palm frame.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::hand::{Finger, FingerJoints, HandJoints};

/// The hand's geometry.
///
/// Palm frame: origin at the centre of the palm surface, z along the approach direction (the way
/// the straight fingers point), x from the thumb toward the fingers. Fore, middle and ring sit in
/// a row at +x; the thumb sits at -x on its palm joint, which turns it from beside the fingers
/// (0) to opposing them (pi/2). Each finger's base frame has z along the straight finger and x
/// pointing away from the grasp; abduction turns about that x, flexion about -y (positive
/// flexion closes the finger toward the grasp), and the distal joint copies the middle one.
///
/// Segment lengths follow docs/hardware.md (0.068 m proximal, 0.030 m middle and distal); they are
/// fields, so a better measurement is a one-line change.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HandKinematics {
    /// Finger base positions in the palm frame, indexed by `Finger::index`.
    pub finger_base: [Vector3<f64>; 4],
    /// Proximal, middle, distal segment lengths (m).
    pub segment: [f64; 3],
    /// Radius of a finger link (m), for collision.
    pub finger_radius: f64,
    /// Palm half-extents (x, y, thickness/2) (m), for collision.
    pub palm_half_extents: Vector3<f64>,
}

impl Default for HandKinematics {
    fn default() -> Self {
        Self {
            finger_base: [
                Vector3::new(-0.055, 0.0175, 0.0),
                Vector3::new(0.055, 0.035, 0.0),
                Vector3::new(0.055, 0.0, 0.0),
                Vector3::new(0.055, -0.035, 0.0),
            ],
            segment: [0.068, 0.030, 0.030],
            finger_radius: 0.009,
            palm_half_extents: Vector3::new(0.06, 0.055, 0.02),
        }
    }
}

/// One finger posed: joint origins and axes, segment end points, all in the palm frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FingerChain {
    /// Origins of the abduction, proximal, middle and distal joints (abduction and proximal
    /// coincide).
    pub origin: [Vector3<f64>; 4],
    /// Unit axes of those joints; positive rotation about the flexion axes closes the finger.
    pub axis: [Vector3<f64>; 4],
    /// Start and end of the proximal, middle and distal segments.
    pub segments: [(Vector3<f64>, Vector3<f64>); 3],
}

impl FingerChain {
    /// The fingertip (end of the distal segment).
    pub fn tip(&self) -> Vector3<f64> {
        self.segments[2].1
    }

    /// The torques a force `force` (palm frame, acting on the finger) at `point` on segment
    /// `segment` (0 proximal, 1 middle, 2 distal) puts on the abduction, proximal and middle
    /// actuators, through the finger's kinematics. The distal joint is coupled 1:1 to the middle
    /// actuator, so its torque adds there. Sign: positive when the force pushes the finger open
    /// (against positive flexion).
    pub fn actuator_torques(
        &self,
        segment: usize,
        point: &Vector3<f64>,
        force: &Vector3<f64>,
    ) -> [f64; 3] {
        let about = |j: usize| -(self.axis[j].cross(&(point - self.origin[j]))).dot(force);
        let mut t = [about(0), about(1), 0.0];
        if segment >= 1 {
            t[2] += about(2);
        }
        if segment >= 2 {
            t[2] += about(3);
        }
        t
    }
}

impl HandKinematics {
    /// The base frame of a finger in the palm frame (the thumb's depends on its palm joint).
    pub fn finger_base_frame(&self, finger: Finger, thumb_base: f64) -> Isometry3<f64> {
        let yaw = match finger {
            Finger::Thumb => std::f64::consts::FRAC_PI_2 + thumb_base,
            _ => 0.0,
        };
        Isometry3::from_parts(
            Translation3::from(self.finger_base[finger.index()]),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
        )
    }

    /// One finger's chain in the palm frame.
    pub fn finger(&self, finger: Finger, joints: &FingerJoints, thumb_base: f64) -> FingerChain {
        let ny = -Vector3::y_axis();
        let mut t = self.finger_base_frame(finger, thumb_base);
        let mut origin = [Vector3::zeros(); 4];
        let mut axis = [Vector3::zeros(); 4];
        origin[0] = t.translation.vector;
        axis[0] = t.rotation * Vector3::x();
        t *= UnitQuaternion::from_axis_angle(&Vector3::x_axis(), joints.abduction);
        let flex = [joints.proximal, joints.middle, joints.middle];
        let mut segments = [(Vector3::zeros(), Vector3::zeros()); 3];
        for s in 0..3 {
            origin[s + 1] = t.translation.vector;
            axis[s + 1] = t.rotation * ny.into_inner();
            t *= UnitQuaternion::from_axis_angle(&ny, flex[s]);
            let start = t.translation.vector;
            t *= Translation3::new(0.0, 0.0, self.segment[s]);
            segments[s] = (start, t.translation.vector);
        }
        FingerChain {
            origin,
            axis,
            segments,
        }
    }

    /// All four fingers.
    pub fn fingers(&self, joints: &HandJoints) -> [FingerChain; 4] {
        Finger::ALL.map(|f| self.finger(f, joints.finger(f), joints.thumb_base))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_finger_points_along_the_approach_axis() {
        let k = HandKinematics::default();
        let c = k.finger(Finger::Middle, &FingerJoints::default(), 0.0);
        let tip = c.tip();
        assert!((tip - Vector3::new(0.055, 0.0, 0.128)).norm() < 1e-12);
    }

    #[test]
    fn flexion_closes_toward_the_opposed_thumb() {
        let k = HandKinematics::default();
        let fj = FingerJoints::new(0.0, 0.5, 0.5);
        let fore = k
            .finger(Finger::Fore, &fj, std::f64::consts::FRAC_PI_2)
            .tip();
        let thumb = k
            .finger(Finger::Thumb, &fj, std::f64::consts::FRAC_PI_2)
            .tip();
        assert!(
            fore.x < 0.05 && thumb.x > -0.05,
            "fore {fore:?} thumb {thumb:?}"
        );
    }

    #[test]
    fn a_push_against_closing_reads_positive_on_the_base_joint() {
        let k = HandKinematics::default();
        let c = k.finger(Finger::Middle, &FingerJoints::new(0.0, 0.3, 0.3), 0.0);
        // A force on the fingertip pointing outward (+x for the fingers) opens the finger.
        let t = c.actuator_torques(2, &c.tip(), &Vector3::new(5.0, 0.0, 0.0));
        assert!(t[1] > 0.3 && t[2] > 0.1, "{t:?}");
    }
}
