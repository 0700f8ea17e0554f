//! The camera's angular pitch, measured from the points: the angle between the rays of two
//! neighbouring pixels. A file need not say what camera took it, and the pitch is what turns a
//! pixel count into an area (`appendages.rs`, `cuts.rs`) and a range into a point spacing
//! (`checks.rs`).

use nalgebra::{ComplexField, Vector3};

use super::lanes::for_each_in_lanes;

/// The median angle (rad) between the rays from `viewpoint` of horizontally adjacent pixels
/// with a point, over about 2,000 pairs spread over the frame, and how many pairs it is the
/// median of; `None` without a pair.
pub fn angular_pitch(
    points: &[[f32; 3]],
    width: usize,
    height: usize,
    viewpoint: [f32; 3],
) -> Option<(f64, usize)> {
    if width < 2 || width * height != points.len() {
        return None;
    }
    let o = Vector3::new(
        viewpoint[0] as f64,
        viewpoint[1] as f64,
        viewpoint[2] as f64,
    );
    let ray = |p: [f32; 3]| {
        let d = Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64) - o;
        d.try_normalize(0.0)
    };
    // The cosine of each pair's angle; the median angle is the `acos` of the median cosine
    // (`acos` falls as its argument rises): one `acos` rather than 2,000, which were 3.5 % of
    // a 6-object frame's time at 4cae393 (`perf record` of `perceive_timing` on the
    // clutter-6-s1000 frame of `skills/benches/pcl/compare.sh`). The cosine is worked out as
    // nalgebra's `angle` does before its `acos`, so the pitch is what that gave, bit for bit. A
    // pair at a zero angle (cosine 1) or without a finite angle is left out.
    let cosine = |a: Vector3<f64>, b: Vector3<f64>| {
        let (n1, n2) = (a.norm(), b.norm());
        if n1 == 0.0 || n2 == 0.0 {
            return 1.0;
        }
        (a.dot(&b) / (n1 * n2)).clamp(-1.0, 1.0)
    };
    let step = (points.len() / 2048).max(1);
    let mut cosines: Vec<f64> = (0..points.len())
        .step_by(step)
        .filter(|&i| i % width + 1 < width)
        .filter_map(|i| Some(cosine(ray(points[i])?, ray(points[i + 1])?)))
        .filter(|c| *c < 1.0)
        .collect();
    if cosines.is_empty() {
        return None;
    }
    let mid = cosines.len() / 2;
    let samples = cosines.len();
    // Largest cosine first: the angles' ascending order.
    let median = *cosines.select_nth_unstable_by(mid, |a, b| b.total_cmp(a)).1;
    // nalgebra's `acos` (`angle` used it), so the pitch is what it was, bit for bit.
    Some((ComplexField::acos(median), samples))
}

/// The area (m^2) the pixels `members` cover across the rays from `viewpoint`: each pixel at
/// range r covers (r x pitch)^2. What a piece of an object shows the camera, whatever its range.
///
/// Summed in four lanes (`lanes.rs`), so that four additions are under way at once rather than
/// each waiting for the last: the segmentation asks this of every cluster and every patch,
/// several times (callgrind of `perception_instructions` at 8447a54: about 1 % of a frame's
/// instructions, in four lanes).
pub fn visible_area(points: &[[f32; 3]], members: &[u32], viewpoint: [f32; 3], pitch: f64) -> f64 {
    let o = viewpoint;
    let r2 = |i: u32| {
        let p = points[i as usize];
        let d = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
        f64::from(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    };
    let mut lanes = [0.0f64; 4];
    for_each_in_lanes::<_, 4>(members, |lane, &i| lanes[lane] += r2(i));
    ((lanes[0] + lanes[1]) + (lanes[2] + lanes[3])) * pitch * pitch
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_median_cosine_gives_the_median_angle() {
        // A 40 x 30 frame of rays with uneven steps between columns (a lens with distortion,
        // noise), some without a return.
        let (w, h) = (40, 30);
        let pts: Vec<[f32; 3]> = (0..w * h)
            .map(|i| {
                let (u, v) = (i % w, i / w);
                if (u * 7 + v * 3) % 11 == 0 {
                    return [f32::NAN; 3];
                }
                let a = u as f32 * 0.004 + ((u * u + v) % 5) as f32 * 1e-4;
                let r = 1.0 + ((u + 2 * v) % 7) as f32 * 0.01;
                [r * a.sin(), v as f32 * 0.004, r * a.cos()]
            })
            .collect();
        let (got, n) = angular_pitch(&pts, w, h, [0.0; 3]).unwrap();
        // Every pair's angle, by nalgebra, and their median.
        let ray =
            |p: [f32; 3]| Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64).try_normalize(0.0);
        let mut angles: Vec<f64> = (0..w * h)
            .filter(|&i| i % w + 1 < w)
            .filter_map(|i| Some(ray(pts[i])?.angle(&ray(pts[i + 1])?)))
            .filter(|a| a.is_finite() && *a > 0.0)
            .collect();
        assert_eq!(n, angles.len());
        let mid = angles.len() / 2;
        let want = *angles.select_nth_unstable_by(mid, f64::total_cmp).1;
        assert_eq!(got, want);
    }

    #[test]
    fn the_pitch_is_measured_from_the_rays() {
        let pts: Vec<[f32; 3]> = (0..100)
            .map(|i| {
                let a = (i % 10) as f32 * 0.004;
                [a.sin(), (i / 10) as f32 * 0.004, a.cos()]
            })
            .collect();
        let (p, n) = angular_pitch(&pts, 10, 10, [0.0; 3]).unwrap();
        assert!((p - 0.004).abs() < 2e-4, "{p}");
        assert!(n > 0);
        assert!(angular_pitch(&[[f32::NAN; 3]; 4], 2, 2, [0.0; 3]).is_none());
    }
}
