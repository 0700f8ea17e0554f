//! Jitter of the arm's real-time loop: the timer-paced thread of `rosie_drivers::arm_loop`
//! running the full motion controller (vector field with 20 spherical repellers and the table,
//! weighted DLS IK at 240 Hz, limits, integration) at 500 Hz, while a "skill" thread changes the
//! goal every three seconds through the lock-free handle. The arm is a loopback (the measurement
//! is the last command, stamped on the wall clock), so what is measured is the thread's
//! scheduling and the controller's cost, not a network.
//!
//! ```text
//! cargo run --release -p rosie-skills --example arm_loop_jitter -- --seconds 60 --hz 500 [--spin-us 0]
//! ```
//!
//! Prints wake-up lateness p50, p99, p99.9 and max, missed deadlines, and how many of the goals
//! were reached within their 3 s (counted on the reports *about that goal*, by id). The scene is
//! in `support/jitter_scene.rs`, shared with `tests/motion_jitter_scene.rs`, which checks on the
//! virtual clock that every goal is reachable in 3 s: here, fewer arrivals than goals means the
//! loop itself fell behind.

#[path = "support/jitter_scene.rs"]
mod scene;

use std::time::{Duration, Instant};

use rosie_drivers::arm_loop::{LoopConfig, Pacing, spawn_arm_loop};
use rosie_drivers::frames::RobotModel;
use rosie_drivers::ik::TaskWeights;
use rosie_drivers::{Arm, ArmState, DriverError, JointCommand, JointVector, Lwr4};
use rosie_skills::motion::{MotionConfig, MotionStatus, motion_loop};

/// An arm whose measured position is its last command: the loop's timing without hardware.
struct LoopbackArm {
    model: Lwr4,
    q: JointVector,
    origin: Instant,
    period: Duration,
}

impl Arm for LoopbackArm {
    /// `read` returns at once: the loop keeps time with its own deadlines.
    fn pacing(&self) -> Pacing {
        Pacing::Timer(self.period)
    }
    fn model(&self) -> &Lwr4 {
        &self.model
    }
    fn read(&mut self) -> Result<ArmState, DriverError> {
        Ok(ArmState {
            stamp: self.origin.elapsed(),
            q: self.q,
            q_commanded: self.q,
            torque_measured: JointVector::zeros(),
            torque_external: JointVector::zeros(),
            commanding: true,
        })
    }
    fn write(&mut self, command: &JointCommand) -> Result<(), DriverError> {
        command.validate("arm")?;
        self.q = command.q;
        Ok(())
    }
    fn recover(&mut self) -> Result<(), DriverError> {
        Ok(())
    }
    fn stop(&mut self) -> Result<(), DriverError> {
        Ok(())
    }
}

fn arg(args: &[String], name: &str, default: f64) -> Result<f64, String> {
    match args.iter().position(|a| a == name) {
        None => Ok(default),
        Some(i) => args
            .get(i + 1)
            .and_then(|v| v.parse().ok())
            .filter(|v: &f64| v.is_finite() && *v >= 0.0)
            .ok_or_else(|| format!("{name} needs a number >= 0")),
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let seconds = arg(&args, "--seconds", 60.0)?;
    let hz = arg(&args, "--hz", 500.0)?;
    let spin = arg(&args, "--spin-us", 0.0)?;
    if hz <= 0.0 {
        return Err("--hz must be > 0".into());
    }
    let robot = RobotModel::default();
    let (mut handle, driver) = motion_loop(robot.arm.clone(), MotionConfig::for_robot(&robot))?;
    let arm = LoopbackArm {
        model: robot.arm.clone(),
        q: scene::start(),
        origin: Instant::now(),
        period: Duration::from_secs_f64(1.0 / hz),
    };
    let config = LoopConfig {
        spin: Duration::from_secs_f64(spin * 1e-6),
        ..Default::default()
    };
    let thread = spawn_arm_loop(arm, None, driver, config)?;
    let goals = scene::goals();
    let start = Instant::now();
    let mut n = 0;
    let mut arrivals = 0;
    let mut stalls = 0;
    while start.elapsed().as_secs_f64() < seconds && thread.is_running() {
        let id = handle.move_to(scene::field(goals[n % 2]), TaskWeights::default())?;
        n += 1;
        let until = Instant::now() + Duration::from_secs(3);
        let mut arrived = false;
        let mut stalled = false;
        while Instant::now() < until && start.elapsed().as_secs_f64() < seconds {
            std::thread::sleep(Duration::from_millis(20));
            let p = handle.progress();
            if p.target == id {
                arrived |= p.status == MotionStatus::Arrived;
                stalled |= p.status == MotionStatus::Stalled;
            }
        }
        arrivals += arrived as u32;
        stalls += stalled as u32;
    }
    let last = handle.progress();
    let stats = thread.stop()?;
    let us = |d: Duration| d.as_secs_f64() * 1e6;
    println!(
        "arm loop at {hz} Hz for {seconds} s (spin {spin} us): {} cycles",
        stats.cycles
    );
    println!(
        "wake-up lateness: p50 {:.0} us, p99 {:.0} us, p99.9 {:.0} us, max {:.0} us; missed deadlines: {}",
        us(stats.percentile(0.5)),
        us(stats.percentile(0.99)),
        us(stats.percentile(0.999)),
        us(stats.max()),
        stats.missed
    );
    println!(
        "goals set: {n}, reached within 3 s: {arrivals}/{n}, stalled: {stalls}; last report: {:?} at {:.1} mm",
        last.status,
        last.distance * 1e3
    );
    Ok(())
}
