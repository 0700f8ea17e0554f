//! Real time from tokio's timer (and so tokio's paused test time, where a test asks for it).

use std::time::Duration;

use crate::clock::{Clock, Sleep};

/// Deadlines this far after the epoch (100 years) never come.
const NEVER: Duration = Duration::from_secs(100 * 365 * 24 * 3600);

/// The robot's clock: tokio's monotonic time, measured from the moment the clock was made.
#[derive(Debug, Clone, Copy)]
pub struct TokioClock {
    epoch: tokio::time::Instant,
}

impl TokioClock {
    /// A clock whose epoch is now.
    pub fn new() -> Self {
        TokioClock {
            epoch: tokio::time::Instant::now(),
        }
    }
}

impl Default for TokioClock {
    fn default() -> Self {
        Self::new()
    }
}

impl Clock for TokioClock {
    fn now(&self) -> Duration {
        self.epoch.elapsed()
    }

    fn sleep_until(&self, deadline: Duration) -> Sleep {
        // A deadline a century or more after the epoch is "never": tokio's timer panics on an
        // `Instant` near the end of its range (it rounds deadlines up by a millisecond), so such
        // deadlines never reach it.
        match self.epoch.checked_add(deadline) {
            Some(at) if deadline < NEVER => Box::pin(tokio::time::sleep_until(at)),
            _ => Box::pin(std::future::pending()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test(start_paused = true)]
    async fn sleeps_until_its_deadline() {
        let clock = TokioClock::new();
        let start = clock.now();
        clock.sleep_until(start + Duration::from_millis(20)).await;
        assert!(clock.now() >= start + Duration::from_millis(20));
    }

    #[tokio::test(start_paused = true)]
    async fn a_deadline_near_or_past_the_end_of_time_never_fires() {
        let clock = TokioClock::new();
        // The largest power-of-two seconds `Instant` still holds: far past a century.
        let near_end = (0..64)
            .rev()
            .map(|b| Duration::from_secs(1u64 << b))
            .find(|d| clock.epoch.checked_add(*d).is_some())
            .unwrap();
        let edge = clock.sleep_until(near_end);
        let never = clock.sleep_until(Duration::MAX);
        let soon = tokio::time::sleep(Duration::from_secs(3600));
        tokio::select! {
            _ = edge => panic!("a deadline at the end of time fired"),
            _ = soon => {}
        }
        let soon = tokio::time::sleep(Duration::from_secs(3600));
        tokio::select! {
            _ = never => panic!("a deadline at Duration::MAX fired"),
            _ = soon => {}
        }
    }
}
