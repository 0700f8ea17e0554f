//! What halting a skill does to the simulated devices: a move whose future is dropped stops its
//! device (the driver traits' rule), `stop` stops it at once, and stopping the arm's loop leaves
//! the arm holding where it is.

use std::time::Duration;

#[path = "support/creep.rs"]
mod creep;
use creep::creep_joint_1;

use rosie_drivers::arm_loop::CycleFlow;
use rosie_drivers::{Arm, Hand, HandCommand, HandJoints, HandState, PanTilt};
use rosie_sim::{Scene, Simulation};

fn sim() -> Simulation {
    Simulation::new(&Scene::from_yaml("objects: []\n", "empty.yaml").unwrap(), 2)
}

fn close() -> HandCommand {
    HandCommand {
        target: HandJoints::pinch_closed(),
        force_limit: 10.0,
    }
}

fn distance(a: &HandJoints, b: &HandJoints) -> f64 {
    a.to_array()
        .iter()
        .zip(b.to_array())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[tokio::test(flavor = "current_thread")]
async fn a_dropped_hand_move_stops_the_fingers_where_they_are() {
    let sim = sim();
    let hand = sim.hand();
    let start = hand.state().unwrap().joints;
    // Cancelled 60 ms in, as a halt cancels the skill awaiting it.
    let r = sim
        .drive(
            hand.move_to(close(), Duration::from_secs(3)),
            Duration::from_millis(60),
        )
        .await;
    assert!(r.is_none(), "the move should still be running at 60 ms");
    let at_drop = hand.state().unwrap().joints;
    assert!(
        distance(&start, &at_drop) > 0.01,
        "the fingers had not moved"
    );
    sim.run_for(Duration::from_secs(1));
    let later = hand.state().unwrap();
    assert!(
        distance(&at_drop, &later.joints) < 0.01,
        "the fingers kept closing after the move was dropped: {:.3} rad",
        distance(&at_drop, &later.joints)
    );
    assert!(distance(&later.joints, &HandJoints::pinch_closed()) > 0.1);
}

#[tokio::test(flavor = "current_thread")]
async fn a_finished_hand_move_keeps_its_target() {
    let sim = sim();
    let hand = sim.hand();
    let done = sim
        .drive(
            hand.move_to(close(), Duration::from_secs(3)),
            Duration::from_secs(4),
        )
        .await
        .unwrap()
        .unwrap();
    assert!(done.settled);
    sim.run_for(Duration::from_millis(500));
    // Still pressing toward the commanded target, not stopped where it settled.
    let target = hand.limits().clamp(&HandJoints::pinch_closed());
    assert_eq!(sim.world().hand.target, target);
    let now = hand.state().unwrap().joints;
    assert!(distance(&now, &target) <= distance(&done.joints, &target) + 1e-9);
}

#[test]
fn hand_stop_stops_the_fingers_at_once() {
    let sim = sim();
    let hand = sim.hand();
    hand.command(&close()).unwrap();
    sim.run_for(Duration::from_millis(60));
    hand.stop().unwrap();
    let at_stop = hand.state().unwrap().joints;
    sim.run_for(Duration::from_secs(1));
    assert!(distance(&at_stop, &hand.state().unwrap().joints) < 0.01);
}

#[tokio::test(flavor = "current_thread")]
async fn a_dropped_head_move_halts_the_head_and_stop_halts_it_too() {
    let sim = sim();
    let head = sim.pan_tilt();
    let r = sim
        .drive(head.move_to(1.2, 0.6, 0.5), Duration::from_millis(400))
        .await;
    assert!(r.is_none(), "the move should still be running at 0.4 s");
    let at_drop = head.state().unwrap();
    sim.run_for(Duration::from_secs(2));
    let later = head.state().unwrap();
    assert!(!later.moving);
    assert!(
        (later.pan - at_drop.pan).abs() < 0.02 && (later.tilt - at_drop.tilt).abs() < 0.02,
        "the head went on from ({:.3}, {:.3}) to ({:.3}, {:.3})",
        at_drop.pan,
        at_drop.tilt,
        later.pan,
        later.tilt
    );
    // A move never polled commands nothing.
    let start = head.state().unwrap();
    drop(head.move_to(-1.0, 0.0, 0.5));
    sim.run_for(Duration::from_millis(300));
    assert_eq!(head.state().unwrap().pan, start.pan);
    assert_eq!(sim.world().pan_tilt.target, (start.pan, start.tilt));
    // A command and an explicit stop.
    let r = sim
        .drive(head.move_to(-1.0, 0.0, 0.5), Duration::from_millis(300))
        .await;
    assert!(r.is_none());
    head.stop().unwrap();
    let at_stop = head.state().unwrap();
    sim.run_for(Duration::from_secs(1));
    assert!((head.state().unwrap().pan - at_stop.pan).abs() < 0.02);
}

#[test]
fn stopping_the_arm_loop_leaves_the_arm_holding_and_out_of_command_mode() {
    let sim = sim();
    let arm_loop = sim.run_arm_cycle(creep_joint_1(|_| {}));
    sim.run_for(Duration::from_millis(500));
    let moving = sim.arm().read().unwrap();
    let stats = arm_loop.stop().unwrap();
    assert_eq!(stats.cycles, 250);
    // No more commands: a commanding remote that fell silent would fault the arm within a few
    // cycles; a stopped loop left command mode, so the arm brakes and holds without a fault.
    sim.run_for(Duration::from_secs(2));
    let held = sim.arm().read().unwrap();
    assert!(
        held.commanding,
        "the arm faulted: {:?}",
        sim.world().arm.fault
    );
    assert!(
        !sim.world().arm.commanding,
        "the arm is still in command mode"
    );
    assert!((held.q[0] - moving.q[0]).abs() < 0.05, "the arm kept going");
    let settled = sim.arm().read().unwrap();
    sim.run_for(Duration::from_millis(500));
    assert!(
        (sim.arm().read().unwrap().q[0] - settled.q[0]).abs() < 1e-4,
        "not at rest"
    );
}

#[test]
fn stopping_a_stepped_loop_while_another_thread_steps_does_not_deadlock() {
    for round in 0..20 {
        let sim = sim();
        let arm_loop = sim.run_arm_cycle(|arm: &mut dyn Arm, _: Option<&HandState>| {
            let _ = arm.read();
            CycleFlow::Continue
        });
        let stepper = {
            let sim = sim.clone();
            std::thread::spawn(move || {
                for _ in 0..500 {
                    sim.step();
                }
            })
        };
        std::thread::sleep(Duration::from_micros(200 * round));
        let (done_tx, done_rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let _ = arm_loop.stop();
            let _ = done_tx.send(());
        });
        // A hang guard, not a timing check: a deadlock never answers.
        done_rx
            .recv_timeout(Duration::from_secs(60))
            .unwrap_or_else(|_| panic!("round {round}: stopping the loop deadlocked"));
        stepper.join().unwrap();
    }
}

#[test]
fn a_stepped_cycle_that_ends_itself_is_no_longer_running_and_keeps_its_count() {
    let sim = sim();
    let mut n = 0;
    let arm_loop = sim.run_arm_cycle(move |_: &mut dyn Arm, _: Option<&HandState>| {
        n += 1;
        if n == 3 {
            CycleFlow::Stop
        } else {
            CycleFlow::Continue
        }
    });
    assert!(arm_loop.is_running());
    sim.run_for(Duration::from_millis(20));
    assert!(!arm_loop.is_running());
    assert_eq!(arm_loop.stop().unwrap().cycles, 3);
}

#[test]
fn a_replaced_stepped_cycle_is_no_longer_running() {
    let sim = sim();
    let first = sim.run_arm_cycle(|_: &mut dyn Arm, _: Option<&HandState>| CycleFlow::Continue);
    sim.run_for(Duration::from_millis(10));
    let second = sim.run_arm_cycle(|_: &mut dyn Arm, _: Option<&HandState>| CycleFlow::Continue);
    assert!(!first.is_running() && second.is_running());
    // Stopping the stale handle leaves the new cycle attached.
    assert_eq!(first.stop().unwrap().cycles, 5);
    sim.run_for(Duration::from_millis(10));
    assert!(second.is_running());
    assert_eq!(second.stop().unwrap().cycles, 5);
}
