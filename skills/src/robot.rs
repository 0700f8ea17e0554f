//! The robot as skills see it: one bundle of driver handles, built by the program from the
//! backend it chose (the simulator, or the real robot's drivers) and handed to the tree's build
//! as a resource (`BuildOptions::resource`), so a skill node asks for it by type when the tree
//! is instantiated and registration never needs a robot.
//!
//! Only sensor-side handles are here — the arm's motion handle, the hand, the pan-tilt, the
//! camera, the robot model as the robot believes it (nominal calibration) and the run's clock —
//! never the simulator's world or its ground truth.

use std::sync::{Arc, Mutex, MutexGuard};

use rosie_drivers::arm_loop::{ArmLoop, JitterStats, LoopError};
use rosie_drivers::frames::RobotModel;
use rosie_drivers::{Hand, PanTilt, RangeCamera};
use rosie_time::Clock;

use crate::motion::MotionHandle;

/// The arm as skills drive it: goals in and progress out through the motion handle, while the
/// backend runs the controller's cycle in its arm loop.
pub struct ArmMotion {
    handle: Mutex<MotionHandle>,
    arm_loop: Mutex<Option<ArmLoop>>,
}

impl ArmMotion {
    /// The skill's half of a motion controller whose cycle `arm_loop` runs.
    pub fn new(handle: MotionHandle, arm_loop: ArmLoop) -> Self {
        Self {
            handle: Mutex::new(handle),
            arm_loop: Mutex::new(Some(arm_loop)),
        }
    }

    /// The motion handle. Set a goal or read progress and let go: never hold it across an
    /// await (another skill, or a halt, may need it meanwhile).
    pub fn handle(&self) -> MutexGuard<'_, MotionHandle> {
        self.handle.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// True while the arm loop runs (a lost link ends it).
    pub fn is_running(&self) -> bool {
        self.lock_loop().as_ref().is_some_and(ArmLoop::is_running)
    }

    /// Stops the arm loop (the arm holds where it is) and returns its timing; `None` when it
    /// was stopped before.
    pub fn stop(&self) -> Option<Result<JitterStats, LoopError>> {
        self.lock_loop().take().map(ArmLoop::stop)
    }

    fn lock_loop(&self) -> MutexGuard<'_, Option<ArmLoop>> {
        self.arm_loop.lock().unwrap_or_else(|e| e.into_inner())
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
}

impl std::fmt::Debug for Robot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Robot")
            .field("arm_loop_running", &self.arm.is_running())
            .field("clock", &self.clock.now())
            .finish_non_exhaustive()
    }
}
