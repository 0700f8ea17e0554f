//! How far a cluster's points reach, measured along the camera's horizontal line of sight and
//! across it, and up: the extent the grasp needs where the Gaussian's mean misleads.
//!
//! Why: the camera sees an object's top and its near side, never its far side. The points'
//! mean is therefore pulled toward the camera — by 6-35 mm on the Table-I objects in the
//! simulator — and below its top, while the object's far edge and
//! its top are seen: the far edge of the top face, the highest points. The middle of the range
//! the points span along the line of sight is the middle of the object for any shape that is
//! symmetric front to back, and the highest point is its top. Ranges are taken between the 2nd
//! and 98th percentiles, so a stray mixed pixel does not stretch them.
//!
//! Measured (`cargo run --release -p rosie-skills --example view_bias`, six placements of each
//! Table-I object): the range's middle is within 3 mm of the true centre along the line of sight
//! for the cups, the tape roll and the small filters, where the mean is 6-9 mm off; for the
//! others, whose far edge the camera does not quite see, it is 3-16 mm short, where the mean is
//! 9-35 mm.

use nalgebra::{Vector2, Vector3};
use serde::{Deserialize, Serialize};

/// The fraction of points left out at each end of a range.
const TRIM: f64 = 0.02;

/// A cluster's extent in the robot base frame, along the camera's horizontal line of sight and
/// across it, and in height.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ViewExtent {
    /// The horizontal line of sight to the cluster (unit, robot base x-y).
    pub direction: [f64; 2],
    /// The nearest and farthest reach along `direction` (m, from the robot base origin).
    pub along: [f64; 2],
    /// The reach across it, to the left of `direction` (m).
    pub across: [f64; 2],
    /// The lowest and highest points (m).
    pub height: [f64; 2],
}

impl ViewExtent {
    /// The extent of `points` at `members` (robot base frame) seen from a camera at `camera`
    /// (robot base frame); `None` for no members or a cluster straight below the camera.
    pub fn of_points(points: &[[f32; 3]], members: &[u32], camera: &Vector3<f64>) -> Option<Self> {
        let n = members.len();
        if n == 0 {
            return None;
        }
        let p = |i: u32| {
            let q = points[i as usize];
            Vector3::new(f64::from(q[0]), f64::from(q[1]), f64::from(q[2]))
        };
        // Summed in f64 from the f32 points, not the Gaussian's mean (computed about its first
        // point): the direction the ranges are taken along is this one, to the last bit.
        let centroid = members.iter().map(|&i| p(i)).sum::<Vector3<f64>>() / n as f64;
        let sight = (centroid - camera).xy();
        // Also catches a NaN point.
        if sight.norm().is_nan() || sight.norm() <= 1e-6 {
            return None;
        }
        let d = sight.normalize();
        let left = Vector2::new(-d.y, d.x);
        // One scratch buffer for the three ranges, in turn.
        let range = |f: &dyn Fn(&[f32; 3]) -> f64, buf: &mut Vec<f64>| {
            buf.clear();
            buf.extend(members.iter().map(|&i| f(&points[i as usize])));
            trimmed_range(buf)
        };
        let xy = |q: &[f32; 3]| Vector2::new(f64::from(q[0]), f64::from(q[1]));
        let mut buf = Vec::with_capacity(members.len());
        Some(Self {
            direction: [d.x, d.y],
            along: range(&|q| xy(q).dot(&d), &mut buf),
            across: range(&|q| xy(q).dot(&left), &mut buf),
            height: range(&|q| f64::from(q[2]), &mut buf),
        })
    }

    /// The middle of the range along the line of sight and across it, at height `z` (robot base).
    pub fn centre_at(&self, z: f64) -> Vector3<f64> {
        let d = Vector2::from(self.direction);
        let left = Vector2::new(-d.y, d.x);
        let mid = |r: [f64; 2]| 0.5 * (r[0] + r[1]);
        let xy = d * mid(self.along) + left * mid(self.across);
        Vector3::new(xy.x, xy.y, z)
    }
}

/// The 2nd and 98th percentiles of `v` (reordered in place).
fn trimmed_range(v: &mut [f64]) -> [f64; 2] {
    let n = v.len();
    let k = ((n as f64) * TRIM).floor() as usize;
    let lo = *v.select_nth_unstable_by(k, f64::total_cmp).1;
    let hi = *v.select_nth_unstable_by(n - 1 - k, f64::total_cmp).1;
    [lo, hi]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_visible_half_of_a_ring_gives_its_centre_and_top() {
        // A cylinder of radius 3 cm at (0.6, 0.1), 0.75-0.81 m: its near half side and its top
        // disc, as a camera at the origin, 1.4 m up, sees them.
        let mut pts = Vec::new();
        let c = Vector2::new(0.6, 0.1);
        let d = c.normalize();
        for a in 0..90 {
            let t = std::f64::consts::PI * (a as f64 / 89.0 - 0.5);
            // The near half: angles facing back toward the camera.
            let dir = -d * t.cos() + Vector2::new(-d.y, d.x) * t.sin();
            for h in 0..6 {
                let xy = c + dir * 0.03;
                pts.push([xy.x as f32, xy.y as f32, (0.75 + 0.01 * h as f64) as f32]);
            }
        }
        for r in 0..4 {
            for a in 0..36 {
                let t = a as f64 * std::f64::consts::TAU / 36.0;
                let xy = c + Vector2::new(t.cos(), t.sin()) * (0.0075 * r as f64 + 0.0075);
                pts.push([xy.x as f32, xy.y as f32, 0.81]);
            }
        }
        let members: Vec<u32> = (0..pts.len() as u32).collect();
        let mean: Vector3<f64> = pts
            .iter()
            .map(|p| Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64))
            .sum::<Vector3<f64>>()
            / pts.len() as f64;
        let e = ViewExtent::of_points(&pts, &members, &Vector3::new(0.0, 0.0, 1.4)).unwrap();
        let centre = e.centre_at(0.78);
        // Within 6 mm (the trim takes a few of the far edge's points off), where the mean is
        // more than 8 mm toward the camera.
        assert!((centre.xy() - c).norm() < 0.006, "{centre:?}");
        assert!((e.height[1] - 0.81).abs() < 1e-6);
        // The mean is pulled toward the camera.
        assert!((mean.xy() - c).dot(&d) < -0.008, "{mean:?}");
    }

    #[test]
    fn no_members_or_a_point_below_the_camera_has_no_extent() {
        let pts = [[0.0f32, 0.0, 0.75]];
        assert_eq!(ViewExtent::of_points(&pts, &[], &Vector3::zeros()), None);
        assert_eq!(
            ViewExtent::of_points(&pts, &[0], &Vector3::new(0.0, 0.0, 1.4)),
            None
        );
    }
}
