//! The jitter example's scene on the virtual clock: with the loopback arm of the example (the
//! measurement is the last command), every goal the example sets is reached within the 3 s the
//! example gives it, and the arrival counted is the new goal's, not the previous one's.

#[path = "../examples/support/jitter_scene.rs"]
mod scene;

use std::time::Duration;

use rosie_drivers::frames::RobotModel;
use rosie_drivers::ik::TaskWeights;
use rosie_drivers::{ArmState, JointVector};
use rosie_skills::motion::{MotionConfig, MotionController, MotionStatus, MotionTarget};

#[test]
fn every_goal_of_the_jitter_example_is_reached_within_its_three_seconds() {
    let robot = RobotModel::default();
    let mut c = MotionController::new(robot.arm.clone(), MotionConfig::for_robot(&robot)).unwrap();
    let q0 = scene::start();
    let mut state = ArmState {
        stamp: Duration::ZERO,
        q: q0,
        q_commanded: q0,
        torque_measured: JointVector::zeros(),
        torque_external: JointVector::zeros(),
        commanding: true,
    };
    let goals = scene::goals();
    let mut reached = 0;
    for k in 0..20u64 {
        let target = MotionTarget {
            id: k + 1,
            field: scene::field(goals[k as usize % 2]),
            task: TaskWeights::default(),
            joints: None,
            via: None,
            guard: None,
        };
        let mut arrived = false;
        // 3 s of 2 ms cycles.
        for _ in 0..1500 {
            state.stamp += Duration::from_millis(2);
            let cmd = c.cycle(&state, &target).unwrap();
            state.q = cmd.q;
            state.q_commanded = cmd.q;
            let p = c.progress();
            assert_eq!(p.target, k + 1);
            arrived |= p.status == MotionStatus::Arrived;
        }
        let p = c.progress();
        println!("goal {k}: {:?} at {:.1} mm", p.status, p.distance * 1e3);
        assert!(p.clearance > 0.0, "goal {k} kept clear of the obstacles");
        reached += arrived as u32;
    }
    assert_eq!(reached, 20, "goals reached within 3 s");
}
