//! The LWR-4 forward kinematics against poses worked out by hand from docs/hardware.md's DH table.

use std::f64::consts::FRAC_PI_2;

use nalgebra::{Isometry3, Vector3};
use rosie_drivers::frames::{FrameId, RobotModel};
use rosie_drivers::{JointVector, Lwr4};

fn q(v: [f64; 7]) -> JointVector {
    JointVector::from_column_slice(&v)
}

fn assert_close(a: Vector3<f64>, b: Vector3<f64>, what: &str) {
    assert!((a - b).norm() < 1e-9, "{what}: got {a:?}, expected {b:?}");
}

#[test]
fn zero_configuration_stands_straight_up() {
    let f = Lwr4::default().forward(&JointVector::zeros());
    // 0.31 base + 0.40 upper arm + 0.39 forearm + 0.078 flange, no rotation.
    assert_close(
        f.translation.vector,
        Vector3::new(0.0, 0.0, 1.178),
        "flange",
    );
    assert!(f.rotation.angle() < 1e-12);
}

#[test]
fn shoulder_at_ninety_degrees_lays_the_arm_along_minus_x() {
    // J2's axis at q = 0 is -y (Rx(+pi/2) after the base), so +90 deg swings the arm to -x.
    let f = Lwr4::default().forward(&q([0.0, FRAC_PI_2, 0.0, 0.0, 0.0, 0.0, 0.0]));
    assert_close(
        f.translation.vector,
        Vector3::new(-0.868, 0.0, 0.31),
        "flange",
    );
    assert_close(f.rotation * Vector3::z(), -Vector3::x(), "flange z");
}

#[test]
fn base_rotation_turns_the_laid_arm_to_minus_y() {
    let f = Lwr4::default().forward(&q([FRAC_PI_2, FRAC_PI_2, 0.0, 0.0, 0.0, 0.0, 0.0]));
    assert_close(
        f.translation.vector,
        Vector3::new(0.0, -0.868, 0.31),
        "flange",
    );
}

#[test]
fn elbow_at_ninety_degrees_points_the_forearm_forward() {
    // The elbow sits at 0.71 m; J4's axis is +y there, so +90 deg points the forearm along +x.
    let f = Lwr4::default().forward(&q([0.0, 0.0, 0.0, FRAC_PI_2, 0.0, 0.0, 0.0]));
    assert_close(
        f.translation.vector,
        Vector3::new(0.468, 0.0, 0.71),
        "flange",
    );
    assert_close(f.rotation * Vector3::z(), Vector3::x(), "flange z");
}

#[test]
fn wrist_joint_six_bends_only_the_flange() {
    // J6 sits at the wrist (1.10 m); its axis at q = 0 is -y, so +90 deg points the flange to -x.
    let f = Lwr4::default().forward(&q([0.0, 0.0, 0.0, 0.0, 0.0, FRAC_PI_2, 0.0]));
    assert_close(
        f.translation.vector,
        Vector3::new(-0.078, 0.0, 1.10),
        "flange",
    );
}

#[test]
fn joint_seven_only_spins_the_flange_about_its_axis() {
    let arm = Lwr4::default();
    let a = arm.forward(&JointVector::zeros());
    let b = arm.forward(&q([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]));
    assert_close(a.translation.vector, b.translation.vector, "flange");
    assert!(((a.rotation.inverse() * b.rotation).angle() - 1.0).abs() < 1e-12);
}

#[test]
fn frame_tree_composes_mounts_joints_and_calibration() {
    let mut model = RobotModel::default();
    let tree = model.frame_tree(&JointVector::zeros(), &Default::default(), 0.0, 0.0);
    let flange = tree.in_world(FrameId::Flange).unwrap();
    let expected = model.arm_base_in_robot_base.translation.vector + Vector3::new(0.0, 0.0, 1.178);
    assert_close(flange.translation.vector, expected, "flange in world");
    // The camera looks forward (optical z = world x) at zero pan and tilt.
    let cam = tree.in_world(FrameId::Camera).unwrap();
    assert_close(cam.rotation * Vector3::z(), Vector3::x(), "optical axis");
    assert_close(
        cam.translation.vector,
        model.camera_in_world(0.0, 0.0).translation.vector,
        "camera",
    );
    // A calibration offset of 2 deg in the camera mount tilts the optical axis by 2 deg.
    model.calibration.camera = Isometry3::rotation(Vector3::new(0.0, 2f64.to_radians(), 0.0));
    let tree = model.frame_tree(&JointVector::zeros(), &Default::default(), 0.0, 0.0);
    let axis = tree.in_world(FrameId::Camera).unwrap().rotation * Vector3::z();
    assert!((axis.angle(&Vector3::x()) - 2f64.to_radians()).abs() < 1e-9);
    // A point at the flange maps to the origin of the flange frame.
    let p =
        tree.frame_in(FrameId::World, FrameId::Flange).unwrap() * nalgebra::Point3::from(expected);
    assert!(p.coords.norm() < 1e-9);
}

/// Worked by hand: at q = 0 the axes are J1 +z, J2 -y, J3 +z, J4 +y, J5 +z, J6 -y, J7 +z
/// (each Rx(alpha) turns the next z). Rotations about the y axes leave the y axes alone, so
/// bends of J2, J4 and J6 compose in the x-z plane.
#[test]
fn shoulder_and_elbow_bent_together_fold_the_forearm_back_up() {
    // J2 +90: upper arm along -x, elbow at (-0.40, 0, 0.31). J4 (axis still +y) +90 turns the
    // forearm back by as much: Ry(-90) Ry(+90) = I, so the forearm points straight up.
    let arm = Lwr4::default();
    let qv = q([0.0, FRAC_PI_2, 0.0, FRAC_PI_2, 0.0, 0.0, 0.0]);
    let chain = arm.chain(&qv);
    assert_close(
        chain.joints[3].translation.vector,
        Vector3::new(-0.40, 0.0, 0.31),
        "elbow",
    );
    assert_close(
        chain.joints[5].translation.vector,
        Vector3::new(-0.40, 0.0, 0.70),
        "wrist",
    );
    let f = arm.forward(&qv);
    assert_close(
        f.translation.vector,
        Vector3::new(-0.40, 0.0, 0.778),
        "flange",
    );
    assert!(f.rotation.angle() < 1e-12, "the flange is upright again");
}

#[test]
fn shoulder_elbow_and_wrist_bent_point_the_flange_forward() {
    // As above, then J6 (axis -y) by -90: Ry(+90) turns the flange's z from +z to +x, 0.078 m
    // out from the wrist at (-0.40, 0, 0.70).
    let f = Lwr4::default().forward(&q([0.0, FRAC_PI_2, 0.0, FRAC_PI_2, 0.0, -FRAC_PI_2, 0.0]));
    assert_close(
        f.translation.vector,
        Vector3::new(-0.322, 0.0, 0.70),
        "flange",
    );
    assert_close(f.rotation * Vector3::z(), Vector3::x(), "flange z");
    assert_close(f.rotation * Vector3::y(), Vector3::y(), "flange y");
}

#[test]
fn four_joints_at_once_out_of_the_plane() {
    // Without J1: J2 +90 lays the upper arm along -x, so J3's axis is -x. J3 +90 about -x turns
    // J4's axis from +y to Rx(-90) y = -z. J4 +90 about -z swings the forearm from -x to
    // Rz(-90) (-x) = +y: wrist at (-0.40, 0.39, 0.31), flange 0.078 further along +y. Then J1 +90
    // turns it all about z: (x, y) -> (-y, x).
    let arm = Lwr4::default();
    let qv = q([FRAC_PI_2, FRAC_PI_2, FRAC_PI_2, FRAC_PI_2, 0.0, 0.0, 0.0]);
    assert_close(
        arm.chain(&qv).joints[5].translation.vector,
        Vector3::new(-0.39, -0.40, 0.31),
        "wrist",
    );
    let f = arm.forward(&qv);
    assert_close(
        f.translation.vector,
        Vector3::new(-0.468, -0.40, 0.31),
        "flange",
    );
    assert_close(f.rotation * Vector3::z(), -Vector3::x(), "flange z");
}
