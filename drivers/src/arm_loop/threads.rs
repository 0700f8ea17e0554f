//! The loop thread, in its two pacings, and the handle that stops any arm loop.
//!
//! A thread, not a tokio task: the arm wants an answer every 2 ms, and a task sharing a runtime
//! with perception and logging would be late whenever they are busy. The thread talks to the
//! rest of the program only through the cycle's lock-free buffers.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::{ArmCycle, CycleFlow, JitterStats, LoopError, Pacing};
use crate::arm::Arm;
use crate::hand::Hand;

/// How the loop thread runs (its pace comes from the arm, [`Arm::pacing`]).
#[derive(Debug, Clone, PartialEq)]
pub struct LoopConfig {
    /// Timer-paced only: busy-wait this long before each deadline instead of sleeping, trading
    /// a little CPU for precision (0 by default, kind to a shared machine).
    pub spin: Duration,
    /// Thread name (shows in `top -H`, `ps -L`).
    pub name: String,
}

impl Default for LoopConfig {
    fn default() -> Self {
        Self {
            spin: Duration::ZERO,
            name: "arm-loop".into(),
        }
    }
}

/// A running arm loop: a thread, or a cycle the simulator steps. Dropping it stops it.
#[must_use = "dropping the loop stops it at once"]
pub struct ArmLoop {
    inner: Inner,
}

enum Inner {
    Thread {
        stop: Arc<AtomicBool>,
        join: Option<JoinHandle<JitterStats>>,
    },
    Stepped {
        running: Box<dyn Fn() -> bool + Send>,
        detach: Option<Box<dyn FnOnce() -> JitterStats + Send>>,
    },
}

impl ArmLoop {
    /// A loop whose cycles a backend runs itself (the simulator's physics step): `running`
    /// says whether the backend still runs the cycle (it may have ended itself), `detach` takes
    /// the cycle out of the backend, stops the arm and returns the statistics.
    pub fn stepped(
        running: impl Fn() -> bool + Send + 'static,
        detach: impl FnOnce() -> JitterStats + Send + 'static,
    ) -> Self {
        Self {
            inner: Inner::Stepped {
                running: Box::new(running),
                detach: Some(Box::new(detach)),
            },
        }
    }

    /// Statistics for a stepped loop that ran `cycles` cycles, each exactly on time.
    pub fn stepped_stats(cycles: u64) -> JitterStats {
        JitterStats::on_time(cycles)
    }

    /// True while the loop runs (a thread's cycle may have ended it: a lost link).
    pub fn is_running(&self) -> bool {
        match &self.inner {
            Inner::Thread { join, .. } => join.as_ref().is_some_and(|j| !j.is_finished()),
            Inner::Stepped { running, detach } => detach.is_some() && running(),
        }
    }

    /// Stops the loop after its current cycle (the arm holds: [`Arm::stop`]) and returns its
    /// statistics.
    pub fn stop(mut self) -> Result<JitterStats, LoopError> {
        self.halt()
    }

    fn halt(&mut self) -> Result<JitterStats, LoopError> {
        match &mut self.inner {
            Inner::Thread { stop, join } => {
                stop.store(true, Ordering::Relaxed);
                match join.take() {
                    Some(j) => j.join().map_err(|_| LoopError::Panicked),
                    None => Ok(JitterStats::new()),
                }
            }
            Inner::Stepped { detach, .. } => {
                Ok(detach.take().map_or_else(JitterStats::new, |d| d()))
            }
        }
    }
}

impl Drop for ArmLoop {
    fn drop(&mut self) {
        let _ = self.halt();
    }
}

/// Runs `cycle` on `arm` in a thread of its own, paced as the arm says ([`Arm::pacing`]), with
/// the hand's latest reading (when there is a hand) handed to every cycle. The loop ends when
/// stopped or when the cycle says so (a lost link), and then stops the arm.
pub fn spawn_arm_loop<A: Arm + 'static>(
    arm: A,
    hand: Option<Arc<dyn Hand>>,
    mut cycle: impl ArmCycle + 'static,
    config: LoopConfig,
) -> Result<ArmLoop, LoopError> {
    let pacing = arm.pacing();
    let period = match pacing {
        Pacing::Device { nominal } | Pacing::Timer(nominal) => nominal,
    };
    if period.is_zero() {
        return Err(LoopError::ZeroPeriod);
    }
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    let join = std::thread::Builder::new()
        .name(config.name.clone())
        .spawn(move || {
            // Stops the arm however the loop ends: stopped, ended by its cycle, or unwinding
            // from a panic in the cycle.
            let mut guard = StopOnExit(arm);
            let arm = &mut guard.0;
            let mut stats = JitterStats::new();
            let mut one_cycle = |arm: &mut A| {
                let reading = hand.as_ref().and_then(|h| h.state().ok());
                cycle.run_cycle(arm, reading.as_ref())
            };
            match pacing {
                Pacing::Device { .. } => {
                    device_paced(arm, period, &flag, &mut stats, &mut one_cycle)
                }
                Pacing::Timer(_) => {
                    timer_paced(arm, period, config.spin, &flag, &mut stats, &mut one_cycle)
                }
            }
            stats
        })
        .map_err(|e| LoopError::Spawn(e.to_string()))?;
    Ok(ArmLoop {
        inner: Inner::Thread {
            stop,
            join: Some(join),
        },
    })
}

/// Owns the loop's arm and stops it when dropped, also while unwinding.
struct StopOnExit<A: Arm>(A);

impl<A: Arm> Drop for StopOnExit<A> {
    fn drop(&mut self) {
        let _ = self.0.stop();
    }
}

/// One cycle per measurement: `read` inside the cycle blocks until the device's datagram, so the
/// thread never sleeps. Lateness is how much longer than `period` a cycle came after the one
/// before; a gap of 1.5 periods or more counts the cycles it skipped.
fn device_paced<A>(
    arm: &mut A,
    period: Duration,
    stop: &AtomicBool,
    stats: &mut JitterStats,
    one_cycle: &mut impl FnMut(&mut A) -> CycleFlow,
) {
    let mut last: Option<Instant> = None;
    while !stop.load(Ordering::Relaxed) {
        if one_cycle(arm) == CycleFlow::Stop {
            break;
        }
        let now = Instant::now();
        if let Some(prev) = last {
            let interval = now - prev;
            stats.record(interval.saturating_sub(period));
            if interval >= period * 3 / 2 {
                let gone = (interval.as_secs_f64() / period.as_secs_f64()).round() as u64;
                stats.missed += gone.saturating_sub(1);
            }
        } else {
            stats.record(Duration::ZERO);
        }
        last = Some(now);
    }
}

/// Sleeps to absolute deadlines `start + k · period`, runs one cycle per deadline, and skips the
/// deadlines a slow cycle overran (keeping the phase).
fn timer_paced<A>(
    arm: &mut A,
    period: Duration,
    spin: Duration,
    stop: &AtomicBool,
    stats: &mut JitterStats,
    one_cycle: &mut impl FnMut(&mut A) -> CycleFlow,
) {
    let mut deadline = Instant::now() + period;
    while !stop.load(Ordering::Relaxed) {
        wait_until(deadline, spin);
        stats.record(Instant::now().saturating_duration_since(deadline));
        if one_cycle(arm) == CycleFlow::Stop {
            break;
        }
        deadline += period;
        let done = Instant::now();
        if done > deadline {
            let behind = (done - deadline).as_nanos() / period.as_nanos() + 1;
            stats.missed += u64::try_from(behind).unwrap_or(u64::MAX);
            deadline += period * u32::try_from(behind).unwrap_or(u32::MAX);
        }
    }
}

fn wait_until(deadline: Instant, spin: Duration) {
    let now = Instant::now();
    if deadline <= now {
        return;
    }
    let remaining = deadline - now;
    if remaining > spin {
        std::thread::sleep(remaining - spin);
    }
    while Instant::now() < deadline {
        std::hint::spin_loop();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::{ArmState, JointCommand, JointVector};
    use crate::error::DriverError;
    use crate::lwr4::Lwr4;
    use std::sync::Mutex;
    use std::sync::atomic::AtomicU64;
    use std::sync::mpsc;

    /// An arm whose `read` waits on a channel (a "datagram" per cycle) or returns at once.
    struct TestArm {
        model: Lwr4,
        pacing: Pacing,
        datagrams: Option<mpsc::Receiver<Duration>>,
        stopped: Arc<AtomicBool>,
    }

    impl Arm for TestArm {
        fn pacing(&self) -> Pacing {
            self.pacing
        }
        fn model(&self) -> &Lwr4 {
            &self.model
        }
        fn read(&mut self) -> Result<ArmState, DriverError> {
            let stamp = match &self.datagrams {
                Some(rx) => rx.recv_timeout(Duration::from_millis(100)).map_err(|_| {
                    DriverError::Timeout {
                        device: "arm",
                        what: "a measurement",
                        after: Duration::from_millis(100),
                    }
                })?,
                None => Duration::ZERO,
            };
            Ok(ArmState {
                stamp,
                q: JointVector::zeros(),
                q_commanded: JointVector::zeros(),
                torque_measured: JointVector::zeros(),
                torque_external: JointVector::zeros(),
                commanding: true,
            })
        }
        fn write(&mut self, _: &JointCommand) -> Result<(), DriverError> {
            Ok(())
        }
        fn recover(&mut self) -> Result<(), DriverError> {
            Ok(())
        }
        fn stop(&mut self) -> Result<(), DriverError> {
            self.stopped.store(true, Ordering::SeqCst);
            Ok(())
        }
    }

    fn arm(
        pacing: Pacing,
        datagrams: Option<mpsc::Receiver<Duration>>,
    ) -> (TestArm, Arc<AtomicBool>) {
        let stopped = Arc::new(AtomicBool::new(false));
        let arm = TestArm {
            model: Lwr4::default(),
            pacing,
            datagrams,
            stopped: stopped.clone(),
        };
        (arm, stopped)
    }

    #[test]
    fn a_timer_paced_loop_runs_periodically_counts_overruns_and_stops_the_arm() {
        let count = Arc::new(AtomicU64::new(0));
        let c = count.clone();
        let (arm, stopped) = arm(Pacing::Timer(Duration::from_millis(2)), None);
        let running = spawn_arm_loop(
            arm,
            None,
            move |_: &mut dyn Arm, _: Option<&crate::HandState>| {
                // Every tenth cycle overruns by about two periods.
                if c.fetch_add(1, Ordering::Relaxed) % 10 == 9 {
                    std::thread::sleep(Duration::from_millis(5));
                }
                CycleFlow::Continue
            },
            LoopConfig::default(),
        )
        .unwrap();
        while count.load(Ordering::Relaxed) < 40 {
            std::thread::sleep(Duration::from_millis(5));
        }
        let stats = running.stop().unwrap();
        assert!(stats.cycles >= 40);
        assert!(stats.missed >= 4, "{}", stats.missed);
        assert!(stats.percentile(0.5) <= stats.max());
        assert!(stopped.load(Ordering::SeqCst), "the arm was not stopped");
    }

    #[test]
    fn a_device_paced_loop_answers_every_datagram_once_and_ends_when_the_cycle_says_so() {
        let (tx, rx) = mpsc::channel();
        let (arm, stopped) = arm(
            Pacing::Device {
                nominal: Duration::from_millis(2),
            },
            Some(rx),
        );
        let seen = Arc::new(Mutex::new(Vec::new()));
        let log = seen.clone();
        let running = spawn_arm_loop(
            arm,
            None,
            move |arm: &mut dyn Arm, _: Option<&crate::HandState>| match arm.read() {
                Ok(state) => {
                    log.lock().unwrap().push(state.stamp);
                    CycleFlow::Continue
                }
                Err(_) => CycleFlow::Stop,
            },
            LoopConfig::default(),
        )
        .unwrap();
        // The "controller" sends 50 datagrams, one every 2 ms, then falls silent.
        for k in 1..=50u64 {
            tx.send(Duration::from_millis(2 * k)).unwrap();
            std::thread::sleep(Duration::from_millis(2));
        }
        while running.is_running() {
            std::thread::sleep(Duration::from_millis(10));
        }
        let stats = running.stop().unwrap();
        let seen = seen.lock().unwrap().clone();
        let sent: Vec<Duration> = (1..=50).map(|k| Duration::from_millis(2 * k)).collect();
        assert_eq!(seen, sent, "each datagram answered once, in order");
        assert_eq!(
            stats.cycles, 50,
            "the silent device's timeout ended the loop"
        );
        assert!(stopped.load(Ordering::SeqCst), "the arm was not stopped");
    }

    #[test]
    fn a_cycle_that_panics_ends_the_loop_and_the_arm_is_stopped() {
        let (arm, stopped) = arm(Pacing::Timer(Duration::from_millis(2)), None);
        let mut n = 0;
        let running = spawn_arm_loop(
            arm,
            None,
            move |_: &mut dyn Arm, _: Option<&crate::HandState>| {
                n += 1;
                assert!(n < 5, "a bug in the cycle");
                CycleFlow::Continue
            },
            LoopConfig::default(),
        )
        .unwrap();
        while running.is_running() {
            std::thread::sleep(Duration::from_millis(5));
        }
        assert_eq!(running.stop().err(), Some(LoopError::Panicked));
        assert!(stopped.load(Ordering::SeqCst), "the arm was not stopped");
    }

    #[test]
    fn a_zero_period_is_refused() {
        let (arm, _) = arm(Pacing::Timer(Duration::ZERO), None);
        let r = spawn_arm_loop(
            arm,
            None,
            |_: &mut dyn Arm, _: Option<&crate::HandState>| CycleFlow::Continue,
            LoopConfig::default(),
        );
        assert_eq!(r.err(), Some(LoopError::ZeroPeriod));
    }

    #[test]
    fn a_stepped_loop_detaches_once() {
        let detached = Arc::new(AtomicU64::new(0));
        let d = detached.clone();
        let running = ArmLoop::stepped(
            || true,
            move || {
                d.fetch_add(1, Ordering::SeqCst);
                ArmLoop::stepped_stats(7)
            },
        );
        assert!(running.is_running());
        let stats = running.stop().unwrap();
        assert_eq!((stats.cycles, stats.missed), (7, 0));
        assert_eq!(detached.load(Ordering::SeqCst), 1);
    }
}
