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
    if width.checked_mul(height) != Some(n)
        || mask.len() != n
        || ranges.len() != n
        || radius == 0
        || range_sigma.is_nan()
        || range_sigma <= 0.0
    {
        return points.to_vec();
    }
    // A pixel without a return gets a range so far off that its weight is zero (`biweight`).
    let range: Vec<f32> = ranges
        .iter()
        .map(|&r| if r.is_finite() { r } else { NO_RETURN })
        .collect();
    // The cut's inverse, so that each neighbour's weight costs a multiplication, not a division
    // (the division was most of the filter's time).
    let inv_cut2 = (1.0 / (9.0 * range_sigma * range_sigma)) as f32;
    // A sigma so small that its inverse square overflows f32 filters nothing (every weight,
    // the pixel's own included, would be 0 times infinity).
    if !inv_cut2.is_finite() {
        return points.to_vec();
    }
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
    // Whether pixel `i` is filtered: masked, with a return.
    let wanted = |i: usize| mask[i] && range[i] != NO_RETURN && range[i] > 0.0;
    // The filtered point of pixel `i` from its sums.
    let filtered = |i: usize, sum: f32, weight: f32| {
        let s = sum / weight / range[i];
        let p = points[i];
        [p[0] * s, p[1] * s, p[2] * s]
    };
    // The sums of a row's inner pixels (whole window inside the frame), one per pixel.
    let (mut sums, mut weights) = (vec![0.0f32; width], vec![0.0f32; width]);
    for v in 0..height {
        // Inner columns of an inner row: from `radius` to `width - radius`.
        let inner = if v >= radius && v + radius < height && width > 2 * radius {
            radius..width - radius
        } else {
            0..0
        };
        for u in (0..width).filter(|u| !inner.contains(u)) {
            let i = v * width + u;
            if !wanted(i) {
                continue;
            }
            let ri = range[i];
            let (mut sum, mut weight) = (0.0f32, 0.0f32);
            for (du, dv, j) in window(u, v, radius, width, height) {
                let k = (dv + r) as usize * side + (du + r) as usize;
                let rj = range[j];
                let w = biweight(rj - ri, inv_cut2) * spatial[k];
                sum += w * rj;
                weight += w;
            }
            out[i] = filtered(i, sum, weight);
        }
        // The inner pixels in spans from a filtered one to a filtered one, a span ending where
        // more than `SPAN_GAP` pixels in a row are not filtered (the table between two objects).
        let row = v * width;
        let mut u = inner.start;
        while u < inner.end {
            if !wanted(row + u) {
                u += 1;
                continue;
            }
            let first = u;
            let mut last = u;
            while u < inner.end && u - last <= SPAN_GAP {
                if wanted(row + u) {
                    last = u;
                }
                u += 1;
            }
            let len = last + 1 - first;
            let centre = &range[row + first..][..len];
            let (sum, weight) = (&mut sums[..len], &mut weights[..len]);
            sum.fill(0.0);
            weight.fill(0.0);
            // One window offset at a time across the whole span, rather than one pixel's whole
            // window at a time: each pixel still adds its neighbours in the window's order (row
            // by row), so its sums are the same bit for bit, and the loop over the span has no
            // dependence from one pixel to the next, which the compiler vectorises. Beyond the
            // cut (a pixel without a return included) the weight is 0, and the neighbour adds
            // +-0 to both sums, which leaves them as they were.
            for dv in 0..side {
                let start = (v + dv - radius) * width + first - radius;
                for du in 0..side {
                    let spatial_k = spatial[dv * side + du];
                    let neighbours = &range[start + du..][..len];
                    for (((s, w), &ri), &rj) in sum
                        .iter_mut()
                        .zip(weight.iter_mut())
                        .zip(centre)
                        .zip(neighbours)
                    {
                        let wj = biweight(rj - ri, inv_cut2) * spatial_k;
                        *s += wj * rj;
                        *w += wj;
                    }
                }
            }
            for (k, u) in (first..=last).enumerate() {
                let i = row + u;
                if wanted(i) {
                    out[i] = filtered(i, sum[k], weight[k]);
                }
            }
        }
    }
    out
}

/// Tukey's biweight of a range difference `d` without its spatial factor, `(1 - d^2 /
/// cut2)^2` (given `inv_cut2`, `1 / cut2`), zero beyond the cut. (`t > 0 ? t : 0` is `t.max(0.0)` for every `t` this sees,
/// and compiles to one instruction where `max` takes three.)
#[inline]
fn biweight(d: f32, inv_cut2: f32) -> f32 {
    let t = 1.0 - d * d * inv_cut2;
    let t = if t > 0.0 { t } else { 0.0 };
    t * t
}

/// The range given to a pixel without a return: far beyond any cut, and finite, so that its
/// zero weight times it is zero (a NaN or an infinity would make the sums NaN).
const NO_RETURN: f32 = -1.0e9;

/// A span of filtered pixels goes on across fewer than this many pixels that are not: a gap of
/// this many or more starts a new span (the work over a gap is wasted; a span's vector loop has a set-up of
/// its own).
const SPAN_GAP: usize = 8;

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
