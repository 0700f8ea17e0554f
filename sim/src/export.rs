//! Saving what the robot sees, so a person can look at it: a frame as a point cloud (PLY or
//! PCD through `rosie-cloud`, readable by MeshLab, CloudCompare, PCL, Foxglove and
//! `rosie perceive`) and as depth and amplitude PNGs.

use std::path::Path;

use rosie_cloud::{Column, PointTable, Values};
use rosie_drivers::RangeFrame;

use crate::error::SimError;

/// Point cloud file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CloudFormat {
    /// ASCII PLY with the valid points only (x y z intensity confidence).
    Ply,
    /// ASCII PCD, organised (176 x 144, NaN where there is no return).
    Pcd,
}

/// Write `frame` as a point cloud. `viewpoint` is where the robot believes the camera is (its
/// optical frame in the robot base); PCD stores it as `VIEWPOINT`, so `rosie perceive` can
/// place the points without being told the pose.
pub fn write_cloud(
    frame: &RangeFrame,
    viewpoint: Option<&nalgebra::Isometry3<f64>>,
    path: &Path,
    format: CloudFormat,
) -> Result<(), SimError> {
    let columns = [
        Column {
            name: "intensity",
            values: Values::F32(&frame.amplitude),
        },
        Column {
            name: "confidence",
            values: Values::F32(&frame.confidence),
        },
    ];
    let mut table = PointTable {
        width: frame.width,
        height: frame.height,
        points: &frame.points,
        columns: &columns,
        comment: "",
    };
    let written = match format {
        CloudFormat::Ply => {
            table.comment = "rosie-sim SR4000 frame, camera optical frame (z forward, y down)";
            rosie_cloud::write_ply(path, &table)
        }
        CloudFormat::Pcd => {
            table.comment = "rosie-sim SR4000 frame, camera optical frame; VIEWPOINT: the \
                             camera in the robot base, as the robot believes it";
            rosie_cloud::write_pcd(path, &table, viewpoint)
        }
    };
    written.map_err(|e| SimError::io(e.path, e.source))
}

/// Write an 8-bit RGB image.
pub fn write_png(path: &Path, width: usize, height: usize, rgb: &[u8]) -> Result<(), SimError> {
    let file = std::fs::File::create(path).map_err(|e| SimError::io(path, e))?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), width as u32, height as u32);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let png_err = |e: png::EncodingError| SimError::Png {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let mut writer = encoder.write_header().map_err(png_err)?;
    writer.write_image_data(rgb).map_err(png_err)?;
    writer.finish().map_err(png_err)?;
    Ok(())
}

/// A perceptual-ish colour ramp (dark blue -> cyan -> yellow -> red) for `t` in 0..1.
pub fn ramp(t: f64) -> [u8; 3] {
    let stops = [
        (0.0, [48.0, 18.0, 59.0]),
        (0.25, [40.0, 140.0, 230.0]),
        (0.5, [40.0, 220.0, 150.0]),
        (0.75, [240.0, 200.0, 40.0]),
        (1.0, [180.0, 20.0, 10.0]),
    ];
    let t = t.clamp(0.0, 1.0);
    for w in stops.windows(2) {
        let ((t0, c0), (t1, c1)) = (w[0], w[1]);
        if t <= t1 {
            let s = (t - t0) / (t1 - t0);
            return [0, 1, 2].map(|k| (c0[k] + s * (c1[k] - c0[k])) as u8);
        }
    }
    [180, 20, 10]
}

/// The depth image: range coloured from near (blue) to far (red) between the frame's 1st and
/// 99th percentile, shaded by the surface's slope (so object edges show against the table),
/// black where there is no return.
pub fn depth_image(frame: &RangeFrame) -> Vec<u8> {
    let (w, h) = (frame.width, frame.height);
    let ranges: Vec<f32> = (0..frame.points.len()).map(|i| frame.range(i)).collect();
    let mut sorted: Vec<f32> = ranges.iter().copied().filter(|r| r.is_finite()).collect();
    sorted.sort_by(f32::total_cmp);
    let pick = |q: f64| {
        sorted
            .get(((sorted.len().max(1) - 1) as f64 * q) as usize)
            .copied()
    };
    let (lo, hi) = (pick(0.01).unwrap_or(0.0), pick(0.99).unwrap_or(1.0));
    let span = (hi - lo).max(1e-3);
    let at = |u: usize, v: usize| nalgebra::Vector3::from(frame.points[v * w + u]);
    let mut out = Vec::with_capacity(w * h * 3);
    for v in 0..h {
        for u in 0..w {
            let r = ranges[v * w + u];
            if !r.is_finite() {
                out.extend_from_slice(&[0, 0, 0]);
                continue;
            }
            // Neighbours two pixels away: a slope over ~1 cm, above the range noise.
            let (ul, ur) = (u.saturating_sub(2), (u + 2).min(w - 1));
            let (vu, vd) = (v.saturating_sub(2), (v + 2).min(h - 1));
            let n = (at(ur, v) - at(ul, v)).cross(&(at(u, vd) - at(u, vu)));
            let p = at(u, v);
            let shade = if n.norm() > 0.0 && n.iter().all(|c| c.is_finite()) {
                0.35 + 0.65 * (n.normalize().dot(&p.normalize())).abs()
            } else {
                0.8
            };
            let c = ramp(((r - lo) / span) as f64);
            out.extend(c.map(|x| (x as f32 * shade) as u8));
        }
    }
    out
}

/// The amplitude image: grey, square-root scaled to the frame's brightest pixel.
pub fn amplitude_image(frame: &RangeFrame) -> Vec<u8> {
    let max = frame
        .amplitude
        .iter()
        .copied()
        .fold(1e-6f32, f32::max)
        .sqrt();
    frame
        .amplitude
        .iter()
        .flat_map(|a| {
            let g = (a.max(0.0).sqrt() / max * 255.0) as u8;
            [g, g, g]
        })
        .collect()
}

/// Save the depth and amplitude images of `frame`, scaled up `scale` times for viewing.
pub fn write_frame_images(
    frame: &RangeFrame,
    depth: &Path,
    amplitude: &Path,
    scale: usize,
) -> Result<(), SimError> {
    let up = |img: Vec<u8>| upscale(&img, frame.width, frame.height, scale);
    write_png(
        depth,
        frame.width * scale,
        frame.height * scale,
        &up(depth_image(frame)),
    )?;
    write_png(
        amplitude,
        frame.width * scale,
        frame.height * scale,
        &up(amplitude_image(frame)),
    )
}

fn upscale(rgb: &[u8], w: usize, h: usize, s: usize) -> Vec<u8> {
    let mut out = Vec::with_capacity(rgb.len() * s * s);
    for v in 0..h * s {
        for u in 0..w * s {
            let i = ((v / s) * w + u / s) * 3;
            out.extend_from_slice(&rgb[i..i + 3]);
        }
    }
    out
}
