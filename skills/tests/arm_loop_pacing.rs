//! One motion controller, paced two ways, with the same code and the same answer:
//!
//! - **by the device**: a controller peer sends the arm's measurement as a "datagram" over a
//!   channel every 2 ms, the shape of the FRI backend; the loop thread blocks on receive, answers
//!   each with one command, and the peer applies it to the simulated arm and steps the physics
//!   (lock-step: it waits for the answer, so a loaded machine slows the test but cannot change
//!   it);
//! - **by the simulator**: no thread; the physics step runs the same cycle.
//!
//! The goal is set before either loop starts, so both see the same measurements in the same
//! order and must command the same joints, cycle for cycle.

use std::sync::mpsc;
use std::time::{Duration, Instant};

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rosie_drivers::arm_loop::{LoopConfig, Pacing, spawn_arm_loop};
use rosie_drivers::frames::RobotModel;
use rosie_drivers::ik::TaskWeights;
use rosie_drivers::{ARM_CYCLE, Arm, ArmState, DriverError, JointCommand, JointVector, Lwr4};
use rosie_sim::{Scene, Simulation};
use rosie_skills::motion::{
    Attractor, MotionConfig, MotionHandle, MotionStatus, PlaneRepeller, VectorField, motion_loop,
};

const TABLE: f64 = 0.75;
/// 6 s of robot time: the goal is reached in about 2.
const CYCLES: u64 = 3000;
const SCENE: &str = "objects: []\nrobot: { arm_q: [0.0, -0.4, 0.0, 1.5, 0.0, -1.0, 0.0] }\n";

fn goal() -> Isometry3<f64> {
    let palm_down = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::PI);
    Isometry3::from_parts(Translation3::new(0.55, -0.10, 1.0), palm_down)
}

/// A simulation and a controller with its goal already set.
fn rig(seed: u64) -> (Simulation, MotionHandle, rosie_skills::motion::MotionDriver) {
    let sim = Simulation::new(&Scene::from_yaml(SCENE, "inline").unwrap(), seed);
    let robot: RobotModel = sim.world().believed.clone();
    let (mut handle, driver) =
        motion_loop(robot.arm.clone(), MotionConfig::for_robot(&robot)).unwrap();
    let field = VectorField {
        attractor: Some(Attractor::new(goal())),
        planes: vec![PlaneRepeller::table(TABLE)],
        spheres: vec![],
    };
    handle.move_to(field, TaskWeights::default()).unwrap();
    (sim, handle, driver)
}

/// The robot side of a channel "FRI" link: a measurement out, a command back, per cycle.
struct ChannelArm {
    model: Lwr4,
    measurements: mpsc::Receiver<ArmState>,
    commands: mpsc::Sender<JointCommand>,
}

impl Arm for ChannelArm {
    fn pacing(&self) -> Pacing {
        Pacing::Device { nominal: ARM_CYCLE }
    }
    fn model(&self) -> &Lwr4 {
        &self.model
    }
    fn read(&mut self) -> Result<ArmState, DriverError> {
        self.measurements
            .recv_timeout(Duration::from_secs(5))
            .map_err(|e| DriverError::ConnectionLost {
                device: "arm",
                reason: e.to_string(),
            })
    }
    fn write(&mut self, command: &JointCommand) -> Result<(), DriverError> {
        self.commands
            .send(command.clone())
            .map_err(|e| DriverError::ConnectionLost {
                device: "arm",
                reason: e.to_string(),
            })
    }
    fn recover(&mut self) -> Result<(), DriverError> {
        Ok(())
    }
    fn stop(&mut self) -> Result<(), DriverError> {
        Ok(())
    }
}

/// Joint positions after every cycle.
type Trace = Vec<JointVector>;

fn device_paced(seed: u64) -> (Trace, MotionStatus) {
    let (sim, mut handle, driver) = rig(seed);
    let (to_loop, measurements) = mpsc::channel();
    let (commands, from_loop) = mpsc::channel();
    let arm = ChannelArm {
        model: sim.world().believed.arm.clone(),
        measurements,
        commands,
    };
    let running = spawn_arm_loop(arm, None, driver, LoopConfig::default()).unwrap();
    // The controller peer: a datagram every 2 ms, the answer applied before the physics step.
    let mut sim_arm = sim.arm();
    let mut trace = Trace::new();
    let mut deadline = Instant::now();
    for _ in 0..CYCLES {
        to_loop.send(sim_arm.read().unwrap()).unwrap();
        let command: JointCommand = from_loop.recv().expect("an answer to every datagram");
        sim_arm.write(&command).unwrap();
        sim.step();
        trace.push(sim.world().arm.q);
        deadline += ARM_CYCLE;
        std::thread::sleep(deadline.saturating_duration_since(Instant::now()));
    }
    // The report of (at the latest) the cycle before the last: read before the link closes,
    // which ends the loop with a Faulted report.
    let status = handle.progress().status;
    drop(to_loop);
    let stats = running.stop().unwrap();
    // (The read that found the link closed ended the loop and is not a cycle.)
    assert_eq!(stats.cycles, CYCLES, "one cycle per datagram");
    (trace, status)
}

fn stepped(seed: u64) -> (Trace, MotionStatus) {
    let (sim, mut handle, driver) = rig(seed);
    let mut trace = Trace::new();
    // The device-paced loop runs without a hand; so does this one (the same cycle, its finger
    // capsules left in the open pre-shape), so that only the pacing differs.
    let mut driver = driver;
    let running = sim.run_arm_cycle(
        move |arm: &mut dyn Arm, _: Option<&rosie_drivers::HandState>| {
            let _ = driver.run_once(arm);
            rosie_drivers::arm_loop::CycleFlow::Continue
        },
    );
    for _ in 0..CYCLES {
        sim.step();
        trace.push(sim.world().arm.q);
    }
    let stats = running.stop().unwrap();
    assert_eq!(stats.cycles, CYCLES);
    (trace, handle.progress().status)
}

#[test]
fn device_paced_and_stepped_loops_command_the_same_motion() {
    let (by_device, device_status) = device_paced(3);
    let (by_step, step_status) = stepped(3);
    assert_eq!(device_status, MotionStatus::Arrived);
    assert_eq!(step_status, MotionStatus::Arrived);
    assert_eq!(by_device.len(), by_step.len());
    for (k, (a, b)) in by_device.iter().zip(&by_step).enumerate() {
        assert_eq!(a, b, "the joints differ after cycle {k}");
    }
    let moved = (by_step[0] - by_step[by_step.len() - 1]).amax();
    assert!(moved > 0.1, "the arm hardly moved ({moved} rad)");
}
