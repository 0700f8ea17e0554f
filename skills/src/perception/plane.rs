//! The supporting plane by RANSAC, with the prior that it is horizontal in the robot frame.

use super::lanes::for_each_in_lanes;
use super::local_plane::point;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use serde::{Deserialize, Serialize};

/// A plane `normal . p + offset = 0` with `normal` a unit vector pointing up.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TablePlane {
    /// Unit normal in the robot base frame, oriented up (positive z).
    pub normal: Vector3<f64>,
    /// Signed offset (m): minus the distance from the robot base origin to the plane along
    /// `normal`, so a table top 0.75 m above the base origin has an offset near -0.75.
    pub offset: f64,
}

impl TablePlane {
    /// Signed height of `p` above the plane (m).
    pub fn height(&self, p: &Vector3<f64>) -> f64 {
        self.normal.dot(p) + self.offset
    }

    /// Height of the plane under the point `(x, y)` (m); the normal is near vertical.
    pub fn z_at(&self, x: f64, y: f64) -> f64 {
        -(self.offset + self.normal.x * x + self.normal.y * y) / self.normal.z
    }
}

/// The least-squares refinement is fitted on every k-th candidate (in image order, so spread over
/// the whole view), k = n / this, rounded down (at least 1): between this many and twice as many
/// points (5,000 of a frame's ~20,000); the final inlier count and residual are over all of them.
/// Why: the refinement's two passes over every valid point were the largest part of the plane's
/// time and a tenth of the frame's (`perf record` of `perceive_timing`, BENCHMARKS.md), and
/// thousands of points spread over the table fix its normal to about a hundredth of a degree (an
/// estimate: a few millimetres of range noise over the points' spread across the table, some 30
/// cm, and the square root of their number). In a development measurement (the stride set by
/// hand, not kept as a setting) every clutter benchmark figure stayed the same with every point,
/// every 4th or every 8th.
const REFINE_POINTS: usize = 4096;

/// Lanes of the sums over many points: independent running sums, added at the end.
const LANES: usize = 8;

/// Probability of having drawn at least one all-inlier hypothesis at which the search stops.
const CONFIDENCE: f64 = 0.9999;
/// Fewest hypotheses drawn, whatever the inlier fraction.
const MIN_HYPOTHESES: usize = 20;

/// The plane and how well it fits.
///
/// The prior does two things: a hypothesis whose normal tilts more than `max_tilt` from the
/// robot's z axis is rejected before it is scored (so a wall or an object's side never wins),
/// and the normal is oriented up, so "above the plane" means above the table. Hypotheses are
/// scored (MSAC: truncated squared residuals) on a fixed random subset of the points, which is
/// as discriminating as the whole frame for a plane covering a good part of the view and costs a
/// twentieth; the winner is refined by least squares on its inliers among every k-th point
/// (4,096, `REFINE_POINTS`), and its inliers are counted among all.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlaneFit {
    /// The fitted plane, refined by least squares on its inliers (robot base frame).
    pub plane: TablePlane,
    /// Points within the distance threshold.
    pub inliers: usize,
    /// Inliers over the valid points searched.
    pub inlier_fraction: f64,
    /// Root mean square distance of the inliers to the plane (m).
    pub rms: f64,
    /// Angle of the normal from the robot's z axis (rad).
    pub tilt: f64,
}

/// RANSAC settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RansacSettings {
    /// Inlier distance to the plane (m); residuals are truncated at it when scoring (MSAC).
    pub threshold: f64,
    /// Three-point hypotheses drawn.
    pub iterations: usize,
    /// Points each hypothesis is scored on.
    pub score_sample: usize,
    /// Horizontal prior: largest angle between a hypothesis' normal and the robot's z axis
    /// (rad, below pi/2).
    pub max_tilt: f64,
    /// Fewest inliers of the refined plane for the fit to succeed.
    pub min_inliers: usize,
    /// Seed of the sampler: the same frame and seed give the same plane.
    pub seed: u64,
}

/// Deterministic splitmix64: the same frame and seed always give the same plane.
pub(crate) struct SplitMix(u64);

impl SplitMix {
    pub(crate) fn new(seed: u64) -> Self {
        Self(seed ^ 0x9e37_79b9_7f4a_7c15)
    }
    pub(crate) fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    pub(crate) fn below(&mut self, n: usize) -> usize {
        (((self.next() >> 11) as u128 * n as u128) >> 53) as usize
    }
}

/// Fit the plane to `points` (robot frame) at the indices `candidates`. `Err(best_inliers)` when
/// no horizontal hypothesis reaches `min_inliers`.
pub fn fit(points: &[[f32; 3]], candidates: &[u32], s: &RansacSettings) -> Result<PlaneFit, usize> {
    let n = candidates.len();
    if n < 3 {
        return Err(0);
    }
    let mut rng = SplitMix::new(s.seed);
    let sample: Vec<[f32; 3]> = if n <= s.score_sample {
        candidates.iter().map(|&i| points[i as usize]).collect()
    } else {
        (0..s.score_sample)
            .map(|_| points[candidates[rng.below(n)] as usize])
            .collect()
    };
    let cos_tilt = s.max_tilt.cos();
    let t2 = (s.threshold * s.threshold) as f32;
    let mut best: Option<(f32, TablePlane)> = None;
    // Adaptive termination (Hartley and Zisserman, 4.7.1): enough hypotheses that, at the best
    // hypothesis's inlier fraction w, one of them was drawn from three inliers with probability
    // CONFIDENCE, 1 - (1 - w^3)^k; at least MIN_HYPOTHESES, at most `iterations`.
    let mut needed = s.iterations;
    for drawn in 0..s.iterations {
        if drawn >= needed.max(MIN_HYPOTHESES) {
            break;
        }
        let a = point(&points[candidates[rng.below(n)] as usize]);
        let b = point(&points[candidates[rng.below(n)] as usize]);
        let c = point(&points[candidates[rng.below(n)] as usize]);
        let cross = (b - a).cross(&(c - a));
        let norm = cross.norm();
        if norm < 1e-9 {
            continue;
        }
        let mut normal = cross / norm;
        if normal.z < 0.0 {
            normal = -normal;
        }
        if normal.z < cos_tilt {
            continue;
        }
        let offset = -normal.dot(&a);
        let (nx, ny, nz, d) = (
            normal.x as f32,
            normal.y as f32,
            normal.z as f32,
            offset as f32,
        );
        // In eight lanes (`lanes.rs`), so the additions need not wait for each other.
        let (mut costs, mut counts) = ([0.0f32; LANES], [0u32; LANES]);
        for_each_in_lanes::<_, LANES>(&sample, |lane, p| {
            let r = nx * p[0] + ny * p[1] + nz * p[2] + d;
            costs[lane] += (r * r).min(t2);
            counts[lane] += u32::from(r * r < t2);
        });
        let cost: f32 = costs.iter().sum();
        let inliers = counts.iter().sum::<u32>() as usize;
        if best.is_none_or(|(c0, _)| cost < c0) {
            best = Some((cost, TablePlane { normal, offset }));
            let w = inliers as f64 / sample.len() as f64;
            let miss = 1.0 - w * w * w;
            if miss <= 0.0 {
                needed = 0;
            } else if miss < 1.0 {
                needed = ((1.0 - CONFIDENCE).ln() / miss.ln()).ceil() as usize;
            }
        }
    }
    let Some((_, mut plane)) = best else {
        return Err(0);
    };
    // Least-squares refinement on the inliers, twice (the inlier set moves with the plane).
    for _ in 0..2 {
        let (count, mean, cov) = inlier_moments(points, candidates, &plane, s.threshold);
        if count < 3 {
            break;
        }
        let eig = SymmetricEigen::new(cov);
        let k = eig.eigenvalues.imin();
        let mut normal: Vector3<f64> = eig.eigenvectors.column(k).into_owned();
        if normal.z < 0.0 {
            normal = -normal;
        }
        if normal.z < cos_tilt {
            break;
        }
        plane = TablePlane {
            normal,
            offset: -normal.dot(&mean),
        };
    }
    // The final inliers and their residual, in one pass, in lanes as the scores are.
    let (mut counts, mut sums) = ([0usize; LANES], [0.0f64; LANES]);
    for_each_in_lanes::<_, LANES>(candidates, |lane, &i| {
        let r = plane.height(&point(&points[i as usize]));
        let inlier = r.abs() < s.threshold;
        counts[lane] += usize::from(inlier);
        sums[lane] += if inlier { r * r } else { 0.0 };
    });
    let (count, sum): (usize, f64) = (counts.iter().sum(), sums.iter().sum());
    if count < s.min_inliers {
        return Err(count);
    }
    let rms = (sum / count as f64).sqrt();
    Ok(PlaneFit {
        plane,
        inliers: count,
        inlier_fraction: count as f64 / n as f64,
        rms,
        tilt: plane.normal.z.clamp(-1.0, 1.0).acos(),
    })
}

/// Count, mean and 1/N covariance of the points within `threshold` of `plane`, among about
/// [`REFINE_POINTS`] of the `candidates` spread over them.
fn inlier_moments(
    points: &[[f32; 3]],
    candidates: &[u32],
    plane: &TablePlane,
    threshold: f64,
) -> (usize, Vector3<f64>, Matrix3<f64>) {
    // Shifted sums (about the first inlier) keep the covariance accurate in f64.
    let mut origin: Option<Vector3<f64>> = None;
    // The six distinct second moments (xx, xy, xz, yy, yz, zz).
    let (mut n, mut s1, mut s2) = (0usize, Vector3::zeros(), [0.0f64; 6]);
    let stride = (candidates.len() / REFINE_POINTS).max(1);
    for &i in candidates.iter().step_by(stride) {
        let p = point(&points[i as usize]);
        // A NaN height (a point that overflowed on its way into the robot frame) is no inlier,
        // as in the final count.
        let h = plane.height(&p).abs();
        if h.is_nan() || h >= threshold {
            continue;
        }
        let o = *origin.get_or_insert(p);
        let d = p - o;
        n += 1;
        s1 += d;
        for (acc, v) in s2.iter_mut().zip([
            d.x * d.x,
            d.x * d.y,
            d.x * d.z,
            d.y * d.y,
            d.y * d.z,
            d.z * d.z,
        ]) {
            *acc += v;
        }
    }
    if n == 0 {
        return (0, Vector3::zeros(), Matrix3::zeros());
    }
    let m = s1 / n as f64;
    let [xx, xy, xz, yy, yz, zz] = s2;
    let s2 = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
    let cov = s2 / n as f64 - m * m.transpose();
    (n, m + origin.unwrap_or_default(), cov)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> RansacSettings {
        RansacSettings {
            threshold: 0.02,
            iterations: 100,
            score_sample: 500,
            max_tilt: 15f64.to_radians(),
            min_inliers: 100,
            seed: 1,
        }
    }

    #[test]
    fn a_tilted_table_with_a_wall_is_found_and_the_wall_is_not() {
        let mut rng = SplitMix::new(3);
        let mut pts = Vec::new();
        // Table: z = 0.75 + 0.02 x, 60 x 60 grid with +-5 mm noise.
        for i in 0..60 {
            for j in 0..60 {
                let (x, y) = (0.4 + i as f64 * 0.01, -0.3 + j as f64 * 0.01);
                let noise = (rng.below(1000) as f64 / 1000.0 - 0.5) * 0.01;
                pts.push([x as f32, y as f32, (0.75 + 0.02 * x + noise) as f32]);
            }
        }
        // A bigger vertical wall at x = 1.2.
        for i in 0..80 {
            for j in 0..80 {
                pts.push([1.2, -0.4 + i as f32 * 0.01, 0.5 + j as f32 * 0.01]);
            }
        }
        let idx: Vec<u32> = (0..pts.len() as u32).collect();
        let fit = fit(&pts, &idx, &settings()).unwrap();
        let expected = Vector3::new(-0.02, 0.0, 1.0).normalize();
        assert!((fit.plane.normal - expected).norm() < 0.01, "{fit:?}");
        assert!((fit.plane.z_at(0.7, 0.0) - 0.764).abs() < 0.003);
        assert!(fit.inliers >= 3500 && fit.rms < 0.005, "{fit:?}");
        assert!((fit.tilt - 0.02f64.atan()).abs() < 0.01);
    }

    #[test]
    fn a_scene_of_walls_has_no_plane() {
        let pts: Vec<[f32; 3]> = (0..400)
            .map(|i| [1.0, (i % 20) as f32 * 0.01, (i / 20) as f32 * 0.01])
            .collect();
        let idx: Vec<u32> = (0..400).collect();
        assert!(fit(&pts, &idx, &settings()).is_err());
    }
}
