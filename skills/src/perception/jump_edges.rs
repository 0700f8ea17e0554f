//! Jump edges: where a pixel's neighbour lies nearly along the same viewing ray, the two sit on
//! either side of a depth discontinuity, and the SR4000 mixes the two surfaces into "flying"
//! pixels in between. Both pixels of such a pair are dropped.
//!
//! The test is the angle between the ray to the pixel and the difference to its neighbour
//! (docs/hardware.md: keep 10..170 degrees). On a surface, the difference runs across the ray (near
//! 90 degrees); across a jump it runs along it (near 0 or 180).

/// Mark the pixels of an organised `width` x `height` cloud (camera frame, NaN = no return) that
/// are valid and not on a jump edge. `min_angle` in radians (10 degrees in the seed).
pub fn valid_mask(points: &[[f32; 3]], width: usize, height: usize, min_angle: f64) -> Vec<bool> {
    let mut keep: Vec<bool> = points.iter().map(finite).collect();
    if width * height != points.len() {
        return keep;
    }
    let cos_max = min_angle.cos() as f32;
    let cos2 = cos_max * cos_max;
    // Jump pairs are found on the original validity, then removed.
    let valid = keep.clone();
    let is_jump = |a: &[f32; 3], b: &[f32; 3]| {
        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let vd = a[0] * d[0] + a[1] * d[1] + a[2] * d[2];
        let vv = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
        let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        dd > 0.0 && vd * vd > cos2 * vv * dd
    };
    for v in 0..height {
        for u in 0..width {
            let i = v * width + u;
            if !valid[i] {
                continue;
            }
            if u + 1 < width && valid[i + 1] && is_jump(&points[i], &points[i + 1]) {
                keep[i] = false;
                keep[i + 1] = false;
            }
            if v + 1 < height && valid[i + width] && is_jump(&points[i], &points[i + width]) {
                keep[i] = false;
                keep[i + width] = false;
            }
        }
    }
    keep
}

/// Drop the pixels whose confidence is under `ratio` times the best of their four neighbours'.
///
/// A mixed pixel sees two surfaces at once and its phase estimate conflicts, so the camera's
/// confidence for it falls well below that of the surfaces on either side (the SR4000's
/// confidence map exists for this). The angle test misses mixed pixels that land near the middle
/// of a 4-5 cm jump (each half-step is then only ~11-12 degrees off the ray), and those are what
/// bridge two objects standing a few centimetres apart. A dark object next to a bright one keeps
/// about 0.6 of its neighbour's confidence, a mixed pixel about 0.4: the default ratio is 0.5.
pub fn drop_low_confidence(
    keep: &mut [bool],
    confidence: &[f32],
    width: usize,
    height: usize,
    ratio: f64,
) {
    if ratio <= 0.0 || confidence.len() != keep.len() || width * height != keep.len() {
        return;
    }
    let r = ratio as f32;
    let mut drop = Vec::new();
    for v in 0..height {
        for u in 0..width {
            let i = v * width + u;
            if !keep[i] {
                continue;
            }
            let mut best = 0.0f32;
            if u > 0 {
                best = best.max(confidence[i - 1]);
            }
            if u + 1 < width {
                best = best.max(confidence[i + 1]);
            }
            if v > 0 {
                best = best.max(confidence[i - width]);
            }
            if v + 1 < height {
                best = best.max(confidence[i + width]);
            }
            if confidence[i] < r * best {
                drop.push(i);
            }
        }
    }
    for i in drop {
        keep[i] = false;
    }
}

/// A point with three finite coordinates.
pub fn finite(p: &[f32; 3]) -> bool {
    p[0].is_finite() && p[1].is_finite() && p[2].is_finite()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 6 x 1 row seeing a wall at 1 m, then a wall at 1.5 m.
    fn step_row() -> Vec<[f32; 3]> {
        (0..6)
            .map(|u| {
                let x = (u as f32 - 2.5) * 0.005;
                let z = if u < 3 { 1.0 } else { 1.5 };
                [x * z, 0.0, z]
            })
            .collect()
    }

    #[test]
    fn the_pixels_either_side_of_a_depth_step_are_dropped() {
        let keep = valid_mask(&step_row(), 6, 1, 10f64.to_radians());
        assert_eq!(keep, [true, true, false, false, true, true]);
    }

    #[test]
    fn a_pixel_far_less_confident_than_its_neighbours_is_dropped() {
        let mut keep = vec![true; 5];
        let conf = [0.9f32, 0.9, 0.35, 0.9, 0.55];
        drop_low_confidence(&mut keep, &conf, 5, 1, 0.5);
        assert_eq!(keep, [true, true, false, true, true]);
    }

    #[test]
    fn a_slanted_surface_is_kept_and_nan_is_dropped() {
        let mut row: Vec<[f32; 3]> = (0..6)
            .map(|u| {
                let x = (u as f32 - 2.5) * 0.005;
                // 45 degrees to the view axis.
                let z = 1.0 + x;
                [x, 0.0, z]
            })
            .collect();
        row[0] = [f32::NAN; 3];
        let keep = valid_mask(&row, 6, 1, 10f64.to_radians());
        assert_eq!(keep, [false, true, true, true, true, true]);
    }
}
