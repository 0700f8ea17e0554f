//! Camera poses for perception from outside the robot (files, the command line), so callers
//! need not name the math crate.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use rosie_drivers::frames::RobotModel;

use super::error::PerceptionError;

/// The pose from a translation (m) and a quaternion `[w, x, y, z]` (normalised here).
pub fn camera_in_robot_base(
    translation: [f64; 3],
    quaternion_wxyz: [f64; 4],
) -> Result<Isometry3<f64>, PerceptionError> {
    let [w, x, y, z] = quaternion_wxyz;
    let q = Quaternion::new(w, x, y, z);
    let finite = translation
        .iter()
        .chain(&quaternion_wxyz)
        .all(|v| v.is_finite());
    if !finite || q.norm() < 1e-9 {
        return Err(PerceptionError::BadPose);
    }
    Ok(Isometry3::from_parts(
        Translation3::new(translation[0], translation[1], translation[2]),
        UnitQuaternion::from_quaternion(q),
    ))
}

/// The camera's optical frame in the robot base of the nominal robot (no calibration offsets)
/// at the pan-tilt angles `pan`, `tilt` (rad).
pub fn nominal_camera_in_robot_base(pan: f64, tilt: f64) -> Isometry3<f64> {
    let m = RobotModel::default();
    m.robot_base_in_world.inverse() * m.camera_in_world(pan, tilt)
}

/// Translation and quaternion `[w, x, y, z]` of a pose, for printing.
pub fn pose_parts(pose: &Isometry3<f64>) -> ([f64; 3], [f64; 4]) {
    let t = pose.translation.vector;
    let q = pose.rotation.quaternion();
    ([t.x, t.y, t.z], [q.w, q.i, q.j, q.k])
}
