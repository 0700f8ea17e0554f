//! Values skills put on the blackboard and into the mission log survive a serde round trip.

use std::time::Duration;

use rosie_drivers::frames::{FrameId, RobotModel};
use rosie_drivers::{
    ArmState, HandJoints, HandState, JointCommand, JointVector, PanTiltState, RangeFrame,
};

fn round_trip<T: serde::Serialize + serde::de::DeserializeOwned + PartialEq + std::fmt::Debug>(
    v: &T,
) {
    let json = serde_json::to_string(v).expect("serialises");
    let back: T = serde_json::from_str(&json).expect("deserialises");
    assert_eq!(&back, v, "{json}");
}

#[test]
fn joint_states_commands_and_readings_round_trip() {
    let q = JointVector::from_column_slice(&[0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7]);
    round_trip(&ArmState {
        stamp: Duration::from_millis(1234),
        q,
        q_commanded: q * 1.01,
        torque_measured: q * 10.0,
        torque_external: -q,
        commanding: true,
    });
    round_trip(&JointCommand::soft(q));
    round_trip(&HandState {
        stamp: Duration::from_millis(2),
        joints: HandJoints::pinch_closed(),
        torques: [[0.1, 1.2, 0.8]; 4],
        blocked: [true, true, true, false],
        settled: true,
    });
    round_trip(&PanTiltState {
        stamp: Duration::ZERO,
        pan: 0.1,
        tilt: 0.8,
        moving: false,
    });
}

#[test]
fn frames_and_the_robot_model_round_trip() {
    let model = RobotModel::default();
    let back: RobotModel = serde_json::from_str(&serde_json::to_string(&model).unwrap()).unwrap();
    assert_eq!(back.arm, model.arm);
    assert_eq!(back.hand, model.hand);
    let close = |a: &nalgebra::Isometry3<f64>, b: &nalgebra::Isometry3<f64>| {
        (a.to_homogeneous() - b.to_homogeneous()).norm() < 1e-12
    };
    assert!(close(&back.robot_base_in_world, &model.robot_base_in_world));
    assert!(close(
        &back.arm_base_in_robot_base,
        &model.arm_base_in_robot_base
    ));
    assert!(close(&back.palm_in_flange, &model.palm_in_flange));
    assert!(close(
        &back.pan_tilt_base_in_robot_base,
        &model.pan_tilt_base_in_robot_base
    ));
    assert!((back.camera_origin_in_head - model.camera_origin_in_head).norm() < 1e-12);
    // A model written before the mounts were named `a_in_b` still loads its mounts.
    let mut old = serde_json::to_value(&model).unwrap();
    let mounts = old.as_object_mut().unwrap();
    let moved = mounts.remove("arm_base_in_robot_base").unwrap();
    let mut shifted = moved.clone();
    shifted["translation"][0] = serde_json::json!(0.5);
    mounts.insert("base_to_arm".into(), shifted);
    let loaded: RobotModel = serde_json::from_value(old).unwrap();
    assert_eq!(loaded.arm_base_in_robot_base.translation.x, 0.5);
    let tree = model.frame_tree(&JointVector::zeros(), &HandJoints::pinch_open(), 0.2, 0.7);
    // JSON's decimal floats may move the last bit of a quaternion: compare the poses.
    let back: rosie_drivers::frames::FrameTree =
        serde_json::from_str(&serde_json::to_string(&tree).unwrap()).unwrap();
    for e in &tree.entries {
        let (a, b) = (
            tree.in_world(e.frame).unwrap(),
            back.in_world(e.frame).unwrap(),
        );
        assert!(
            (a.to_homogeneous() - b.to_homogeneous()).norm() < 1e-12,
            "{:?}",
            e.frame
        );
    }
    round_trip(&FrameId::Fingertip(rosie_drivers::Finger::Thumb));
    let frame = RangeFrame {
        stamp: Duration::from_millis(40),
        width: 2,
        height: 1,
        points: vec![[0.1, 0.2, 1.0], [0.0, 0.0, 2.0]],
        amplitude: vec![100.0, 50.0],
        confidence: vec![0.9, 0.5],
    };
    round_trip(&frame);
}
