//! The camera's angular pitch, measured from the points: the angle between the rays of two
//! neighbouring pixels. A file need not say what camera took it, and the pitch is what turns a
//! pixel count into an area (`appendages.rs`, `cuts.rs`) and a range into a point spacing
//! (`checks.rs`).

use nalgebra::Vector3;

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
    let step = (points.len() / 2048).max(1);
    let mut angles: Vec<f64> = (0..points.len())
        .step_by(step)
        .filter(|&i| i % width + 1 < width)
        .filter_map(|i| {
            let (a, b) = (ray(points[i])?, ray(points[i + 1])?);
            Some(a.angle(&b))
        })
        .filter(|a| a.is_finite() && *a > 0.0)
        .collect();
    if angles.is_empty() {
        return None;
    }
    let mid = angles.len() / 2;
    let samples = angles.len();
    Some((
        *angles.select_nth_unstable_by(mid, f64::total_cmp).1,
        samples,
    ))
}

/// The area (m^2) the pixels `members` cover across the rays from `viewpoint`: each pixel at
/// range r covers (r x pitch)^2. What a piece of an object shows the camera, whatever its range.
pub fn visible_area(points: &[[f32; 3]], members: &[u32], viewpoint: [f32; 3], pitch: f64) -> f64 {
    let o = viewpoint;
    members
        .iter()
        .map(|&i| {
            let p = points[i as usize];
            let d = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
            f64::from(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        })
        .sum::<f64>()
        * pitch
        * pitch
}

#[cfg(test)]
mod tests {
    use super::*;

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
