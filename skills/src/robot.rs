//! The robot as skills see it: one bundle of driver handles, built by the program from the
//! backend it chose (the simulator, or the real robot's drivers) and handed to the tree's build
//! as a resource (`BuildOptions::resource`), so a skill node asks for it by type when the tree
//! is instantiated and registration never needs a robot.
//!
//! Only sensor-side handles are here — the arm's motion handle, the hand, the pan-tilt, the
//! camera, the robot model as the robot believes it (nominal calibration) and the run's clock —
//! never the simulator's world or its ground truth.

use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use rosie_drivers::frames::RobotModel;
use rosie_drivers::{Hand, PanTilt, RangeCamera};
use rosie_time::Clock;

use crate::compute::Compute;
use crate::motion::{MotionHandle, MotionProgress};

/// The arm as skills drive it: goals in and progress out through the motion handle, while the
/// backend runs the controller's cycle in its arm loop (the backend, not a skill, owns that loop:
/// no skill can end it for the others).
pub struct ArmMotion {
    handle: Mutex<MotionHandle>,
}

impl ArmMotion {
    /// The skill's half of a motion controller whose cycle the backend runs.
    pub fn new(handle: MotionHandle) -> Self {
        Self {
            handle: Mutex::new(handle),
        }
    }

    /// The motion handle, for a synchronous call: set a goal, `hold`, read progress, recover.
    /// The guard is not `Send`, so an action's future cannot hold it across an await; wait with
    /// [`ArmMotion::wait_for`] instead.
    pub fn handle(&self) -> MutexGuard<'_, MotionHandle> {
        self.handle.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Waits (polling every `poll` on `clock`) until the report for goal `id` satisfies `done`,
    /// for at most `timeout` (`Duration::MAX`: no limit); `None` on timeout. The handle is
    /// locked only to read each report, never across the sleep.
    pub async fn wait_for(
        &self,
        clock: &dyn Clock,
        id: u64,
        poll: Duration,
        timeout: Duration,
        mut done: impl FnMut(&MotionProgress) -> bool,
    ) -> Option<MotionProgress> {
        let end = clock.now().saturating_add(timeout);
        loop {
            let p = self.handle().progress();
            if p.target == id && done(&p) {
                return Some(p);
            }
            let now = clock.now();
            if now >= end {
                return None;
            }
            clock.sleep_until(now.saturating_add(poll).min(end)).await;
        }
    }
}

/// Every device a skill may use, and what it needs to know about the robot.
pub struct Robot {
    /// The arm's motion controller.
    pub arm: ArmMotion,
    /// The DLR-HIT hand.
    pub hand: Arc<dyn Hand>,
    /// The pan-tilt head carrying the camera.
    pub pan_tilt: Arc<dyn PanTilt>,
    /// The SR4000 range camera.
    pub camera: Arc<dyn RangeCamera>,
    /// The robot's geometry as the robot believes it (nominal mounts and calibration).
    pub model: RobotModel,
    /// The run's clock: every device stamps on it and every skill waits on it.
    pub clock: Arc<dyn Clock>,
    /// Where perception and planning run, off the tree's tick ([`crate::compute`]).
    pub compute: Arc<dyn Compute>,
    /// The mission log's robot channels, when the run records one.
    pub log: Option<crate::recording::RobotLog>,
}

impl Robot {
    /// The arm's measured joints, from the newest progress report; waits (polling every 2 ms of
    /// the run's clock, at most 1 s) for the arm's loop to have run once.
    pub async fn arm_joints(&self) -> Option<rosie_drivers::JointVector> {
        let end = self.clock.now().saturating_add(Duration::from_secs(1));
        loop {
            let p = self.arm.handle().progress();
            if !p.stamp.is_zero() {
                return Some(p.joints);
            }
            let now = self.clock.now();
            if now >= end {
                return None;
            }
            self.clock
                .sleep_until(now.saturating_add(rosie_drivers::ARM_CYCLE))
                .await;
        }
    }
}

impl std::fmt::Debug for Robot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Robot")
            .field("clock", &self.clock.now())
            .finish_non_exhaustive()
    }
}
