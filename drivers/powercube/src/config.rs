//! How the two modules are mounted and how the driver talks to them.
//!
//! The head's angles (those of [`PanTiltLimits`]) and the modules' angles differ by how each
//! module is mounted: `module = sign * head + offset`. Keeping that mapping in one type, shared
//! by the backend and the simulated peer, means both sides of a loopback test agree on it by
//! construction.

use std::time::Duration;

use rosie_drivers::PanTiltLimits;

use crate::ModuleId;

/// Which way a module turns relative to the head's angle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AxisSign {
    /// Module angle grows with the head angle.
    Positive,
    /// Module angle grows as the head angle shrinks (a module mounted the other way round).
    Negative,
}

impl AxisSign {
    /// `1.0` or `-1.0`.
    pub fn factor(self) -> f64 {
        match self {
            AxisSign::Positive => 1.0,
            AxisSign::Negative => -1.0,
        }
    }
}

/// One axis: which module drives it and how that module is mounted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisConfig {
    /// The module's bus id.
    pub module: ModuleId,
    /// Direction of the module relative to the head angle.
    pub sign: AxisSign,
    /// Module angle (rad) when the head angle is 0.
    pub offset: f64,
}

impl AxisConfig {
    /// The module's angle (rad) for a head angle (rad).
    pub fn to_module(&self, head: f64) -> f64 {
        self.sign.factor() * head + self.offset
    }

    /// The head angle (rad) for a module angle (rad).
    pub fn to_head(&self, module: f64) -> f64 {
        self.sign.factor() * (module - self.offset)
    }

    /// A head range `(min, max)` as the module range it needs, `(min, max)` again.
    pub fn module_range(&self, (lo, hi): (f64, f64)) -> (f64, f64) {
        let (a, b) = (self.to_module(lo), self.to_module(hi));
        (a.min(b), a.max(b))
    }
}

/// Everything the backend needs besides the port and the clock.
#[derive(Debug, Clone, PartialEq)]
pub struct PowerCubeConfig {
    /// The pan axis (the PW-070's pan module is usually id 12).
    pub pan: AxisConfig,
    /// The tilt axis (usually id 11).
    pub tilt: AxisConfig,
    /// Ranges and speeds commands are checked against, in head angles.
    pub limits: PanTiltLimits,
    /// Ramp acceleration sent as TargetAcc with every move (rad/s²).
    pub acceleration: f64,
    /// How long (wall time) to wait for a module's answer to one request.
    pub answer_timeout: Duration,
    /// How often (wall time) the I/O thread reads ActPos and CubeState of both modules.
    pub poll_period: Duration,
    /// How old (wall time) the latest reading may be before [`state`](rosie_drivers::PanTilt::state) fails.
    pub stale_limit: Duration,
    /// Time added to a move's expected duration before `move_to` gives up (run clock).
    pub move_margin: Duration,
    /// How long a module that is not homed (no HOME_OK after power-up) may take to home at
    /// open (wall time); PowerCube modules move only once homed.
    pub home_timeout: Duration,
}

impl Default for PowerCubeConfig {
    /// The PW-070 as mounted on the robot: pan module 12, tilt module 11, both turning with the
    /// head, no offsets; 100 ms answer timeout, 20 ms polling, 0.5 s stale limit.
    fn default() -> Self {
        PowerCubeConfig {
            pan: AxisConfig {
                module: PAN_MODULE,
                sign: AxisSign::Positive,
                offset: 0.0,
            },
            tilt: AxisConfig {
                module: TILT_MODULE,
                sign: AxisSign::Positive,
                offset: 0.0,
            },
            limits: PanTiltLimits::default(),
            acceleration: 2.0,
            answer_timeout: Duration::from_millis(100),
            poll_period: Duration::from_millis(20),
            stale_limit: Duration::from_millis(500),
            move_margin: Duration::from_secs(1),
            home_timeout: Duration::from_secs(30),
        }
    }
}

/// The PW-070's pan module id (checked at compile time).
const PAN_MODULE: ModuleId = match ModuleId::new(12) {
    Ok(id) => id,
    Err(_) => panic!("12 is a valid module id"),
};

/// The PW-070's tilt module id (checked at compile time).
const TILT_MODULE: ModuleId = match ModuleId::new(11) {
    Ok(id) => id,
    Err(_) => panic!("11 is a valid module id"),
};

impl PowerCubeConfig {
    /// A reason the configuration cannot work, if there is one.
    pub fn validate(&self) -> Result<(), String> {
        if self.pan.module == self.tilt.module {
            return Err(format!("pan and tilt both use module {}", self.pan.module));
        }
        for (name, axis, (lo, hi)) in [
            ("pan", &self.pan, self.limits.pan),
            ("tilt", &self.tilt, self.limits.tilt),
        ] {
            if !axis.offset.is_finite() {
                return Err(format!("{name} offset {} is not finite", axis.offset));
            }
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(format!("{name} range ({lo}, {hi}) is not an interval"));
            }
        }
        let l = &self.limits;
        if !(l.max_speed.is_finite() && l.max_speed > 0.0) {
            return Err(format!("max_speed {} rad/s is not positive", l.max_speed));
        }
        if !(self.acceleration.is_finite() && self.acceleration > 0.0) {
            return Err(format!(
                "acceleration {} rad/s² is not positive",
                self.acceleration
            ));
        }
        // Bounded above, too: every wait of the I/O thread (and of `stop`) is at most a few
        // answer timeouts, and a deadline of `now + timeout` must not overflow.
        let hour = Duration::from_secs(3600);
        for (name, d, most) in [
            (
                "answer_timeout",
                self.answer_timeout,
                Duration::from_secs(2),
            ),
            ("poll_period", self.poll_period, Duration::from_secs(1)),
            ("stale_limit", self.stale_limit, Duration::from_secs(60)),
            ("move_margin", self.move_margin, hour),
            ("home_timeout", self.home_timeout, Duration::from_secs(300)),
        ] {
            if d.is_zero() && name != "move_margin" {
                return Err(format!("{name} is zero"));
            }
            if d > most {
                return Err(format!(
                    "{name} {} ms is more than {} ms",
                    d.as_millis(),
                    most.as_millis()
                ));
            }
        }
        Ok(())
    }
}
