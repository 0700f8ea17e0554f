//! The simulated devices through the driver traits, as a skill would use them: async moves and
//! captures that complete in virtual time while the simulation steps, and the arm's 2 ms cycle.

use std::sync::{Arc, Mutex};
use std::time::Duration;

#[path = "support/creep.rs"]
mod creep;
use creep::creep_joint_1;

use rosie_drivers::arm_loop::{ArmLoop, CycleFlow};
use rosie_drivers::{
    Arm, DriverError, Hand, HandCommand, HandJoints, HandState, JointCommand, PanTilt, RangeCamera,
};
use rosie_sim::{Scene, Simulation};
use rosie_time::Clock;

fn sim() -> Simulation {
    Simulation::new(&Scene::single("assam_tea_box").unwrap(), 1)
}

#[tokio::test(flavor = "current_thread")]
async fn the_head_moves_at_its_speed_in_virtual_time() {
    let sim = sim();
    let head = sim.pan_tilt();
    let start = sim.clock().now();
    let state = sim
        .drive(head.move_to(0.4, 0.85, 0.4), Duration::from_secs(5))
        .await
        .expect("finished in time")
        .expect("within limits");
    assert!((state.pan - 0.4).abs() < 1e-9 && !state.moving);
    // 0.4 rad at 0.4 rad/s: one second of virtual time (give or take a step).
    let took = (sim.clock().now() - start).as_secs_f64();
    assert!((took - 1.0).abs() < 0.01, "took {took} s");
}

#[tokio::test(flavor = "current_thread")]
async fn a_head_target_beyond_its_range_is_an_error() {
    let sim = sim();
    let r = sim
        .drive(
            sim.pan_tilt().move_to(2.0, 0.0, 0.5),
            Duration::from_secs(1),
        )
        .await;
    assert!(
        matches!(r, Some(Err(DriverError::LimitViolation { joint: 0, .. }))),
        "{r:?}"
    );
}

#[tokio::test(flavor = "current_thread")]
async fn a_frame_arrives_one_frame_period_later_from_the_camera_on_the_head() {
    let sim = sim();
    let camera = sim.camera();
    let t0 = sim.clock().now();
    let frame = sim
        .drive(camera.capture(), Duration::from_secs(1))
        .await
        .unwrap()
        .unwrap();
    assert_eq!((frame.width, frame.height), (176, 144));
    assert!(frame.stamp >= t0 + Duration::from_millis(33));
    // Turning the head away from the table changes what the camera sees.
    let seen_on_table = frame.valid_count();
    sim.drive(
        sim.pan_tilt().move_to(0.0, -0.3, 1.0),
        Duration::from_secs(5),
    )
    .await
    .unwrap()
    .unwrap();
    let up = sim
        .drive(camera.capture(), Duration::from_secs(1))
        .await
        .unwrap()
        .unwrap();
    assert!(
        up.valid_count() < seen_on_table / 2,
        "{} vs {}",
        up.valid_count(),
        seen_on_table
    );
}

#[tokio::test(flavor = "current_thread")]
async fn closing_the_empty_hand_settles_at_its_target() {
    let sim = sim();
    let hand = sim.hand();
    let cmd = HandCommand {
        target: HandJoints::pinch_closed(),
        force_limit: 10.0,
    };
    let state = sim
        .drive(
            hand.move_to(cmd, Duration::from_secs(3)),
            Duration::from_secs(4),
        )
        .await
        .unwrap()
        .unwrap();
    assert!(state.settled && state.blocked.iter().all(|b| !b));
    let fore = state.joints.fingers[1];
    assert!(
        (fore.proximal - 1.0).abs() < 3e-3,
        "proximal {}",
        fore.proximal
    );
    // A force limit the hand cannot produce is refused.
    let bad = HandCommand {
        target: HandJoints::pinch_open(),
        force_limit: 500.0,
    };
    assert!(matches!(
        hand.command(&bad),
        Err(DriverError::InvalidCommand { .. })
    ));
}

#[test]
fn the_arm_controller_runs_once_per_two_millisecond_cycle() {
    let sim = sim();
    let cycles = Arc::new(Mutex::new(Vec::new()));
    let seen = cycles.clone();
    let _arm_loop = sim.run_arm_cycle(creep_joint_1(move |state| {
        seen.lock().unwrap().push(state.stamp)
    }));
    sim.run_for(Duration::from_millis(200));
    let stamps = cycles.lock().unwrap().clone();
    assert_eq!(stamps.len(), 100);
    assert!(
        stamps
            .windows(2)
            .all(|w| w[1] - w[0] == Duration::from_millis(2))
    );
    let mut arm = sim.arm();
    let state = arm.read().unwrap();
    // 10 cycles ramping to 0.2 rad/s (0.0022 rad), then 90 at 0.2 rad/s (0.036 rad).
    assert!(
        (state.q_commanded[0] - (-0.9 + 0.0022 + 0.036)).abs() < 1e-9,
        "{}",
        state.q_commanded[0]
    );
    assert!(state.q[0] > -0.9, "the arm follows its command");
    assert!(state.commanding);
}

#[test]
fn the_frame_tree_follows_the_joints() {
    let sim = sim();
    let frames = sim.frames();
    let flange = frames
        .in_world(rosie_drivers::frames::FrameId::Flange)
        .unwrap();
    let w = sim.world();
    let expected = w.believed.arm_base_in_world() * w.believed.arm.forward(&w.arm.q);
    assert!((flange.translation.vector - expected.translation.vector).norm() < 1e-12);
    let tip = frames
        .in_world(rosie_drivers::frames::FrameId::Fingertip(
            rosie_drivers::Finger::Middle,
        ))
        .unwrap();
    assert!((tip.translation.vector - flange.translation.vector).norm() > 0.2);
}

#[tokio::test(flavor = "current_thread")]
async fn injected_faults_come_back_as_driver_errors() {
    let sim = sim();
    sim.world().faults.camera_silent = true;
    let r = sim
        .drive(sim.camera().capture(), Duration::from_secs(2))
        .await
        .unwrap();
    assert!(
        matches!(
            r,
            Err(DriverError::Timeout {
                device: "camera",
                ..
            })
        ),
        "{r:?}"
    );
    sim.world().faults.hand_offline = true;
    assert!(matches!(
        sim.hand().state(),
        Err(DriverError::ConnectionLost { .. })
    ));
    sim.world().faults.pan_tilt_offline = true;
    let r = sim
        .drive(
            sim.pan_tilt().move_to(0.1, 0.8, 0.5),
            Duration::from_secs(1),
        )
        .await;
    assert!(matches!(r, Some(Err(DriverError::ConnectionLost { .. }))));
}

#[test]
fn a_push_on_the_hand_deflects_the_arm_and_it_springs_back() {
    let sim = sim();
    let palm = || sim.world().geometry.palm_in_world.translation.vector;
    sim.run_for(Duration::from_millis(100));
    let rest = palm();
    sim.world().push = Some(nalgebra::Vector3::new(0.0, 15.0, 0.0));
    sim.run_for(Duration::from_secs(2));
    let pushed = palm();
    assert!(
        (pushed - rest).y > 0.01,
        "15 N moved the hand only {:?}",
        pushed - rest
    );
    let mut arm = sim.arm();
    assert!(arm.read().unwrap().torque_external.norm() > 2.0);
    sim.world().push = None;
    sim.run_for(Duration::from_secs(3));
    assert!(
        (palm() - rest).norm() < 1e-3,
        "the arm did not return: {:?}",
        palm() - rest
    );
}

/// The errors a controller's writes met, by cycle.
type WriteErrors = Arc<Mutex<Vec<(u32, DriverError)>>>;

/// An arm controller following joint 1 along a ramp (10 rad/s² up to 1.5 rad/s, under the
/// 120 deg/s limit) on its own cycle count, silent in the cycles of `skip` and after `stop`.
/// Returns the errors its writes met, by cycle, and the loop (the cycle runs while it lives).
fn ramp_controller(
    sim: &Simulation,
    skip: std::ops::Range<u32>,
    stop: u32,
) -> (WriteErrors, ArmLoop) {
    let errors = Arc::new(Mutex::new(Vec::new()));
    let seen = errors.clone();
    let (mut cycle, mut q0) = (0u32, None);
    let arm_loop = sim.run_arm_cycle(move |arm: &mut dyn Arm, _: Option<&HandState>| {
        let state = arm.read().expect("measurement");
        let start = *q0.get_or_insert(state.q_commanded);
        cycle += 1;
        if skip.contains(&cycle) || cycle > stop {
            return CycleFlow::Continue;
        }
        let t = cycle as f64 * 0.002;
        let (a, v) = (10.0, 1.5);
        let t_ramp = v / a;
        let travel = if t < t_ramp {
            0.5 * a * t * t
        } else {
            0.5 * a * t_ramp * t_ramp + v * (t - t_ramp)
        };
        let mut q = start;
        q[0] += travel;
        if let Err(e) = arm.write(&JointCommand::soft(q)) {
            seen.lock().unwrap().push((cycle, e));
        }
        CycleFlow::Continue
    });
    (errors, arm_loop)
}

#[test]
fn catching_up_after_missed_cycles_trips_the_velocity_check() {
    // The same ramp without a gap is within the limits.
    let sim = sim();
    let (errors, _arm_loop) = ramp_controller(&sim, 0..0, 120);
    sim.run_for(Duration::from_millis(240));
    assert!(
        errors.lock().unwrap().is_empty(),
        "{:?}",
        errors.lock().unwrap()
    );
    // Cycles 100 and 101 missed: cycle 102's command is three cycles of travel in one.
    let sim = self::sim();
    let (errors, _arm_loop) = ramp_controller(&sim, 100..102, 120);
    sim.run_for(Duration::from_millis(240));
    let errors = errors.lock().unwrap();
    assert!(
        matches!(
            errors.first(),
            Some((
                102,
                DriverError::LimitViolation {
                    joint: 0,
                    what: "velocity",
                    ..
                }
            ))
        ),
        "{errors:?}"
    );
    assert!(
        !sim.arm().read().unwrap().commanding,
        "the arm should be stopped"
    );
}

#[test]
fn a_silent_remote_loses_command_mode_after_the_missed_cycle_limit() {
    let yaml = "robot: { missed_cycle_limit: 4 }\nobjects: [{ from: assam_tea_box, position: [0.62, -0.05] }]\n";
    let sim = Simulation::new(&Scene::from_yaml(yaml, "silent.yaml").unwrap(), 1);
    let (errors, _arm_loop) = ramp_controller(&sim, 0..0, 30);
    sim.run_for(Duration::from_millis(2 * 33));
    assert!(
        sim.arm().read().unwrap().commanding,
        "3 missed cycles are tolerated"
    );
    sim.step();
    let mut arm = sim.arm();
    assert!(
        !arm.read().unwrap().commanding,
        "4 missed cycles stop the arm"
    );
    let hold = JointCommand::soft(arm.read().unwrap().q);
    assert!(matches!(arm.write(&hold), Err(DriverError::Faulted { .. })));
    arm.recover().unwrap();
    arm.write(&hold)
        .expect("commands are accepted after recover");
    assert!(errors.lock().unwrap().is_empty());
}

#[test]
fn the_measured_torques_carry_gravity_and_the_external_estimate_does_not() {
    // The arm stretched out horizontally from joint 2, in the air above the table.
    let yaml = "robot: { arm_q: [0, 1.5708, 0, 0, 0, 0, 0] }\nobjects: []\n";
    let sim = Simulation::new(&Scene::from_yaml(yaml, "stretched.yaml").unwrap(), 1);
    sim.run_for(Duration::from_millis(200));
    let state = sim.arm().read().unwrap();
    let m = sim.world().arm.masses.clone();
    // Worked by hand along the straight arm: distance of each centre of mass from joint 2's axis
    // (links 2..7: 0.1, 0.40 - 0.1, 0.40 + 0.1, 0.79 - 0.1, 0.79, 0.79 + 0.05; the hand
    // 0.79 + 0.078 + 0.095 - 0.04), from joint 4's (less 0.40) and from joint 6's (less 0.79).
    let d = [0.1, 0.3, 0.5, 0.69, 0.79, 0.84];
    let d_hand = 0.923;
    let about = |axis: f64, from: usize| {
        9.81 * (d[from - 1..]
            .iter()
            .zip(&m.link_mass[from..])
            .map(|(d, m)| m * (d - axis))
            .sum::<f64>()
            + m.hand_mass * (d_hand - axis))
    };
    let expected = [(1, about(0.0, 1)), (3, about(0.40, 3)), (5, about(0.79, 5))];
    assert!(expected[0].1 > 40.0, "joint 2 holds {} Nm", expected[0].1);
    for (j, e) in expected {
        assert!(
            (state.torque_measured[j].abs() - e).abs() < 0.5,
            "joint {}: measured {} Nm, gravity {e} Nm",
            j + 1,
            state.torque_measured[j]
        );
    }
    // Joint 1 turns about the vertical: gravity has no moment about it.
    assert!(state.torque_measured[0].abs() < 0.5);
    // The external estimate has gravity taken out: only its noise (0.3 Nm, 1 sigma) is left.
    assert!(
        state.torque_external.amax() < 1.5,
        "external {:?}",
        state.torque_external
    );
}

#[tokio::test(flavor = "current_thread")]
async fn an_endless_timeout_or_limit_neither_panics_nor_hangs() {
    let sim = sim();
    let hand = sim.hand();
    let open = HandCommand {
        target: HandJoints::pinch_open(),
        force_limit: 10.0,
    };
    // The fingers are already open: settled after a step, whatever the timeout.
    let state = sim
        .drive(hand.move_to(open, Duration::MAX), Duration::MAX)
        .await
        .expect("finished")
        .expect("settled");
    assert!(state.settled);
}

#[tokio::test(flavor = "current_thread")]
async fn the_unverified_head_range_and_finger_lengths_are_set_by_the_scene() {
    let yaml = "robot: { pan_range: [-0.6, 0.6], tilt_range: [-0.2, 1.0], finger_segments: [0.06, 0.035, 0.025] }
objects: []
";
    let sim = Simulation::new(&Scene::from_yaml(yaml, "robot.yaml").unwrap(), 1);
    let head = sim.pan_tilt();
    assert_eq!(
        (head.limits().pan, head.limits().tilt),
        ((-0.6, 0.6), (-0.2, 1.0))
    );
    let r = sim
        .drive(head.move_to(0.8, 0.5, 0.5), Duration::from_secs(1))
        .await;
    assert!(
        matches!(r, Some(Err(DriverError::LimitViolation { joint: 0, .. }))),
        "{r:?}"
    );
    // The fingers, straight, are as long as their segments in the model and in the world.
    let w = sim.world();
    assert_eq!(w.believed.hand.segment, [0.06, 0.035, 0.025]);
    assert_eq!(w.truth.hand.segment, [0.06, 0.035, 0.025]);
    let straight = rosie_drivers::FingerJoints::from_array([0.0; 3]);
    let chain = w
        .truth
        .hand
        .finger(rosie_drivers::Finger::Middle, &straight, 0.0);
    let length = (chain.tip() - chain.origin[0]).norm();
    assert!((length - 0.12).abs() < 1e-9, "finger {length} m");
    // The defaults are docs/hardware.md's.
    let d = Scene::from_yaml("objects: []\n", "d.yaml").unwrap();
    assert_eq!(d.robot.pan_range, [-1.57, 1.57]);
    assert_eq!(d.robot.tilt_range, [-1.3, 1.3]);
    assert_eq!(d.robot.finger_segments, [0.068, 0.030, 0.030]);
    // And nonsense is refused where it is.
    let bad = Scene::from_yaml("robot: { pan_range: [1, -1] }\n", "bad.yaml").unwrap_err();
    assert!(
        bad.to_string().contains("bad.yaml: robot.pan_range"),
        "{bad}"
    );
    let bad = Scene::from_yaml("robot: { tilt_range: [-0.5, 0.5] }\n", "bad.yaml").unwrap_err();
    assert!(
        bad.to_string().contains("robot.pan/tilt"),
        "default tilt 0.85 outside: {bad}"
    );
}
