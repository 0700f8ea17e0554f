//! The controller's cycle, timed one by one, in the bench's most crowded state: the arm driven
//! at the bench's goal (`support/motion_scene.rs`) from the bench's start, following every
//! command exactly, for 20,000 cycles (40 s of arm time), ending pressed against the spheres
//! 13 cm short of a goal it cannot reach. Prints the quantiles of the cycle times (the 240 Hz IK
//! runs on a little under half of the cycles, so the upper quantiles are the IK cycles) and how
//! the move ended. BENCHMARKS.md, "Arm motion (skills/)".
//!
//! ```sh
//! taskset -c 1 cargo run --release -p rosie-skills --example motion_cycle_times
//! ```
//!
//! Wall-clock figures of a shared machine: read them beside criterion's, not as a bound.

#[path = "support/motion_scene.rs"]
mod motion_scene;

use std::time::{Duration, Instant};

use rosie_drivers::frames::RobotModel;
use rosie_drivers::{ArmState, JointVector};
use rosie_skills::motion::{MotionConfig, MotionController};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let robot = RobotModel::default();
    let mut controller = MotionController::new(robot.arm.clone(), MotionConfig::for_robot(&robot))?;
    let target = motion_scene::target();
    let q = JointVector::from_column_slice(&[-0.6, 0.6, 0.1, -1.4, 0.1, 0.8, 0.0]);
    let mut state = ArmState {
        stamp: Duration::ZERO,
        q,
        q_commanded: q,
        torque_measured: JointVector::zeros(),
        torque_external: JointVector::zeros(),
        commanding: true,
    };
    let mut times = Vec::with_capacity(20_000);
    for _ in 0..20_000 {
        state.stamp += Duration::from_millis(2);
        let started = Instant::now();
        let command = controller.cycle(&state, &target)?;
        times.push(started.elapsed().as_secs_f64() * 1e6);
        state.q = command.q;
        state.q_commanded = command.q;
    }
    times.sort_by(f64::total_cmp);
    let at = |p: f64| times[((times.len() - 1) as f64 * p).round() as usize];
    let p = controller.progress();
    println!(
        "cycle times: p50 {:.1} us, p90 {:.1} us, p99 {:.1} us, max {:.1} us; the move ended {:?}, {:.1} mm from its goal",
        at(0.5),
        at(0.9),
        at(0.99),
        at(1.0),
        p.status,
        p.distance * 1e3
    );
    Ok(())
}
