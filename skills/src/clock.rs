//! The engine's clock from a driver clock, so a tree runs on the same (possibly virtual) time as
//! the robot it drives.

use rosie_drivers::Clock as RobotClock;
use rosie_executive::{Clock, Sleep};
use std::time::Duration;

/// Wraps any driver clock as the tree's clock.
#[derive(Debug, Clone)]
pub struct DriverClock<C>(pub C);

impl<C: RobotClock> Clock for DriverClock<C> {
    fn now(&self) -> Duration {
        self.0.now()
    }
    fn sleep_until(&self, deadline: Duration) -> Sleep {
        self.0.sleep_until(deadline)
    }
}
