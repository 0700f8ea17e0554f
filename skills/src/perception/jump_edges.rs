//! Jump edges and mixed pixels: where the camera's view crosses a depth discontinuity, the
//! SR4000 reports pixels that belong to neither surface, and two tests remove them.
//!
//! The jump-edge test ([`valid_mask`]) is the angle between the ray to a pixel and the difference
//! to its neighbour (docs/hardware.md: keep 10..170 degrees). On a surface the difference runs
//! across the ray (near 90 degrees); across a clean jump, with no pixel in between, it runs along
//! it (near 0 or 180), and both pixels of the pair are dropped.
//!
//! That test cannot see a *mixed* pixel. Each SR4000 pixel sums the light of its whole footprint
//! (about two pitches wide with the lens blur) as one phasor, so a pixel whose footprint
//! straddles a depth edge reports a range between the two surfaces, weighted by their returned
//! amplitudes. Half way across a 3 cm jump at 0.85 m (4 mm pitch) each half-step is 1.5 cm along
//! the ray and 4 mm across it, 15 degrees off the ray: past the angle test, and 1.5 cm from both
//! surfaces, inside the 2 cm clustering tolerance of both. Such a pixel joins two objects
//! standing 3 cm apart. The camera's confidence does not reliably catch it either: the local
//! range variation it is computed from is small on a mixed pixel that sits on a straight ramp
//! between the surfaces (measured 0.25-0.6 on the bridges of the simulator's frames, over the
//! 0.2 threshold; a threshold of 0.3 changed nothing).
//!
//! What does catch it is the definition of a mixed pixel itself ([`mixed_pixels`]): its range
//! lies *between* those of its two neighbours on the same image row (or column), and those two
//! neighbours are farther apart than the mixed-pixel step (2 cm). Then the pixel is the only link
//! between them, and it is one of two things: a mixture of the two surfaces (a range of neither),
//! or a sample of a surface seen so close to grazing that two pitches of it span more than the
//! step. The two differ beyond the neighbours: a face seen near grazing keeps its slope (the
//! steps from the pixel two before to the one before, and from the one after to the one two
//! after, are as large as half the middle one), while two surfaces flatten out on either side of
//! the step between them. So a pixel whose range goes on at that slope is kept; the others are
//! set aside. Set aside, not lost: such a pixel does not link two objects, but it still joins
//! the object it touches (`attach.rs`). Only row and column neighbours are used: a diagonal edge
//! crosses rows and columns too, and the diagonals' longer baseline (2.8 pitches) would also
//! take surfaces from ~50 degrees of incidence.
//!
//! Why this rather than the alternatives: a larger jump-edge angle takes every surface past
//! 90 degrees minus that angle, everywhere in the frame (25 degrees to catch a 3 cm jump: every
//! surface past 65 degrees, including most of the table), and still misses a mixed pixel near
//! one end of the jump; a tighter clustering link angle cannot help, since the mixed pixel also
//! links to the pixel two columns on, 28 degrees off the ray (the window skips the steep step);
//! and a depth-adaptive link tolerance is the same angle test in other words. Eroding one pixel
//! all around every jump edge also works, but takes the good edge pixels of every object with
//! the mixed ones. The between test is applied to the pixels that stand above the table (the
//! clustering's candidates), where a bridge can form; the table keeps its grazing far side for
//! the plane fit and the outline.
//!
//! What it changes on the clutter benchmark, with the rest of the pipeline as it is, is in
//! BENCHMARKS.md ("Perception in clutter", `drop_mixed_pixels` and `mixed_step`).

/// Mark the pixels of an organised `width` x `height` cloud (camera frame, NaN = no return) that
/// are valid and not on a jump edge. `has_return[i]` says whether pixel `i` has a point (three
/// finite coordinates, [`finite`]); `min_angle` in radians (10 degrees in the seed).
pub fn valid_mask(
    points: &[[f32; 3]],
    has_return: &[bool],
    width: usize,
    height: usize,
    min_angle: f64,
) -> Vec<bool> {
    let mut keep = has_return.to_vec();
    let n = points.len();
    if n == 0 || width.checked_mul(height) != Some(n) || has_return.len() != n {
        return keep;
    }
    let cos_max = min_angle.cos() as f32;
    let cos2 = cos_max * cos_max;
    // The test of every pair, its right neighbour's and the one below's, first, over the whole
    // frame at once, on the coordinates split into one array each: a loop with no dependence
    // from one pair to the next, which the compiler vectorises (the pairs that wrap to the
    // next row, and those of a pixel without a return, are computed and not used).
    let (mut xs, mut ys, mut zs) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut limit = vec![0.0; n];
    let split = xs
        .iter_mut()
        .zip(&mut ys)
        .zip(zs.iter_mut().zip(&mut limit));
    for (a, ((x, y), (z, l))) in points.iter().zip(split) {
        (*x, *y, *z) = (a[0], a[1], a[2]);
        // The ray's squared length times the cosine's square, asked for by both pairs of a
        // pixel.
        *l = cos2 * (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    }
    // Whether each pixel `k` and pixel `k + step` (both with a return) are a jump pair; false
    // where there is no such pixel.
    let jumps = |step: usize| {
        let m = n.saturating_sub(step);
        let mut jump = vec![false; n];
        let (ax, ay, az, al, ah) = (&xs[..m], &ys[..m], &zs[..m], &limit[..m], &has_return[..m]);
        let (bx, by, bz, bh) = (
            &xs[n - m..],
            &ys[n - m..],
            &zs[n - m..],
            &has_return[n - m..],
        );
        for k in 0..m {
            let d = [bx[k] - ax[k], by[k] - ay[k], bz[k] - az[k]];
            let vd = ax[k] * d[0] + ay[k] * d[1] + az[k] * d[2];
            let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            jump[k] = ah[k] & bh[k] & (dd > 0.0) & (vd * vd > al[k] * dd);
        }
        jump
    };
    let mut right = jumps(1);
    // The last pixel of a row has no right neighbour (the next pixel starts the next row).
    for v in 0..height {
        right[v * width + width - 1] = false;
    }
    let below = jumps(width);
    // Both pixels of a jump pair are dropped: a pixel is kept with its return and no jump to
    // its right, left, below or above.
    for (keep, (&r, &b)) in keep.iter_mut().zip(right.iter().zip(&below)) {
        *keep &= !r & !b;
    }
    for (keep, &r) in keep[1..].iter_mut().zip(&right) {
        *keep &= !r;
    }
    for (keep, &b) in keep[width..].iter_mut().zip(&below) {
        *keep &= !b;
    }
    keep
}

/// Drop the pixels whose confidence is under `min_confidence` (0 keeps all).
///
/// The SR4000's confidence combines the pixel's amplitude (which sets its temporal noise) with
/// the local variation of the range around it, so it falls on dark, far and grazing surfaces,
/// and on most mixed pixels: a pixel whose footprint straddles a depth edge reports a range
/// between the two surfaces, and the range around it is not smooth. It misses the mixed pixels
/// that sit on a straight ramp between the two surfaces (the variation is then small on the
/// pixel itself), which [`mixed_pixels`] catches by their geometry.
///
/// An absolute threshold rather than one relative to the neighbours: on the camera a mixed
/// pixel's neighbours across the edge are low too (their own range is not smooth either), so a
/// relative test keeps the middle of the band. See `PerceptionConfig::min_confidence` for the
/// value.
pub fn drop_low_confidence(keep: &mut [bool], confidence: &[f32], min_confidence: f64) {
    if min_confidence <= 0.0 || confidence.len() != keep.len() {
        return;
    }
    let c = min_confidence as f32;
    // Without a branch (a NaN confidence is not under the threshold, and keeps the pixel): a
    // loop the compiler vectorises.
    for (k, conf) in keep.iter_mut().zip(confidence) {
        *k &= (*conf >= c) | conf.is_nan();
    }
}

/// Drop the mixed pixels among the `candidate` pixels of an organised `width` x `height` cloud
/// (camera frame, NaN = no return; `range` is each point's distance from the camera, [`ranges`]):
/// a pixel whose range lies strictly between the ranges of its two neighbours on its image row,
/// or on its column, while those neighbours are farther apart than `tolerance` (m), unless the
/// range goes on at that slope beyond them. The neighbours are any pixels with a return,
/// whatever their own tests said (a mixed pixel's neighbours across the edge often have a low
/// confidence themselves).
/// Returns how many candidates were dropped. See the module docs for why.
pub fn mixed_pixels(
    points: &[[f32; 3]],
    range: &[f32],
    width: usize,
    height: usize,
    candidate: &mut [bool],
    tolerance: f64,
) -> usize {
    let n = points.len();
    if width.checked_mul(height) != Some(n) || candidate.len() != n || range.len() != n {
        return 0;
    }
    let tol2 = (tolerance * tolerance) as f32;
    // Whether pixel `p` lies between `a` and `b` along the ray while `a` and `b` are farther
    // apart than the tolerance, and the range does not go on at the same slope beyond them
    // (`a2` before `a`, `b2` after `b`): a grazing face keeps its slope, a step between two
    // surfaces flattens out on both sides. NaN compares false. Most pixels are not between
    // their neighbours, and the other two tests are left unasked for them.
    let bridges = |a2: Option<usize>, a: usize, p: usize, b: usize, b2: Option<usize>| {
        let (ra, rp, rb) = (range[a], range[p], range[b]);
        let between = (ra < rp && rp < rb) || (rb < rp && rp < ra);
        if !between {
            return false;
        }
        let apart = {
            let (a, b) = (&points[a], &points[b]);
            let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > tol2
        };
        // Most pixels between their neighbours are on a surface, their neighbours close.
        if !apart {
            return false;
        }
        let slope_goes_on = match (a2, b2) {
            (Some(a2), Some(b2)) => {
                let outer = (ra - range[a2]).abs().min((range[b2] - rb).abs());
                UNIFORM_SLOPE * outer >= (rb - ra).abs()
            }
            _ => false,
        };
        !slope_goes_on
    };
    // The candidates found first, then dropped: the test reads no candidate flag, and a scan
    // for the set flags alone is a tight loop over the frame, most of which is no candidate.
    let mut mixed = Vec::new();
    for (i, _) in candidate.iter().enumerate().filter(|(_, c)| **c) {
        let (u, v) = (i % width, i / width);
        let on_row = u > 0
            && u + 1 < width
            && bridges(
                (u > 1).then(|| i - 2),
                i - 1,
                i,
                i + 1,
                (u + 2 < width).then(|| i + 2),
            );
        let on_column = v > 0
            && v + 1 < height
            && bridges(
                (v > 1).then(|| i - 2 * width),
                i - width,
                i,
                i + width,
                (v + 2 < height).then(|| i + 2 * width),
            );
        if on_row || on_column {
            mixed.push(i);
        }
    }
    for &i in &mixed {
        candidate[i] = false;
    }
    mixed.len()
}

/// A range step across a pixel (from its neighbour before to its neighbour after) up to this
/// many times the smaller step just beyond (from the pixel two before to the one before, and
/// from the one after to the one two after) is a slope that goes on: a face seen near grazing,
/// whose steps are all alike (the middle one, over two pitches, twice the outer ones), not a
/// mixed pixel, whose surfaces flatten out on both sides of a step. 3 leaves the noise a margin
/// over that 2.
const UNIFORM_SLOPE: f32 = 3.0;

/// A point with three finite coordinates.
pub fn finite(p: &[f32; 3]) -> bool {
    p[0].is_finite() & p[1].is_finite() & p[2].is_finite()
}

/// Each point's distance from the camera (camera frame; NaN or infinite without a return): in
/// one place, so that every test that compares ranges (the filter, the mixed pixels, the
/// occlusion flags) compares the same numbers.
pub fn ranges(points: &[[f32; 3]]) -> Vec<f32> {
    points.iter().map(range).collect()
}

/// A point's distance from the camera (see [`ranges`]).
pub fn range(p: &[f32; 3]) -> f32 {
    (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn returns(points: &[[f32; 3]]) -> Vec<bool> {
        points.iter().map(finite).collect()
    }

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
        let keep = valid_mask(&step_row(), &[true; 6], 6, 1, 10f64.to_radians());
        assert_eq!(keep, [true, true, false, false, true, true]);
    }

    #[test]
    fn pixels_under_the_confidence_threshold_are_dropped() {
        let mut keep = vec![true, true, true, false, true];
        let conf = [0.9f32, 0.1, 0.35, 0.9, 0.2];
        drop_low_confidence(&mut keep, &conf, 0.2);
        assert_eq!(keep, [true, false, true, false, true]);
        // Zero turns the test off.
        let mut all = vec![true; 5];
        drop_low_confidence(&mut all, &conf, 0.0);
        assert!(all.iter().all(|k| *k));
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
        let keep = valid_mask(&row, &returns(&row), 6, 1, 10f64.to_radians());
        assert_eq!(keep, [false, true, true, true, true, true]);
    }

    /// A row seen from the origin, 4 mm pitch at 0.85 m, with the given ranges.
    fn row_at(ranges: &[f32]) -> Vec<[f32; 3]> {
        ranges
            .iter()
            .enumerate()
            .map(|(u, r)| {
                let x = (u as f32 - 3.0) * 0.0047;
                let n = (x * x + 1.0).sqrt();
                [x / n * r, 0.0, r / n]
            })
            .collect()
    }

    #[test]
    fn a_pixel_half_way_across_a_three_centimetre_jump_is_mixed() {
        // Foreground at 0.85 m, background 3 cm behind, one pixel half way: each half-step is
        // 15 degrees off the ray, past the angle test, and 1.5 cm from both surfaces.
        let row = row_at(&[0.85, 0.85, 0.85, 0.865, 0.88, 0.88, 0.88]);
        let keep = valid_mask(&row, &returns(&row), 7, 1, 10f64.to_radians());
        assert!(keep[3], "the angle test keeps it");
        let mut candidate = vec![true; 7];
        assert_eq!(
            mixed_pixels(&row, &ranges(&row), 7, 1, &mut candidate, 0.02),
            1
        );
        assert_eq!(candidate, [true, true, true, false, true, true, true]);
    }

    #[test]
    fn a_two_pixel_mixed_band_loses_the_pixels_that_could_bridge_it() {
        // 20 % and 80 % of the way across a 3 cm jump: each is between neighbours 2.4 cm apart.
        let row = row_at(&[0.85, 0.85, 0.85, 0.856, 0.874, 0.88, 0.88]);
        let mut candidate = vec![true; 7];
        assert_eq!(
            mixed_pixels(&row, &ranges(&row), 7, 1, &mut candidate, 0.02),
            2
        );
        assert_eq!(candidate, [true, true, true, false, false, true, true]);
    }

    #[test]
    fn surfaces_small_steps_and_the_pixels_beside_a_jump_are_kept() {
        // A slanted surface (5 mm a pixel), a 1.5 cm step (the sides stay within the
        // tolerance), and the edge pixels of a 5 cm jump that are not between their neighbours
        // (the foreground's a little nearer than the pixel inside it, the background's a little
        // farther): none lies between two neighbours more than 2 cm apart.
        let slant = row_at(&[0.85, 0.855, 0.86, 0.865, 0.87, 0.875, 0.88]);
        let step = row_at(&[0.85, 0.85, 0.85, 0.8575, 0.865, 0.865, 0.865]);
        let jump = row_at(&[0.85, 0.85, 0.851, 0.849, 0.9, 0.899, 0.9]);
        for row in [slant, step, jump] {
            let mut candidate = vec![true; 7];
            assert_eq!(
                mixed_pixels(&row, &ranges(&row), 7, 1, &mut candidate, 0.02),
                0
            );
        }
    }

    #[test]
    fn columns_count_and_non_candidates_and_missing_returns_are_left_alone() {
        // The jump of the first test down a 1 x 7 column.
        let column: Vec<[f32; 3]> = row_at(&[0.85, 0.85, 0.85, 0.865, 0.88, 0.88, 0.88])
            .into_iter()
            .map(|p| [p[1], p[0], p[2]])
            .collect();
        let mut candidate = vec![true; 7];
        assert_eq!(
            mixed_pixels(&column, &ranges(&column), 1, 7, &mut candidate, 0.02),
            1
        );
        assert!(!candidate[3]);
        // Not a candidate (on the table, or dropped before): nothing to do.
        let mut none = vec![false; 7];
        assert_eq!(
            mixed_pixels(&column, &ranges(&column), 1, 7, &mut none, 0.02),
            0
        );
        // A neighbour without a return decides nothing.
        let mut row = row_at(&[0.85, 0.85, 0.85, 0.865, 0.88, 0.88, 0.88]);
        row[4] = [f32::NAN; 3];
        let mut candidate = vec![true; 7];
        assert_eq!(
            mixed_pixels(&row, &ranges(&row), 7, 1, &mut candidate, 0.02),
            0
        );
    }

    #[test]
    fn a_face_seen_near_grazing_keeps_its_pixels_and_a_step_loses_its_mixed_one() {
        // A row of 7 pixels whose range climbs 12 mm a pixel (a face near grazing): each inner
        // pixel's neighbours are 2.4 cm apart, but the slope goes on beyond them. (Next to the
        // row's ends there is no pixel beyond to say so, and the test drops the pixel.)
        let ramp: Vec<[f32; 3]> = (0..7).map(|k| [0.0, 0.0, 1.0 + 0.012 * k as f32]).collect();
        let mut candidate = vec![true; 7];
        mixed_pixels(&ramp, &ranges(&ramp), 7, 1, &mut candidate, 0.02);
        assert!(candidate[2..5].iter().all(|c| *c), "{candidate:?}");
        // A 3 cm step with one pixel half way: flat on both sides, so that pixel is mixed.
        let step: Vec<[f32; 3]> = [1.0, 1.0, 1.0, 1.015, 1.03, 1.03, 1.03]
            .iter()
            .map(|z| [0.0, 0.0, *z])
            .collect();
        let mut candidate = vec![true; 7];
        assert_eq!(
            mixed_pixels(&step, &ranges(&step), 7, 1, &mut candidate, 0.02),
            1
        );
        assert!(!candidate[3]);
    }
}
