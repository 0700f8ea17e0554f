//! The `check-hardware` probe: open the camera, read what it says it is, take one frame, count
//! its valid pixels, close it; a report a person reads, or the error that says what to fix.
//!
//! It goes through exactly the path a run uses ([`Sr4000::open`] and
//! [`RangeCamera::capture`]), so a probe that passes means the robot's camera will come up.
//! Its frames are stamped on a private virtual clock: a probe has no run whose time matters.

use std::fmt;
use std::path::PathBuf;
use std::sync::Arc;

use rosie_drivers::RangeCamera;
use rosie_time::VirtualClock;

use crate::backend::Sr4000;
use crate::config::Sr4000Config;
use crate::error::Sr4000Error;

/// What the probe found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ProbeReport {
    /// The library that was loaded.
    pub library: PathBuf,
    /// The address the camera answered at.
    pub address: String,
    /// `SR_GetDeviceString`, if the camera gave one.
    pub device: Option<String>,
    /// Columns of the frame.
    pub width: usize,
    /// Rows of the frame.
    pub height: usize,
    /// Pixels of the test frame with a return.
    pub valid_pixels: usize,
}

impl fmt::Display for ProbeReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let pixels = self.width * self.height;
        writeln!(f, "SR4000 at {}", self.address)?;
        writeln!(f, "  library: {}", self.library.display())?;
        writeln!(
            f,
            "  device:  {}",
            self.device.as_deref().unwrap_or("(no device string)")
        )?;
        writeln!(f, "  frame:   {} x {}", self.width, self.height)?;
        write!(
            f,
            "  test frame: {} of {} pixels valid ({:.1} %)",
            self.valid_pixels,
            pixels,
            100.0 * self.valid_pixels as f64 / pixels.max(1) as f64
        )
    }
}

/// Opens the camera of `config`, grabs one frame and closes it again (blocking the calling
/// thread; at most `open_timeout` to open, `timeout` for the frame, `open_timeout` to close).
pub fn probe(config: &Sr4000Config) -> Result<ProbeReport, Sr4000Error> {
    let camera = Sr4000::open(config.clone(), Arc::new(VirtualClock::new()))?;
    let frame = pollster::block_on(tokio::task::unconstrained(camera.capture()))
        .map_err(Sr4000Error::Capture)?;
    let report = ProbeReport {
        library: camera.library().to_owned(),
        address: config.address.to_string(),
        device: camera.device_string().map(str::to_owned),
        width: frame.width,
        height: frame.height,
        valid_pixels: frame.valid_count(),
    };
    drop(camera);
    Ok(report)
}
