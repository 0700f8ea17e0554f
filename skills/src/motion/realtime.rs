//! The arm's loop on the real robot: a periodic thread with absolute deadlines.
//!
//! Not a tokio task: the FRI controller wants an answer to every 2 ms datagram, and a task that
//! shares a runtime with perception and logging would be late whenever they are busy. The thread
//! sleeps to an *absolute* deadline (`start + k · period`, so lateness never accumulates), runs
//! one cycle, and counts how late it woke and which deadlines it missed. It talks to the rest of
//! the program only through the driver's lock-free buffers (see [`crate::motion::channel`]); it
//! takes no lock and allocates nothing per cycle.
//!
//! Scheduling: std has no real-time priority; on the robot start the program under
//! `chrt -f 80` (SCHED_FIFO, inherited by this thread) and keep a core for it (`taskset`,
//! `isolcpus`). `spin` trades a little CPU for precision: the thread sleeps until `spin` before
//! the deadline and busy-waits the rest (0 by default, kind to a shared machine).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use rosie_drivers::{ARM_CYCLE, Arm, DriverError};

use super::control_loop::MotionDriver;
use super::error::MotionError;

/// How the periodic thread runs.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicConfig {
    pub period: Duration,
    /// Busy-wait this long before each deadline instead of sleeping.
    pub spin: Duration,
    /// Thread name (shows in `top -H`, `ps -L`).
    pub name: String,
}

impl Default for PeriodicConfig {
    fn default() -> Self {
        Self {
            period: ARM_CYCLE,
            spin: Duration::ZERO,
            name: "arm-loop".into(),
        }
    }
}

/// Wake-up lateness and missed deadlines of a periodic thread.
#[derive(Debug, Clone, PartialEq)]
pub struct JitterStats {
    pub cycles: u64,
    /// Deadlines passed while a cycle was still running (those cycles were skipped).
    pub missed: u64,
    /// Lateness histogram in microsecond bins; later wake-ups land in `overflow`.
    histogram: Vec<u64>,
    overflow: u64,
    max: Duration,
}

/// Bins of the lateness histogram: 1 us each, up to 50 ms.
const BINS: usize = 50_000;

impl JitterStats {
    fn new() -> Self {
        Self {
            cycles: 0,
            missed: 0,
            histogram: vec![0; BINS],
            overflow: 0,
            max: Duration::ZERO,
        }
    }

    fn record(&mut self, lateness: Duration) {
        self.cycles += 1;
        self.max = self.max.max(lateness);
        match self.histogram.get_mut(lateness.as_micros() as usize) {
            Some(bin) => *bin += 1,
            None => self.overflow += 1,
        }
    }

    /// The lateness below which a fraction `p` (0..1) of the wake-ups fell (1 us resolution;
    /// the maximum when it lies beyond the histogram).
    pub fn percentile(&self, p: f64) -> Duration {
        let want = ((self.cycles as f64) * p.clamp(0.0, 1.0)).ceil() as u64;
        let mut seen = 0;
        for (us, n) in self.histogram.iter().enumerate() {
            seen += n;
            if seen >= want.max(1) {
                return Duration::from_micros(us as u64 + 1);
            }
        }
        self.max
    }

    pub fn max(&self) -> Duration {
        self.max
    }
}

/// A running periodic thread.
pub struct PeriodicThread {
    stop: Arc<AtomicBool>,
    join: Option<JoinHandle<JitterStats>>,
}

impl PeriodicThread {
    /// Run `body` every `config.period` until it returns `false` or the thread is stopped.
    pub fn spawn(
        config: PeriodicConfig,
        mut body: impl FnMut() -> bool + Send + 'static,
    ) -> Result<Self, MotionError> {
        if config.period.is_zero() {
            return Err(MotionError::InvalidParameter {
                what: "period",
                reason: "must be > 0".into(),
            });
        }
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let join = std::thread::Builder::new()
            .name(config.name.clone())
            .spawn(move || {
                let mut stats = JitterStats::new();
                let period = config.period;
                let mut deadline = Instant::now() + period;
                while !flag.load(Ordering::Relaxed) {
                    wait_until(deadline, config.spin);
                    stats.record(Instant::now().saturating_duration_since(deadline));
                    if !body() {
                        break;
                    }
                    deadline += period;
                    let done = Instant::now();
                    if done > deadline {
                        // Overran: skip the deadlines already gone, keeping the phase.
                        let behind = (done - deadline).as_nanos() / period.as_nanos() + 1;
                        stats.missed += behind as u64;
                        deadline += period * behind as u32;
                    }
                }
                stats
            })
            .map_err(|e| MotionError::Loop(e.to_string()))?;
        Ok(Self {
            stop,
            join: Some(join),
        })
    }

    /// True while the thread runs.
    pub fn is_running(&self) -> bool {
        self.join.as_ref().is_some_and(|j| !j.is_finished())
    }

    /// Stop the thread and return its statistics.
    pub fn stop(mut self) -> Result<JitterStats, MotionError> {
        self.stop.store(true, Ordering::Relaxed);
        self.join
            .take()
            .ok_or_else(|| MotionError::Loop("already stopped".into()))?
            .join()
            .map_err(|_| MotionError::Loop("the periodic thread panicked".into()))
    }
}

impl Drop for PeriodicThread {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(j) = self.join.take() {
            let _ = j.join();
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

/// Run `driver` on `arm` in a periodic thread. A fault the arm reports (limit, refused command)
/// keeps the loop running — the driver holds the arm and reports `Faulted` until recovered —
/// but a lost link ends it.
pub fn spawn_arm_loop<A: Arm + 'static>(
    mut arm: A,
    mut driver: MotionDriver,
    config: PeriodicConfig,
) -> Result<PeriodicThread, MotionError> {
    PeriodicThread::spawn(config, move || {
        !matches!(
            driver.run_cycle(&mut arm),
            Err(MotionError::Arm(DriverError::ConnectionLost { .. }))
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicU64;

    #[test]
    fn runs_periodically_and_counts_overruns() {
        let count = Arc::new(AtomicU64::new(0));
        let c = count.clone();
        let t = PeriodicThread::spawn(
            PeriodicConfig {
                period: Duration::from_millis(2),
                ..Default::default()
            },
            move || {
                // Every tenth cycle overruns by about two periods.
                if c.fetch_add(1, Ordering::Relaxed) % 10 == 9 {
                    std::thread::sleep(Duration::from_millis(5));
                }
                true
            },
        )
        .unwrap();
        while count.load(Ordering::Relaxed) < 40 {
            std::thread::sleep(Duration::from_millis(5));
        }
        let stats = t.stop().unwrap();
        assert!(stats.cycles >= 40);
        assert!(stats.missed >= 4, "{}", stats.missed);
        assert!(stats.percentile(0.5) <= stats.max());
    }

    #[test]
    fn percentiles_come_from_the_histogram() {
        let mut s = JitterStats::new();
        for us in 0..100 {
            s.record(Duration::from_micros(us));
        }
        assert_eq!(s.percentile(0.5), Duration::from_micros(50));
        assert_eq!(s.max(), Duration::from_micros(99));
    }
}
