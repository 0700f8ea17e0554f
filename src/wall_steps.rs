//! Stepping a simulation on the wall clock, for the peers that stand in for hardware.
//!
//! A simulated device peer is the robot's side of a real protocol: its simulation must keep
//! wall time as hardware does, one 2 ms step per 2 ms, so that the remote side sees datagrams
//! at the real rate. Steps run on absolute deadlines (`start + k * step`, lateness never
//! accumulates); a step that overran is not made up by stepping twice (the robot's time falls
//! behind instead, and the overrun is counted).

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use rosie_sim::Simulation;

/// What a stepping run did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct WallSteps {
    /// Steps taken.
    pub steps: u64,
    /// Steps that started more than a step late.
    pub overruns: u64,
}

/// Steps `sim` every 2 ms of wall time until `stop` is set or `limit` has passed.
pub fn step_in_real_time(
    sim: &Simulation,
    stop: &AtomicBool,
    limit: Option<Duration>,
) -> WallSteps {
    let step = rosie_drivers::ARM_CYCLE;
    let start = Instant::now();
    let mut done = WallSteps::default();
    let mut deadline = start;
    while !stop.load(Ordering::Relaxed) && limit.is_none_or(|l| start.elapsed() < l) {
        let now = Instant::now();
        if deadline > now {
            std::thread::sleep(deadline - now);
        } else if now - deadline > step {
            done.overruns += 1;
            deadline = now;
        }
        sim.step();
        done.steps += 1;
        deadline += step;
    }
    done
}

/// Steps `sim` (as fast as it goes) until `work`, running on another thread, is done, and
/// returns its result: what a remote side that needs the robot's datagrams to connect or to
/// stop is run under, while the simulation's own thread plays the robot.
pub fn step_until<T: Send + 'static>(
    sim: &Simulation,
    work: impl FnOnce() -> T + Send + 'static,
) -> std::thread::Result<T> {
    let handle = std::thread::spawn(work);
    while !handle.is_finished() {
        sim.step();
    }
    handle.join()
}
