//! Log stamps on the run's clock.
//!
//! A run has one clock (`rosie_time`): real time on the robot, virtual time in the simulator.
//! Log lines are stamped with it, as seconds since the run's epoch, so a log line, a tree
//! transition and a device reading of the same moment carry the same time — on the simulator
//! that is robot time, not the wall clock (30 s of robot time may pass in a quarter second).
//! Before a run sets its clock (loading, other commands) lines are stamped with the time since
//! the program started; the line that sets the run's clock gives its epoch's wall-clock time.

use std::sync::{Arc, OnceLock};
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use rosie_time::Clock;
use tracing_subscriber::fmt::format::Writer;
use tracing_subscriber::fmt::time::FormatTime;

static RUN_CLOCK: OnceLock<Arc<dyn Clock>> = OnceLock::new();
static START: OnceLock<Instant> = OnceLock::new();

/// Stamps every later log line on `clock` (the first clock set wins: one run per process), and
/// logs the wall-clock time of its epoch once, so the run's stamps can be lined up with the
/// robot controller's own logs.
pub fn set_run_clock(clock: Arc<dyn Clock>) {
    let since_1970 = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap_or_default()
        .saturating_sub(clock.now());
    if RUN_CLOCK.set(clock).is_ok() {
        tracing::info!(
            unix_time = format_args!("{:.3}", since_1970.as_secs_f64()),
            "run clock epoch (log stamps are seconds on the run's clock from here on)"
        );
    }
}

/// The stamp of a log line: `12.345s`.
pub struct RunClockTime;

impl RunClockTime {
    /// Starts the program's own epoch (for lines before the run's clock is set).
    pub fn new() -> Self {
        START.get_or_init(Instant::now);
        RunClockTime
    }
}

impl FormatTime for RunClockTime {
    fn format_time(&self, w: &mut Writer<'_>) -> std::fmt::Result {
        let t = match RUN_CLOCK.get() {
            Some(clock) => clock.now(),
            None => START.get_or_init(Instant::now).elapsed(),
        };
        write!(w, "{:>9.3}s", t.as_secs_f64())
    }
}
