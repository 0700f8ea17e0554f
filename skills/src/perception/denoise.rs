//! An edge-preserving range filter: each pixel's range replaced by a bilateral mean of the
//! ranges around it, the point moved along its own ray.
//!
//! Why: the SR4000's recommended mode denoises on the camera (`AM_DENOISE_ANF`, an adaptive
//! neighbourhood filter; docs/hardware.md), and every test of this pipeline that looks at two
//! neighbouring pixels (mixed pixels, the surface test, the links) is limited by the range
//! noise: 4 mm (1 sigma) on a bright face at 1.3 m, near a centimetre on a dark one at 1.4 m,
//! against pixels 4-7 mm apart. The simulator's frames are raw, as a camera with the filter off
//! gives them, so the pipeline filters itself, where it matters: the pixels standing above the
//! table (the caller's mask). The weight of a neighbour is Tukey's biweight of its range
//! difference, `(1 - (dr / 3 range_sigma)^2)^2` (zero beyond three `range_sigma`: a step of a
//! few centimetres is left alone), times a Gaussian of its image distance; the biweight in
//! place of the bilateral's Gaussian because it has the same shape near zero, ends, and costs
//! no `exp` per neighbour.

use super::grid::window;

/// Filters the ranges of the `mask`ed pixels of an organised `width` x `height` cloud (camera
/// frame, NaN = no return; `ranges` its points' distances from the camera,
/// `jump_edges::ranges`) over a `(2 radius + 1)^2` window of all pixels with a return; the
/// other pixels are returned as they were.
pub fn bilateral(
    points: &[[f32; 3]],
    ranges: &[f32],
    mask: &[bool],
    width: usize,
    height: usize,
    radius: usize,
    range_sigma: f64,
) -> Vec<[f32; 3]> {
    let n = points.len();
    if width * height != n
        || mask.len() != n
        || ranges.len() != n
        || radius == 0
        || range_sigma.is_nan()
        || range_sigma <= 0.0
    {
        return points.to_vec();
    }
    // A pixel without a return gets a range so far off that its weight is zero (see `add`).
    let range: Vec<f32> = ranges
        .iter()
        .map(|&r| if r.is_finite() { r } else { NO_RETURN })
        .collect();
    let cut2 = (9.0 * range_sigma * range_sigma) as f32;
    let r = radius as isize;
    let side = 2 * radius + 1;
    // Gaussian of the image distance, sigma 0.75 radius.
    let spatial: Vec<f32> = (0..side * side)
        .map(|k| {
            let (du, dv) = (
                (k % side) as f32 - radius as f32,
                (k / side) as f32 - radius as f32,
            );
            (-(du * du + dv * dv) / (2.0 * (0.75 * radius as f32).powi(2))).exp()
        })
        .collect();
    let mut out = points.to_vec();
    for v in 0..height {
        for u in 0..width {
            let i = v * width + u;
            let ri = range[i];
            if !mask[i] || ri == NO_RETURN || ri <= 0.0 {
                continue;
            }
            let (mut sum, mut weight) = (0.0f32, 0.0f32);
            // Without a branch: beyond the cut (a pixel without a return included) `t` is 0, so
            // the neighbour adds +-0 to both sums, which leaves them as they were, bit for bit.
            let mut add = |rj: f32, k: usize| {
                let d = rj - ri;
                let t = (1.0 - d * d / cut2).max(0.0);
                let w = t * t * spatial[k];
                sum += w * rj;
                weight += w;
            };
            if u >= radius && v >= radius && u + radius < width && v + radius < height {
                // Inside the frame: whole window rows, no bounds to test per neighbour.
                for (row, dv) in (v - radius..=v + radius).enumerate() {
                    let start = dv * width + u - radius;
                    let ranges = &range[start..start + side];
                    for (col, &rj) in ranges.iter().enumerate() {
                        add(rj, row * side + col);
                    }
                }
            } else {
                for (du, dv, j) in window(u, v, radius, width, height) {
                    let k = (dv + r) as usize * side + (du + r) as usize;
                    add(range[j], k);
                }
            }
            let s = sum / weight / ri;
            let p = points[i];
            out[i] = [p[0] * s, p[1] * s, p[2] * s];
        }
    }
    out
}

/// The range given to a pixel without a return: far beyond any cut, and finite, so that its
/// zero weight times it is zero (a NaN or an infinity would make the sums NaN).
const NO_RETURN: f32 = -1.0e9;

#[cfg(test)]
mod tests {
    use super::super::jump_edges::ranges;
    use super::*;

    /// A 20 x 10 frame looking down z: range 1 m left of column 10, 1.05 m right of it, with
    /// alternating ±4 mm noise.
    fn step() -> Vec<[f32; 3]> {
        (0..200)
            .map(|i| {
                let (u, v) = (i % 20, i / 20);
                let noise = if (u + v) % 2 == 0 { 0.004 } else { -0.004 };
                let z = if u < 10 { 1.0 } else { 1.05 } + noise;
                [0.0, 0.0, z]
            })
            .collect()
    }

    #[test]
    fn noise_is_averaged_and_a_step_is_kept() {
        let pts = step();
        let out = bilateral(&pts, &ranges(&pts), &[true; 200], 20, 10, 2, 0.008);
        // Inside each side the ±4 mm alternation is mostly averaged away.
        for i in [5 * 20 + 4, 5 * 20 + 15] {
            let want = if i % 20 < 10 { 1.0 } else { 1.05 };
            assert!((out[i][2] - want).abs() < 0.0015, "{} at {i}", out[i][2]);
        }
        // Next to the step neither side moves toward the other (5 cm is beyond 3 sigma).
        assert!((out[5 * 20 + 9][2] - 1.0).abs() < 0.002);
        assert!((out[5 * 20 + 10][2] - 1.05).abs() < 0.002);
        // Unmasked pixels are left as they were.
        let none = bilateral(&pts, &ranges(&pts), &[false; 200], 20, 10, 2, 0.008);
        assert_eq!(none, pts);
    }
}
