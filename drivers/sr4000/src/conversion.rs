//! From the library's buffers to a [`RangeFrame`]: the heart of the backend, a pure function so
//! that it is tested on hand-written buffers and fuzzed without a camera or a library.
//!
//! Inputs, per pixel, all `rows x cols` row-major (see [`axes`](crate::axes) for the order):
//! distance (`u16`, 0xFFFF = the unambiguous range), amplitude (`u16`), confidence (`u16`,
//! 0xFFFF = highest) and the x/y/z arrays `SR_CoordTrfFlt` computed from that distance image.
//!
//! A pixel has no return, and gets a NaN point, zero amplitude and zero confidence, when:
//! - its distance is 0: libMesaSR.h says the camera sets the distance of every pixel darker than
//!   the amplitude threshold to 0;
//! - its distance is 0xFFFF: the full scale of the phase measurement. The header documents it
//!   only as "maximal range"; a pixel that reads exactly the end of the scale is one whose phase
//!   could not be measured (saturated or no signal), and the transform still turns it into a
//!   finite point at the range limit, so it must be dropped here, on the distance;
//! - its confidence, scaled to 0..1 by 1/0xFFFF, is below the configured threshold;
//! - a coordinate is not finite, or z is not positive (nothing is seen behind the lens).
//!
//! Sizes are checked before anything is allocated: both dimensions 1..=1024, the product with
//! checked arithmetic, and every buffer exactly that long.

use std::time::Duration;

use rosie_drivers::RangeFrame;

use crate::axes::sr_to_optical;
use crate::error::{Buffer, FrameError};

/// The largest width or height accepted (the SR4000 is 176 x 144).
pub const MAX_SIDE: usize = 1024;

/// The library's distance value for a pixel below the amplitude threshold.
pub const DISTANCE_DARK: u16 = 0;
/// The library's distance value at the end of its scale (the unambiguous range).
pub const DISTANCE_FULL_SCALE: u16 = 0xFFFF;

/// One acquisition as the library hands it over, borrowed.
#[derive(Debug, Clone, Copy)]
pub struct RawFrame<'a> {
    /// Columns (`SR_GetCols`).
    pub width: usize,
    /// Rows (`SR_GetRows`).
    pub height: usize,
    /// Image 0.
    pub distance: &'a [u16],
    /// Image 1.
    pub amplitude: &'a [u16],
    /// Image 2.
    pub confidence: &'a [u16],
    /// `SR_CoordTrfFlt` x (m, SR4000 axes: left).
    pub x: &'a [f32],
    /// `SR_CoordTrfFlt` y (m, SR4000 axes: up).
    pub y: &'a [f32],
    /// `SR_CoordTrfFlt` z (m, SR4000 axes: forward).
    pub z: &'a [f32],
}

/// The checked pixel count of a `width x height` frame.
pub fn pixel_count(width: usize, height: usize) -> Result<usize, FrameError> {
    let refuse = |reason| FrameError::Size {
        width,
        height,
        reason,
    };
    if width == 0 || height == 0 {
        return Err(refuse("the frame has no pixels"));
    }
    if width > MAX_SIDE || height > MAX_SIDE {
        return Err(refuse("a side is over 1024 pixels"));
    }
    width
        .checked_mul(height)
        .ok_or(refuse("width x height overflows"))
}

/// Converts one acquisition, stamped `stamp`; pixels with confidence below `min_confidence`
/// (0..1) are dropped.
pub fn convert_frame(
    raw: &RawFrame<'_>,
    min_confidence: f32,
    stamp: Duration,
) -> Result<RangeFrame, FrameError> {
    let n = pixel_count(raw.width, raw.height)?;
    let buffers = [
        (Buffer::Distance, raw.distance.len()),
        (Buffer::Amplitude, raw.amplitude.len()),
        (Buffer::Confidence, raw.confidence.len()),
        (Buffer::X, raw.x.len()),
        (Buffer::Y, raw.y.len()),
        (Buffer::Z, raw.z.len()),
    ];
    for (buffer, actual) in buffers {
        if actual != n {
            return Err(FrameError::Length {
                buffer,
                width: raw.width,
                height: raw.height,
                expected: n,
                actual,
            });
        }
    }

    let mut points = Vec::with_capacity(n);
    let mut amplitude = Vec::with_capacity(n);
    let mut confidence = Vec::with_capacity(n);
    let pixels = raw
        .distance
        .iter()
        .zip(raw.amplitude)
        .zip(raw.confidence)
        .zip(raw.x.iter().zip(raw.y).zip(raw.z));
    for (((&d, &a), &c), ((&x, &y), &z)) in pixels {
        let conf = f32::from(c) / f32::from(u16::MAX);
        let has_return = d != DISTANCE_DARK
            && d != DISTANCE_FULL_SCALE
            && conf >= min_confidence
            && x.is_finite()
            && y.is_finite()
            && z.is_finite()
            && z > 0.0;
        if has_return {
            points.push(sr_to_optical([x, y, z]));
            amplitude.push(f32::from(a));
            confidence.push(conf);
        } else {
            points.push([f32::NAN; 3]);
            amplitude.push(0.0);
            confidence.push(0.0);
        }
    }
    Ok(RangeFrame {
        stamp,
        width: raw.width,
        height: raw.height,
        points,
        amplitude,
        confidence,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 4 x 3 frame written out by hand. Row 0 is the top of the scene, column 0 its left
    /// (seen from behind the camera); x/y/z are in the SR4000's axes (x left, y up).
    ///
    /// | pixel (u, v) | what it is |
    /// |---|---|
    /// | (0,0) | distance 0: below the amplitude threshold |
    /// | (1,0) | valid, top-left quadrant: SR x > 0 (left), y > 0 (up) |
    /// | (2,0) | distance 0xFFFF: full scale, though its coordinates are finite |
    /// | (3,0) | valid, top right: SR x < 0 |
    /// | (0,1) | valid, full confidence |
    /// | (1,1) | confidence 0x3FFF (0.25) |
    /// | (2,1) | NaN x from the transform |
    /// | (3,1) | z = 0 (behind/at the lens) |
    /// | (0..3,2) | valid bottom row: SR y < 0 (down) |
    struct Hand {
        distance: [u16; 12],
        amplitude: [u16; 12],
        confidence: [u16; 12],
        x: [f32; 12],
        y: [f32; 12],
        z: [f32; 12],
    }

    fn hand() -> Hand {
        Hand {
            distance: [
                0x0000, 0x3D71, 0xFFFF, 0x3D71, //
                0x3852, 0x3852, 0x3852, 0x3852, //
                0x4000, 0x4000, 0x4000, 0x4000,
            ],
            amplitude: [
                3, 1200, 0, 1100, //
                900, 800, 700, 600, //
                500, 400, 300, 200,
            ],
            confidence: [
                0x0000, 0x8000, 0xFFFF, 0x8000, //
                0xFFFF, 0x3FFF, 0xFFFF, 0xFFFF, //
                0xC000, 0xC000, 0xC000, 0xC000,
            ],
            x: [
                0.30,
                0.10,
                0.50,
                -0.10, //
                0.30,
                0.10,
                f32::NAN,
                -0.30, //
                0.30,
                0.10,
                -0.10,
                -0.30,
            ],
            y: [
                0.20, 0.20, 0.20, 0.20, //
                0.00, 0.00, 0.00, 0.00, //
                -0.20, -0.20, -0.20, -0.20,
            ],
            z: [
                1.20, 1.20, 4.90, 1.20, //
                1.10, 1.10, 1.10, 0.00, //
                1.25, 1.25, 1.25, 1.25,
            ],
        }
    }

    fn raw(h: &Hand) -> RawFrame<'_> {
        RawFrame {
            width: 4,
            height: 3,
            distance: &h.distance,
            amplitude: &h.amplitude,
            confidence: &h.confidence,
            x: &h.x,
            y: &h.y,
            z: &h.z,
        }
    }

    fn is_dropped(f: &RangeFrame, u: usize, v: usize) -> bool {
        let i = f.index(u, v);
        f.points[i].iter().all(|c| c.is_nan()) && f.confidence[i] == 0.0 && f.amplitude[i] == 0.0
    }

    #[test]
    fn axes_are_turned_into_the_optical_frame() {
        let h = hand();
        let f = convert_frame(&raw(&h), 0.0, Duration::from_millis(40)).unwrap();
        assert_eq!((f.width, f.height, f.points.len()), (4, 3, 12));
        assert_eq!(f.stamp, Duration::from_millis(40));
        // (1,0): SR (0.1 left, 0.2 up, 1.2) -> optical (-0.1, -0.2, 1.2): left of and above
        // the image centre, as its place in the image says.
        assert_eq!(f.points[f.index(1, 0)], [-0.10, -0.20, 1.20]);
        assert_eq!(f.points[f.index(3, 0)], [0.10, -0.20, 1.20]);
        // Bottom row: SR y = -0.2 (down) -> optical y = +0.2 (down in the image).
        assert_eq!(f.points[f.index(0, 2)], [-0.30, 0.20, 1.25]);
        assert_eq!(f.points[f.index(3, 2)], [0.30, 0.20, 1.25]);
        // Along each row optical x grows with u, along each column y grows with v.
        for v in [0usize, 2] {
            let xs: Vec<f32> = (0..4)
                .map(|u| f.points[f.index(u, v)][0])
                .filter(|x| x.is_finite())
                .collect();
            assert!(xs.windows(2).all(|w| w[0] < w[1]), "row {v}: {xs:?}");
        }
        assert!(f.points[f.index(0, 1)][1] < f.points[f.index(0, 2)][1]);
    }

    #[test]
    fn no_return_pixels_are_dropped() {
        let h = hand();
        let f = convert_frame(&raw(&h), 0.0, Duration::ZERO).unwrap();
        assert!(is_dropped(&f, 0, 0), "distance 0");
        assert!(
            is_dropped(&f, 2, 0),
            "distance 0xFFFF with finite coordinates"
        );
        assert!(is_dropped(&f, 2, 1), "NaN coordinate");
        assert!(is_dropped(&f, 3, 1), "z = 0");
        assert_eq!(f.valid_count(), 8);
        // Threshold 0 keeps the low-confidence pixel.
        assert!(!is_dropped(&f, 1, 1));
    }

    #[test]
    fn confidence_is_scaled_and_thresholded() {
        let h = hand();
        let f = convert_frame(&raw(&h), 0.0, Duration::ZERO).unwrap();
        assert_eq!(f.confidence[f.index(0, 1)], 1.0);
        assert!((f.confidence[f.index(1, 0)] - 0.500_007_6).abs() < 1e-6);
        assert!((f.confidence[f.index(1, 1)] - 0.249_988_6).abs() < 1e-6);
        assert!((f.confidence[f.index(0, 2)] - 0.750_011_4).abs() < 1e-6);
        assert_eq!(f.amplitude[f.index(1, 0)], 1200.0);
        assert_eq!(f.amplitude[f.index(3, 2)], 200.0);

        let strict = convert_frame(&raw(&h), 0.3, Duration::ZERO).unwrap();
        assert!(is_dropped(&strict, 1, 1), "0.25 < 0.3");
        assert!(!is_dropped(&strict, 1, 0), "0.5 >= 0.3");
        assert_eq!(strict.valid_count(), 7);
    }

    #[test]
    fn every_buffer_length_is_checked() {
        let h = hand();
        let short = [0u16; 11];
        let mut r = raw(&h);
        r.confidence = &short;
        assert_eq!(
            convert_frame(&r, 0.0, Duration::ZERO),
            Err(FrameError::Length {
                buffer: Buffer::Confidence,
                width: 4,
                height: 3,
                expected: 12,
                actual: 11
            })
        );
        let long = [0f32; 13];
        let mut r = raw(&h);
        r.z = &long;
        let err = convert_frame(&r, 0.0, Duration::ZERO).unwrap_err();
        assert!(err.to_string().contains("z coordinates holds 13 values"));
    }

    #[test]
    fn absurd_sizes_are_refused_before_allocating() {
        assert!(pixel_count(176, 144).is_ok());
        assert!(matches!(pixel_count(0, 144), Err(FrameError::Size { .. })));
        assert!(matches!(pixel_count(1025, 1), Err(FrameError::Size { .. })));
        assert!(matches!(
            pixel_count(usize::MAX, usize::MAX),
            Err(FrameError::Size { .. })
        ));
        let empty: [u16; 0] = [];
        let r = RawFrame {
            width: 100_000,
            height: 100_000,
            distance: &empty,
            amplitude: &empty,
            confidence: &empty,
            x: &[],
            y: &[],
            z: &[],
        };
        assert!(matches!(
            convert_frame(&r, 0.0, Duration::ZERO),
            Err(FrameError::Size { .. })
        ));
    }
}
