//! The Amtec PW-070 pan-tilt head (two PowerCube modules) that carries the camera.

use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::error::{DriverError, DriverFuture};

/// Pan and tilt ranges and the default speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PanTiltLimits {
    pub pan: (f64, f64),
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
    /// An error when `(pan, tilt, speed)` cannot be commanded.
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
    pub stamp: Duration,
    pub pan: f64,
    pub tilt: f64,
    pub moving: bool,
}

/// The pan-tilt head.
///
/// **A dropped `move_to` stops the head.** When the future returned by [`PanTilt::move_to`] is
/// dropped before the head arrives (a halt cancels the skill awaiting it), the implementation
/// halts both axes, as [`PanTilt::stop`] does.
pub trait PanTilt: Send + Sync {
    fn limits(&self) -> &PanTiltLimits;
    fn state(&self) -> Result<PanTiltState, DriverError>;
    /// Ramp both axes to `(pan, tilt)` at `speed` (rad/s) and wait until they are there.
    fn move_to(&self, pan: f64, tilt: f64, speed: f64) -> DriverFuture<'_, PanTiltState>;
    /// Halt both axes where they are (the PowerCube's HALT: a controlled brake, then hold).
    fn stop(&self) -> Result<(), DriverError>;
}
