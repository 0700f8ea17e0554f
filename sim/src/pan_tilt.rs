//! The simulated PW-070 head: each axis ramps to its target at the commanded speed.

#[derive(Debug, Clone, PartialEq)]
pub struct PanTiltSim {
    pub pan: f64,
    pub tilt: f64,
    pub target: (f64, f64),
    pub speed: f64,
}

impl PanTiltSim {
    pub fn new(pan: f64, tilt: f64) -> Self {
        Self {
            pan,
            tilt,
            target: (pan, tilt),
            speed: 40f64.to_radians(),
        }
    }

    pub fn moving(&self) -> bool {
        (self.pan - self.target.0).abs() > 1e-6 || (self.tilt - self.target.1).abs() > 1e-6
    }

    pub fn step(&mut self, dt: f64) {
        let s = self.speed * dt;
        self.pan += (self.target.0 - self.pan).clamp(-s, s);
        self.tilt += (self.target.1 - self.tilt).clamp(-s, s);
    }
}
