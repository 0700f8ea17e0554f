//! The table's outline: the convex hull of the plane's inliers, in plane coordinates. Points
//! above the plane count as objects only inside it, so the robot's own body, a chair or a person
//! next to the table stays out of the object list.
//!
//! On an organised frame only the leftmost and rightmost inlier of each image row can be hull
//! vertices (the camera's projection of a plane is a projective map, which keeps convexity, and
//! a point between two others of its row is inside), so the hull is built from at most
//! 2 x rows points instead of every inlier.

use nalgebra::Vector3;

use super::local_plane::perpendicular_basis;
use super::plane::TablePlane;

/// A convex polygon on the plane, counter-clockwise, in the plane's `(e1, e2)` coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct Outline {
    /// Origin of the plane coordinates (m, robot base frame): the first hull input point
    /// projected on the plane.
    pub origin: Vector3<f64>,
    /// First in-plane unit axis (robot base frame), perpendicular to the plane's normal.
    pub e1: Vector3<f64>,
    /// Second in-plane unit axis (robot base frame), `normal x e1`, so `(e1, e2, normal)` is
    /// right-handed and the hull turns counter-clockwise seen from above.
    pub e2: Vector3<f64>,
    /// Hull vertices `[along e1, along e2]` (m) from `origin`, counter-clockwise.
    pub hull: Vec<[f64; 2]>,
}

impl Outline {
    /// Plane axes for `plane`, with the origin at `origin` projected on it.
    pub fn frame(
        plane: &TablePlane,
        origin: Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let n = plane.normal;
        let (e1, e2) = perpendicular_basis(&n);
        (origin - n * plane.height(&origin), e1, e2)
    }

    /// The hull of `points` (robot frame), projected on the plane.
    pub fn from_points(plane: &TablePlane, points: impl Iterator<Item = Vector3<f64>>) -> Self {
        let mut pts = points.peekable();
        let first = pts.peek().copied().unwrap_or_default();
        let (origin, e1, e2) = Self::frame(plane, first);
        let mut flat: Vec<[f64; 2]> = pts
            .map(|p| {
                let d = p - origin;
                [d.dot(&e1), d.dot(&e2)]
            })
            .collect();
        let hull = convex_hull(&mut flat);
        Self {
            origin,
            e1,
            e2,
            hull,
        }
    }

    /// Whether `p` (robot frame) projects inside the outline grown by `margin` (m).
    pub fn contains(&self, p: &Vector3<f64>, margin: f64) -> bool {
        let d = p - self.origin;
        let q = [d.dot(&self.e1), d.dot(&self.e2)];
        let h = &self.hull;
        if h.len() < 3 {
            return false;
        }
        for k in 0..h.len() {
            let a = h[k];
            let b = h[(k + 1) % h.len()];
            let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
            let len = (ex * ex + ey * ey).sqrt();
            if len == 0.0 {
                continue;
            }
            // Distance to the left of edge a->b (inside is left for a CCW hull).
            let left = (ex * (q[1] - a[1]) - ey * (q[0] - a[0])) / len;
            if left < -margin {
                return false;
            }
        }
        true
    }
}

/// Andrew's monotone chain; returns the hull counter-clockwise without repeating the first point.
pub fn convex_hull(pts: &mut [[f64; 2]]) -> Vec<[f64; 2]> {
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    if pts.len() < 3 {
        return pts.to_vec();
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(pts.len() + 1);
    for &p in pts.iter() {
        while hull.len() >= 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
            hull.pop();
        }
        hull.push(p);
    }
    let lower = hull.len() + 1;
    for &p in pts.iter().rev().skip(1) {
        while hull.len() >= lower && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
            hull.pop();
        }
        hull.push(p);
    }
    hull.pop();
    hull
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_square_of_points_gives_its_corners_and_contains_its_inside() {
        let plane = TablePlane {
            normal: Vector3::z(),
            offset: -0.75,
        };
        let pts = (0..=10).flat_map(|i| {
            (0..=10)
                .map(move |j| Vector3::new(0.4 + i as f64 * 0.05, -0.25 + j as f64 * 0.05, 0.75))
        });
        let o = Outline::from_points(&plane, pts);
        assert_eq!(o.hull.len(), 4);
        assert!(o.contains(&Vector3::new(0.6, 0.0, 0.9), 0.0));
        assert!(!o.contains(&Vector3::new(0.95, 0.0, 0.9), 0.0));
        assert!(o.contains(&Vector3::new(0.91, 0.0, 0.9), 0.02));
    }
}
