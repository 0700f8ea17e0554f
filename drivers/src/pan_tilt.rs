//! The Amtec PW-070 pan-tilt head (two PowerCube modules) that carries the camera.

use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::error::{DriverError, DriverFuture};

/// Pan and tilt ranges and the default speed.
///
/// Angles are those of
/// [`RobotModel::head_in_pan_tilt_base`](crate::frames::RobotModel::head_in_pan_tilt_base): pan
/// about the pan-tilt base's z axis (positive turns the head left), tilt about the head's y axis
/// (positive looks down), both 0 with the camera looking straight ahead.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PanTiltLimits {
    /// Pan range `(min, max)` (rad); ±1.57 by default, docs/hardware.md's figure, not yet checked on
    /// the head.
    pub pan: (f64, f64),
    /// Tilt range `(min, max)` (rad); ±1.3 by default, docs/hardware.md's figure, not yet checked on
    /// the head.
    pub tilt: (f64, f64),
    /// Largest speed either axis accepts (rad/s).
    pub max_speed: f64,
    /// Speed used when a caller has no preference (about 40 deg/s).
    pub default_speed: f64,
}

impl Default for PanTiltLimits {
    fn default() -> Self {
        Self {
            pan: (-1.57, 1.57),
            tilt: (-1.3, 1.3),
            max_speed: 2.0,
            default_speed: 40f64.to_radians(),
        }
    }
}

impl PanTiltLimits {
    /// An error when `(pan, tilt, speed)` cannot be commanded: an angle (rad) outside its range
    /// or not finite is a [`DriverError::LimitViolation`] (joint 0 pan, 1 tilt), a speed outside
    /// (0, `max_speed`] rad/s an [`DriverError::InvalidCommand`].
    pub fn check(&self, pan: f64, tilt: f64, speed: f64) -> Result<(), DriverError> {
        let out = |joint, value: f64, (lo, hi): (f64, f64)| {
            if !value.is_finite() || value < lo || value > hi {
                Err(DriverError::LimitViolation {
                    device: "pan-tilt",
                    joint,
                    value,
                    limit: if value < 0.0 { -lo } else { hi },
                    what: "position",
                })
            } else {
                Ok(())
            }
        };
        out(0, pan, self.pan)?;
        out(1, tilt, self.tilt)?;
        if !(speed > 0.0 && speed <= self.max_speed) {
            return Err(DriverError::InvalidCommand {
                device: "pan-tilt",
                reason: format!("speed {speed} rad/s outside (0, {}]", self.max_speed),
            });
        }
        Ok(())
    }
}

/// Where the head is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PanTiltState {
    /// Time of the reading on the run's clock ([`rosie_time::Clock`]).
    pub stamp: Duration,
    /// Measured pan (rad), as in [`PanTiltLimits`]: positive turns the head left.
    pub pan: f64,
    /// Measured tilt (rad), as in [`PanTiltLimits`]: positive looks down.
    pub tilt: f64,
    /// True while either axis is still on its way to the commanded position.
    pub moving: bool,
}

/// The pan-tilt head that carries the camera (on the robot, the Amtec PW-070: two PowerCube
/// modules).
///
/// **A dropped or failed `move_to` stops the head.** When the future returned by
/// [`PanTilt::move_to`] is dropped before the head arrives (a halt cancels the skill awaiting
/// it), or completes with an error, the implementation halts both axes, as [`PanTilt::stop`]
/// does.
pub trait PanTilt: Send + Sync {
    /// The head's ranges and speeds, which commands are checked against.
    fn limits(&self) -> &PanTiltLimits;
    /// The latest reading.
    fn state(&self) -> Result<PanTiltState, DriverError>;
    /// Send both axes toward `(pan, tilt)` at `speed` (rad/s) and return at once, without waiting
    /// for them to arrive (what a device peer relays from its wire, one command at a time).
    fn command(&self, pan: f64, tilt: f64, speed: f64) -> Result<(), DriverError>;
    /// Ramp both axes to `(pan, tilt)` at `speed` (rad/s) and wait until they are there.
    fn move_to(&self, pan: f64, tilt: f64, speed: f64) -> DriverFuture<'_, PanTiltState>;
    /// Halt both axes where they are (the PowerCube's HALT: a controlled brake, then hold).
    fn stop(&self) -> Result<(), DriverError>;
}
