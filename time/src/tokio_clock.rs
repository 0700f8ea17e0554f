//! Real time from tokio's timer (and so tokio's paused test time, where a test asks for it).

use std::time::Duration;

use crate::clock::{Clock, Sleep};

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
        // `checked_add`: a deadline beyond what `Instant` holds is "never", not a panic.
        match self.epoch.checked_add(deadline) {
            Some(at) => Box::pin(tokio::time::sleep_until(at)),
            None => Box::pin(std::future::pending()),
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
    async fn a_deadline_past_the_end_of_time_never_fires() {
        let clock = TokioClock::new();
        let never = clock.sleep_until(Duration::MAX);
        let soon = tokio::time::sleep(Duration::from_secs(3600));
        tokio::select! {
            _ = never => panic!("a deadline at Duration::MAX fired"),
            _ = soon => {}
        }
    }
}
