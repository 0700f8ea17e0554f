//! One Gaussian point distribution per cluster (seed paper, section IV): the mean and the 1/N
//! covariance of its points, "an approximated hull of the object" in 12 numbers, plus what the
//! grasp planner and the supervisor need to trust it: the point count, the frame, and whether the
//! cluster was cut by the image border or hidden behind something nearer (its extent is then
//! larger than it looks, and the approach is watched more closely), and how much of its image
//! silhouette it fills (`quality.rs`).

use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use rosie_drivers::frames::FrameId;
use serde::{Deserialize, Serialize};

use super::extent::ViewExtent;

/// A perceived object: one Gaussian point distribution per cluster (seed paper, section IV).
///
/// The mean and the 1/N covariance of its points are "an approximated hull of the object" in 12
/// numbers; with them comes what the grasp planner and the supervisor need to trust it: the point
/// count, the frame, and whether the cluster was cut by the image border or hidden behind
/// something nearer (its extent is then larger than it looks, and the approach is watched more
/// closely).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObjectGaussian {
    /// Centre of the points (m), in `frame`.
    pub mean: Vector3<f64>,
    /// Covariance of the points with 1/N normalisation (m^2), in `frame`.
    pub covariance: Matrix3<f64>,
    /// Points in the cluster.
    pub count: usize,
    /// The frame of `mean` and `covariance` (the robot base).
    pub frame: FrameId,
    /// A cluster pixel lies on the image border: the object may go on outside the view.
    pub touches_border: bool,
    /// A cluster pixel borders something nearer to the camera: part of the object is hidden.
    pub occluded: bool,
    /// Of the pixels inside the cluster's image silhouette (per image row, the span between
    /// its leftmost and rightmost pixel), the fraction that belong to the cluster
    /// ([`visible_fraction`](super::quality::visible_fraction)). 1 on unorganised clouds (no
    /// image to measure it on) and in JSON written before the field existed.
    #[serde(default = "fully_visible")]
    pub visible_fraction: f64,
    /// How far the points reach along the camera's line of sight, across it and up
    /// ([`ViewExtent`]); `None` when not measured (JSON written before the field existed, a
    /// cluster straight below the camera).
    #[serde(default)]
    pub extent: Option<ViewExtent>,
}

/// `visible_fraction` when nothing was measured.
fn fully_visible() -> f64 {
    1.0
}

impl ObjectGaussian {
    /// The Gaussian of `points` (robot frame) at `indices`; `None` for an empty set.
    pub fn of_points(points: &[[f32; 3]], indices: &[u32], frame: FrameId) -> Option<Self> {
        let first = points.get(*indices.first()? as usize)?;
        let o = Vector3::new(first[0] as f64, first[1] as f64, first[2] as f64);
        let (mut s1, mut s2) = (Vector3::zeros(), Matrix3::zeros());
        for &i in indices {
            let p = points[i as usize];
            let d = Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64) - o;
            s1 += d;
            s2 += d * d.transpose();
        }
        let n = indices.len() as f64;
        let m = s1 / n;
        Some(Self {
            mean: o + m,
            covariance: s2 / n - m * m.transpose(),
            count: indices.len(),
            frame,
            touches_border: false,
            occluded: false,
            visible_fraction: 1.0,
            extent: None,
        })
    }

    /// The object as standing on a table whose top is at `table_z` (same frame): its vertical
    /// extent reaches down to the table, and its middle is where the middle of what was seen of
    /// it is, not where the points' mean is.
    ///
    /// Why: the camera looks down on the table, so a cluster holds an object's top and the side
    /// facing the camera: its mean sits above the object's middle and toward the camera
    /// ([`ViewExtent`]; 6-35 mm on the Table-I objects, `examples/view_bias.rs`). A grasp centred on that mean closes its
    /// pinch at the rim, or off to one side of a round object, which squeezes it out. The seed
    /// planner already assumes objects stand upright on the table (its alpha is top or side for
    /// that reason); this takes the same assumption one step further.
    ///
    /// The top is the highest points with a measured extent (else where a uniform extent with
    /// the points' vertical spread would end, `mean + sqrt(3) sigma_z`); the extent from the table
    /// to the top replaces the vertical part of the Gaussian (the mean's height the middle, the
    /// variance a uniform extent's, `h^2 / 12`, the couplings to z scaled with it). With a
    /// measured extent the mean moves horizontally to the middle of the range along the camera's
    /// line of sight. A Gaussian whose top is not above the table is returned as it is.
    pub fn resting_on(&self, table_z: f64) -> Self {
        let var_z = self.covariance[(2, 2)].max(0.0);
        let top = match &self.extent {
            Some(e) => e.height[1],
            None => self.mean.z + 3f64.sqrt() * var_z.sqrt(),
        };
        let height = top - table_z;
        if !(height.is_finite() && height > 0.0) {
            return self.clone();
        }
        let mut g = self.clone();
        g.mean.z = table_z + 0.5 * height;
        if let Some(e) = &self.extent {
            let d = nalgebra::Vector2::from(e.direction);
            let along = 0.5 * (e.along[0] + e.along[1]) - g.mean.xy().dot(&d);
            g.mean.x += d.x * along;
            g.mean.y += d.y * along;
        }
        let new_var = height * height / 12.0;
        let scale = if var_z > 0.0 {
            (new_var / var_z).sqrt()
        } else {
            0.0
        };
        for i in 0..2 {
            g.covariance[(i, 2)] *= scale;
            g.covariance[(2, i)] *= scale;
        }
        g.covariance[(2, 2)] = new_var;
        g
    }

    /// Whether the extent is uncertain (cut by the border or occluded).
    pub fn extent_uncertain(&self) -> bool {
        self.touches_border || self.occluded
    }

    /// Standard deviations along the principal axes, smallest first, with the axes (columns).
    pub fn principal_axes(&self) -> (Vector3<f64>, Matrix3<f64>) {
        let e = SymmetricEigen::new(self.covariance);
        let mut order = [0usize, 1, 2];
        order.sort_by(|&a, &b| e.eigenvalues[a].total_cmp(&e.eigenvalues[b]));
        let sd = Vector3::from_fn(|k, _| e.eigenvalues[order[k]].max(0.0).sqrt());
        let axes = Matrix3::from_fn(|r, c| e.eigenvectors[(r, order[c])]);
        (sd, axes)
    }
}

/// Border and occlusion flags of a cluster on an organised frame. `range` is each pixel's
/// distance from the camera (NaN without return), `label` its cluster; a boundary pixel of
/// cluster `me` is occluded when a pixel of something else within `window` pixels is nearer by
/// more than `jump` (m).
#[allow(clippy::too_many_arguments)]
pub fn edge_flags(
    members: &[u32],
    me: u32,
    label: &[u32],
    range: &[f32],
    width: usize,
    height: usize,
    window: usize,
    jump: f64,
) -> (bool, bool) {
    let mut border = false;
    let mut occluded = false;
    for &i in members {
        let i = i as usize;
        let (u, v) = (i % width, i / width);
        if u == 0 || v == 0 || u + 1 == width || v + 1 == height {
            border = true;
        }
        if occluded {
            continue;
        }
        let inside = |j: usize| label[j] == me;
        let interior = u > 0
            && v > 0
            && u + 1 < width
            && v + 1 < height
            && inside(i - 1)
            && inside(i + 1)
            && inside(i - width)
            && inside(i + width);
        if interior {
            continue;
        }
        let limit = range[i] - jump as f32;
        // The window clipped at the image border once, then whole rows of it.
        let (u0, u1) = (
            u.saturating_sub(window),
            u.saturating_add(window).min(width - 1),
        );
        let (v0, v1) = (
            v.saturating_sub(window),
            v.saturating_add(window).min(height - 1),
        );
        occluded = (v0..=v1).any(|vv| {
            let row = vv * width + u0..=vv * width + u1;
            label[row.clone()]
                .iter()
                .zip(&range[row])
                .any(|(&l, &r)| l != me && r < limit)
        });
        if border && occluded {
            break;
        }
    }
    (border, occluded)
}

#[cfg(test)]
mod resting_tests {
    use super::*;

    #[test]
    fn a_cluster_seen_from_above_reaches_down_to_the_table() {
        // The top 2 cm of a 6 cm cup on a table at 0.75 m: points spread uniformly over
        // 0.79-0.81 m, mean 0.80, sigma 0.02 / sqrt(12).
        let mut g = ObjectGaussian::of_points(&[[0.0, 0.0, 0.0]], &[0], FrameId::RobotBase)
            .expect("one point");
        g.mean = Vector3::new(0.6, 0.0, 0.80);
        g.covariance = Matrix3::from_diagonal(&Vector3::new(1e-4, 1e-4, 0.02f64.powi(2) / 12.0));
        g.covariance[(0, 2)] = 1e-5;
        g.covariance[(2, 0)] = 1e-5;
        let r = g.resting_on(0.75);
        assert!((r.mean.z - 0.78).abs() < 1e-9, "{}", r.mean.z);
        assert!((r.covariance[(2, 2)] - 0.06f64.powi(2) / 12.0).abs() < 1e-12);
        assert_eq!(r.mean.xy(), g.mean.xy());
        assert_eq!(r.covariance[(0, 0)], g.covariance[(0, 0)]);
        assert!(
            (r.covariance[(0, 2)] - 3e-5).abs() < 1e-12,
            "coupling scaled by 3"
        );
        // Below the table: unchanged.
        assert_eq!(g.resting_on(0.9), g);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_one_over_n_covariance_of_a_known_set() {
        let pts = [
            [1.0f32, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 2.0, 0.0],
            [0.0, -2.0, 0.0],
        ];
        let g = ObjectGaussian::of_points(&pts, &[0, 1, 2, 3], FrameId::RobotBase).unwrap();
        assert!(g.mean.norm() < 1e-12);
        // 1/N: var x = (1 + 1) / 4, var y = (4 + 4) / 4.
        assert!((g.covariance[(0, 0)] - 0.5).abs() < 1e-12);
        assert!((g.covariance[(1, 1)] - 2.0).abs() < 1e-12);
        assert!(g.covariance[(0, 1)].abs() < 1e-12);
        let (sd, axes) = g.principal_axes();
        assert!((sd[2] - 2f64.sqrt()).abs() < 1e-9 && axes[(1, 2)].abs() > 0.99);
        assert!(ObjectGaussian::of_points(&pts, &[], FrameId::RobotBase).is_none());
    }

    #[test]
    fn a_cluster_next_to_a_nearer_one_is_occluded_and_the_nearer_is_not() {
        // 6 x 1 row: pixels 0..3 far (cluster 0, 2 m), 3..6 near (cluster 1, 1 m).
        let label = [0u32, 0, 0, 1, 1, 1];
        let range = [2.0f32, 2.0, 2.0, 1.0, 1.0, 1.0];
        let (b0, o0) = edge_flags(&[0, 1, 2], 0, &label, &range, 6, 1, 2, 0.03);
        let (b1, o1) = edge_flags(&[3, 4, 5], 1, &label, &range, 6, 1, 2, 0.03);
        assert!(o0 && !o1);
        assert!(b0 && b1, "a one-row image is all border");
    }
}
