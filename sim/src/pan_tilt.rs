//! The simulated PW-070 head: each axis ramps to its target at the commanded speed.

/// The head's simulated state. Angles follow
/// [`RobotModel::head_in_pan_tilt_base`](rosie_drivers::frames::RobotModel::head_in_pan_tilt_base):
/// pan about the base's z axis, tilt about the head's y axis, positive tilt looking down.
#[derive(Debug, Clone, PartialEq)]
pub struct PanTiltSim {
    /// Current pan angle (rad).
    pub pan: f64,
    /// Current tilt angle (rad).
    pub tilt: f64,
    /// `(pan, tilt)` the axes move toward (rad), as last commanded; checked against the limits
    /// by the device before it gets here.
    pub target: (f64, f64),
    /// Speed of each axis (rad/s): pan and tilt ramp independently at this rate.
    pub speed: f64,
}

impl PanTiltSim {
    /// A head at rest at `(pan, tilt)` (rad), with the default speed of 40 deg/s.
    pub fn new(pan: f64, tilt: f64) -> Self {
        Self {
            pan,
            tilt,
            target: (pan, tilt),
            speed: 40f64.to_radians(),
        }
    }

    /// True while either axis is more than 1e-6 rad from its target.
    pub fn moving(&self) -> bool {
        (self.pan - self.target.0).abs() > 1e-6 || (self.tilt - self.target.1).abs() > 1e-6
    }

    /// Advance by `dt` (s): each axis moves toward its target by at most `speed * dt`.
    pub fn step(&mut self, dt: f64) {
        let s = self.speed * dt;
        self.pan += (self.target.0 - self.pan).clamp(-s, s);
        self.tilt += (self.target.1 - self.tilt).clamp(-s, s);
    }
}
