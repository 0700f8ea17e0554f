//! `rosie perceive --picture OUT.png`: what perception made of a frame, as a picture a person
//! reads at a glance. The frame's image grid in grey (the amplitude, else the confidence, else the
//! range), each object's pixels tinted its own colour (the colour its points have in the
//! `--clusters` PLY), the table and the other valid pixels left grey, the pixels dropped as
//! invalid darkened; scaled up [`SCALE`] times, nearest neighbour, so a 176 x 144 frame is
//! readable.
//!
//! Why in the binary and not in `rosie-skills`: perception's answer is the labels; turning them
//! into a PNG is the command's way of showing them, and the PNG encoder has no business in the
//! robot's skills. Why the image grid and not a rendering of the points: the grid is what the
//! camera saw, so a cluster that is really two objects, or the table found as an object, shows
//! in the place the camera saw it; it also means only organised clouds can be pictured.

use std::path::{Path, PathBuf};

use rosie_skills::perception::{CloudFile, LABEL_INVALID, LABEL_NONE, LABEL_TABLE, object_colour};

/// Times each frame pixel is repeated across and down: a 176 x 144 SR4000 frame becomes
/// 704 x 576, large enough to see single pixels on a laptop screen.
pub const SCALE: usize = 4;

/// The most pixels a picture may have (16.8 M, 50 MB of RGB): a 1280 x 720 frame at [`SCALE`]
/// fits; larger frames are scaled up less, and a frame that does not fit even at scale 1 is
/// refused rather than allowed to take the machine's memory.
pub const MAX_PICTURE_PIXELS: usize = 1 << 24;

/// How much of the grey an object's tint keeps (the rest is the object's colour): enough to see
/// the amplitude's texture under the colour.
const TINT_GREY: f32 = 0.35;

/// How bright an invalid pixel stays (of its grey): dark, but with the shape of what was
/// dropped still visible.
const INVALID_SHADE: f32 = 0.25;

/// Why no picture could be made.
#[derive(Debug, thiserror::Error)]
pub enum PictureError {
    /// The cloud has no image grid.
    #[error(
        "--picture needs an organised cloud (an image of points, HEIGHT > 1); this one is \
         {width} x {height}"
    )]
    NotOrganised {
        /// Points per row.
        width: usize,
        /// Rows.
        height: usize,
    },
    /// The frame is too large to picture even at scale 1.
    #[error(
        "--picture: a {width} x {height} frame is more than the {MAX_PICTURE_PIXELS} pixels a \
         picture may have"
    )]
    TooLarge {
        /// Points per row.
        width: usize,
        /// Rows.
        height: usize,
    },
    /// The file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The picture's path.
        path: PathBuf,
        /// What went wrong.
        source: std::io::Error,
    },
    /// The PNG encoder refused.
    #[error("cannot write {}: {message}", path.display())]
    Png {
        /// The picture's path.
        path: PathBuf,
        /// The encoder's message.
        message: String,
    },
}

/// The scale a `width` x `height` frame is pictured at: [`SCALE`], or less to stay within
/// [`MAX_PICTURE_PIXELS`]; an error for a cloud without an image grid or too large a frame.
pub fn scale_for(width: usize, height: usize) -> Result<usize, PictureError> {
    if width < 2 || height < 2 {
        return Err(PictureError::NotOrganised { width, height });
    }
    (1..=SCALE)
        .rev()
        .find(|s| {
            let (w, h) = (width.saturating_mul(*s), height.saturating_mul(*s));
            w.saturating_mul(h) <= MAX_PICTURE_PIXELS
        })
        .ok_or(PictureError::TooLarge { width, height })
}

/// One grey level (0..1) per pixel: the amplitude (square root, scaled to the brightest pixel,
/// as `rosie sim frame` draws it), else the confidence, else the range (near bright, far dark,
/// between the frame's nearest and farthest return); 0 where the value is missing.
fn greys(cloud: &CloudFile) -> Vec<f32> {
    let clean = |v: f32| if v.is_finite() { v.max(0.0) } else { 0.0 };
    if let Some(a) = &cloud.amplitude {
        let max = a.iter().map(|v| clean(*v)).fold(0.0f32, f32::max).sqrt();
        let max = if max > 0.0 { max } else { 1.0 };
        return a.iter().map(|v| clean(*v).sqrt() / max).collect();
    }
    if let Some(c) = &cloud.confidence {
        return c.iter().map(|v| clean(*v).min(1.0)).collect();
    }
    let range: Vec<f32> = cloud
        .points
        .iter()
        .map(|p| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt())
        .collect();
    let (lo, hi) = range
        .iter()
        .filter(|r| r.is_finite())
        .fold((f32::INFINITY, 0.0f32), |(lo, hi), r| {
            (lo.min(*r), hi.max(*r))
        });
    let span = (hi - lo).max(1e-6);
    range
        .iter()
        .map(|r| {
            if r.is_finite() {
                0.2 + 0.8 * (1.0 - (r - lo) / span)
            } else {
                0.0
            }
        })
        .collect()
}

/// The picture of `cloud` with perception's `labels` (one per point): RGB rows, with its width
/// and height in pixels.
pub fn picture(cloud: &CloudFile, labels: &[u32]) -> Result<(Vec<u8>, usize, usize), PictureError> {
    let (w, h) = (cloud.width, cloud.height);
    let s = scale_for(w, h)?;
    let grey = greys(cloud);
    let colour = |i: usize| -> [u8; 3] {
        let g = grey.get(i).copied().unwrap_or(0.0) * 255.0;
        match labels.get(i).copied().unwrap_or(LABEL_INVALID) {
            LABEL_INVALID => [(g * INVALID_SHADE) as u8; 3],
            LABEL_TABLE | LABEL_NONE => [g as u8; 3],
            k => object_colour(k).map(|c| (TINT_GREY * g + (1.0 - TINT_GREY) * c as f32) as u8),
        }
    };
    let mut row: Vec<[u8; 3]> = Vec::with_capacity(w);
    let mut out = Vec::with_capacity(w * s * h * s * 3);
    for v in 0..h {
        row.clear();
        row.extend((0..w).map(|u| colour(v * w + u)));
        for _ in 0..s {
            for c in &row {
                for _ in 0..s {
                    out.extend_from_slice(c);
                }
            }
        }
    }
    Ok((out, w * s, h * s))
}

/// Writes the picture of `cloud` and its `labels` to `path` as an 8-bit RGB PNG.
pub fn write_picture(path: &Path, cloud: &CloudFile, labels: &[u32]) -> Result<(), PictureError> {
    let (rgb, w, h) = picture(cloud, labels)?;
    let too_large = || PictureError::TooLarge {
        width: cloud.width,
        height: cloud.height,
    };
    let (w, h) = (
        u32::try_from(w).map_err(|_| too_large())?,
        u32::try_from(h).map_err(|_| too_large())?,
    );
    write_rgb(path, w, h, &rgb)
}

/// Writes 8-bit RGB pixels, row by row, to `path` as a PNG.
pub fn write_rgb(path: &Path, w: u32, h: u32, rgb: &[u8]) -> Result<(), PictureError> {
    let io = |source| PictureError::Io {
        path: path.to_path_buf(),
        source,
    };
    let png_err = |e: png::EncodingError| PictureError::Png {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let file = std::fs::File::create(path).map_err(io)?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(png_err)?;
    writer.write_image_data(rgb).map_err(png_err)?;
    writer.finish().map_err(png_err)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cloud(width: usize, height: usize) -> CloudFile {
        let n = width * height;
        CloudFile {
            points: vec![[0.0, 0.0, 1.0]; n],
            confidence: None,
            amplitude: Some((0..n).map(|i| i as f32).collect()),
            width,
            height,
            viewpoint: None,
            viewpoint_values: None,
        }
    }

    #[test]
    fn objects_are_tinted_the_table_grey_and_invalid_pixels_dark() {
        let c = cloud(2, 2);
        let labels = [LABEL_INVALID, LABEL_TABLE, 0, LABEL_NONE];
        let (rgb, w, h) = picture(&c, &labels).unwrap();
        assert_eq!((w, h, rgb.len()), (8, 8, 8 * 8 * 3));
        let px = |x: usize, y: usize| [0, 1, 2].map(|k| rgb[(y * w + x) * 3 + k]);
        // Pixel 0 has amplitude 0 and is invalid: black.
        assert_eq!(px(0, 0), [0, 0, 0]);
        // The table: grey, sqrt(1 / 3) of white.
        let g = ((1.0f32 / 3.0).sqrt() * 255.0) as u8;
        assert_eq!(px(4, 0), [g; 3]);
        assert_eq!(px(7, 3), [g; 3], "the whole 4 x 4 block");
        // The object: not grey.
        let o = px(0, 4);
        assert!(o[0] != o[1] || o[1] != o[2], "{o:?}");
        // Valid, in no object: grey.
        assert_eq!(px(4, 4), [255; 3]);
    }

    #[test]
    fn unorganised_and_huge_frames_are_refused_and_large_ones_scaled_less() {
        assert!(matches!(
            scale_for(100, 1),
            Err(PictureError::NotOrganised { .. })
        ));
        assert_eq!(scale_for(176, 144).unwrap(), SCALE);
        assert_eq!(scale_for(1280, 720).unwrap(), SCALE);
        assert_eq!(scale_for(2048, 1024).unwrap(), 2);
        assert!(matches!(
            scale_for(1 << 20, 1 << 20),
            Err(PictureError::TooLarge { .. })
        ));
        assert!(matches!(
            scale_for(usize::MAX, 2),
            Err(PictureError::TooLarge { .. })
        ));
    }
}
