//! The range camera interface (MESA SR4000): organised 176 x 144 frames of points in the camera
//! frame, with amplitude and confidence per pixel.

use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::error::DriverFuture;

/// Resolution, field of view and range of the camera.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CameraIntrinsics {
    /// Image width in pixels (columns, `u`); 176 on the SR4000.
    pub width: usize,
    /// Image height in pixels (rows, `v`); 144 on the SR4000.
    pub height: usize,
    /// Horizontal field of view, full angle across the image width (rad).
    pub fov_x: f64,
    /// Vertical field of view, full angle across the image height (rad).
    pub fov_y: f64,
    /// Unambiguous range (m): 5 m at 30 MHz modulation.
    pub max_range: f64,
}

impl CameraIntrinsics {
    /// The SR4000 at 30 MHz.
    pub fn sr4000() -> Self {
        Self {
            width: 176,
            height: 144,
            fov_x: 43.6f64.to_radians(),
            fov_y: 34.6f64.to_radians(),
            max_range: 5.0,
        }
    }

    /// Focal lengths in pixels (pinhole).
    pub fn focal(&self) -> (f64, f64) {
        (
            self.width as f64 * 0.5 / (self.fov_x * 0.5).tan(),
            self.height as f64 * 0.5 / (self.fov_y * 0.5).tan(),
        )
    }

    /// The unit ray through the centre of pixel `(u, v)`, in the camera frame.
    pub fn ray(&self, u: usize, v: usize) -> nalgebra::Vector3<f64> {
        let (fx, fy) = self.focal();
        let x = (u as f64 + 0.5 - self.width as f64 * 0.5) / fx;
        let y = (v as f64 + 0.5 - self.height as f64 * 0.5) / fy;
        nalgebra::Vector3::new(x, y, 1.0).normalize()
    }
}

impl Default for CameraIntrinsics {
    fn default() -> Self {
        Self::sr4000()
    }
}

/// One organised frame.
///
/// Camera frame: optical convention, z along the viewing axis, x to the right of the image, y
/// down. Pixel `(u, v)` (column, row) is element `v * width + u`. A pixel with no return (beyond
/// range, too dark, grazing) has a NaN point and zero confidence.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RangeFrame {
    /// Time of the exposure on the run's clock (`rosie_time::Clock`).
    pub stamp: Duration,
    /// Columns in the frame (pixels); `points`, `amplitude` and `confidence` hold
    /// `width * height` entries, row by row.
    pub width: usize,
    /// Rows in the frame (pixels).
    pub height: usize,
    /// Points in the camera frame (m); NaN where there is no return.
    pub points: Vec<[f32; 3]>,
    /// Amplitude of the returned signal (arbitrary units, 0 where there is no return).
    pub amplitude: Vec<f32>,
    /// Confidence of each range, 0 (none) to 1 (highest).
    pub confidence: Vec<f32>,
}

impl RangeFrame {
    /// Index of pixel `(u, v)`.
    pub fn index(&self, u: usize, v: usize) -> usize {
        v * self.width + u
    }

    /// Pixels with a return.
    pub fn valid_count(&self) -> usize {
        self.points.iter().filter(|p| p[2].is_finite()).count()
    }

    /// Range (distance from the optical centre) of a pixel, NaN without return.
    pub fn range(&self, i: usize) -> f32 {
        let p = self.points[i];
        (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt()
    }
}

/// A range camera.
pub trait RangeCamera: Send + Sync {
    /// Resolution, field of view and range of this camera; fixed for its lifetime.
    fn intrinsics(&self) -> &CameraIntrinsics;
    /// The next frame (waits for its exposure to finish).
    fn capture(&self) -> DriverFuture<'_, RangeFrame>;
}
