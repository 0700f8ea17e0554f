//! Euclidean clustering: two candidate points belong to one object when a chain of candidates
//! links them with steps shorter than the tolerance.
//!
//! On an organised frame the steps are looked for among the pixels of a `(2r+1)^2` window: with
//! r = 1 the eight neighbours (at 1 m an SR4000 pixel is 4 mm wide), with r = 2 also the pixels
//! beyond a dropped one. Unorganised
//! clouds use a hash of voxels one tolerance wide, whose 27 neighbours hold every point within
//! it.

use std::collections::HashMap;

use super::grid::{column_row, window};

/// Label of a point in no cluster.
pub const UNLABELLED: u32 = u32::MAX;

/// How pixels of an organised frame link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridLinks {
    /// Half-width of the pixel window searched.
    pub radius: usize,
    /// Largest step between linked points (m).
    pub tolerance: f64,
    /// The camera's optical centre, in the points' frame.
    pub viewpoint: [f32; 3],
    /// Two pixels do not link when their difference lies within this angle (rad) of the
    /// viewing ray: that is a step across a depth discontinuity, and the mixed ("flying")
    /// pixels the jump-edge test leaves in the middle of a 4-5 cm jump would otherwise bridge
    /// two objects standing a few centimetres apart. Surface neighbours differ across the ray.
    pub min_angle: f64,
}

impl GridLinks {
    /// The link test with its squares worked out once, for the inner loops.
    pub fn test(&self) -> LinkTest {
        let cos = self.min_angle.cos() as f32;
        LinkTest {
            viewpoint: self.viewpoint,
            tol2: (self.tolerance * self.tolerance) as f32,
            cos2: cos * cos,
        }
    }
}

/// [`GridLinks`]'s test between two points, ready to apply.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkTest {
    viewpoint: [f32; 3],
    tol2: f32,
    cos2: f32,
}

impl LinkTest {
    /// Whether points `p` and `q` are near enough to link and their difference runs across
    /// the viewing ray of `p`.
    #[inline]
    pub fn link(&self, p: [f32; 3], q: [f32; 3]) -> bool {
        self.linked_distance2(p, q).is_some()
    }

    /// The squared distance (m^2) from `p` to `q` when they link ([`LinkTest::link`]).
    #[inline]
    pub fn linked_distance2(&self, p: [f32; 3], q: [f32; 3]) -> Option<f32> {
        let o = self.viewpoint;
        let ray = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
        let rr = ray[0] * ray[0] + ray[1] * ray[1] + ray[2] * ray[2];
        let d = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
        let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        let along = ray[0] * d[0] + ray[1] * d[1] + ray[2] * d[2];
        (dd < self.tol2 && along * along <= self.cos2 * rr * dd).then_some(dd)
    }
}

/// Clusters of the `candidate` pixels of an organised `width` x `height` frame: pixels within
/// `links.radius` of each other link when `links` and `accept(i, j)` both say so. Returns the
/// pixel indices of each cluster with at least `min_size` and at most `max_size` points.
#[allow(clippy::too_many_arguments)]
pub fn grid_clusters(
    points: &[[f32; 3]],
    candidate: &[bool],
    width: usize,
    height: usize,
    links: &GridLinks,
    min_size: usize,
    max_size: usize,
    accept: impl Fn(usize, usize) -> bool,
) -> Vec<Vec<u32>> {
    let test = links.test();
    flood_fill(candidate, min_size, max_size, |i, fill| {
        let p = points[i];
        let (u, v) = column_row(i, width);
        window(u, v, links.radius, width, height).for_each(|(_, _, j)| {
            if fill.open(j) && test.link(p, points[j]) && accept(i, j) {
                fill.take(j);
            }
        });
    })
}

/// Clusters of the `candidate` points of an unorganised cloud, through a voxel hash.
pub fn voxel_clusters(
    points: &[[f32; 3]],
    candidate: &[bool],
    tolerance: f64,
    min_size: usize,
    max_size: usize,
) -> Vec<Vec<u32>> {
    let cell = tolerance.max(1e-6) as f32;
    let key = |p: &[f32; 3]| {
        [
            (p[0] / cell).floor() as i32,
            (p[1] / cell).floor() as i32,
            (p[2] / cell).floor() as i32,
        ]
    };
    let mut grid: HashMap<[i32; 3], Vec<u32>> = HashMap::new();
    for (i, p) in points.iter().enumerate() {
        if candidate[i] {
            grid.entry(key(p)).or_default().push(i as u32);
        }
    }
    let tol2 = cell * cell;
    flood_fill(candidate, min_size, max_size, |i, fill| {
        let p = points[i];
        let k = key(&p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(cell) = grid.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) else {
                        continue;
                    };
                    for &j in cell {
                        let j = j as usize;
                        if !fill.open(j) {
                            continue;
                        }
                        let q = points[j];
                        let d = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
                        if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < tol2 {
                            fill.take(j);
                        }
                    }
                }
            }
        }
    })
}

/// The visiting state of a flood fill, handed to the neighbour search.
struct Fill {
    /// Per point: a candidate not yet in any cluster (one flag, one load per neighbour).
    open: Vec<bool>,
    stack: Vec<u32>,
}

impl Fill {
    /// A candidate not yet in any cluster?
    #[inline]
    fn open(&self, j: usize) -> bool {
        self.open[j]
    }

    /// Puts `j` into the cluster being grown.
    #[inline]
    fn take(&mut self, j: usize) {
        self.open[j] = false;
        self.stack.push(j as u32);
    }
}

/// Grows one cluster from every candidate not yet clustered: `neighbours(i, fill)` calls
/// `fill.take(j)` for each open point `j` linked to `i`. Keeps clusters of `min_size` to
/// `max_size` points, each sorted.
fn flood_fill(
    candidate: &[bool],
    min_size: usize,
    max_size: usize,
    mut neighbours: impl FnMut(usize, &mut Fill),
) -> Vec<Vec<u32>> {
    let mut fill = Fill {
        open: candidate.to_vec(),
        stack: Vec::new(),
    };
    let mut out = Vec::new();
    for start in 0..candidate.len() {
        if !fill.open(start) {
            continue;
        }
        fill.take(start);
        let mut members = Vec::new();
        while let Some(i) = fill.stack.pop() {
            members.push(i);
            neighbours(i as usize, &mut fill);
        }
        if (min_size..=max_size).contains(&members.len()) {
            members.sort_unstable();
            out.push(members);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn links() -> GridLinks {
        GridLinks {
            radius: 2,
            tolerance: 0.02,
            viewpoint: [0.0, 0.0, 0.0],
            min_angle: 15f64.to_radians(),
        }
    }

    /// Two 10 x 10 patches at 1 m, 5 mm pixels, 3 cm apart on a 40 x 10 grid.
    fn two_patches() -> (Vec<[f32; 3]>, Vec<bool>) {
        let (w, h) = (40, 10);
        let mut pts = vec![[f32::NAN; 3]; w * h];
        let mut cand = vec![false; w * h];
        for v in 0..h {
            for u in 0..w {
                let i = v * w + u;
                pts[i] = [u as f32 * 0.005, v as f32 * 0.005, 1.0];
                cand[i] = !(10..16).contains(&u);
            }
        }
        (pts, cand)
    }

    #[test]
    fn patches_three_centimetres_apart_are_two_clusters_on_the_grid_and_in_voxels() {
        let (pts, cand) = two_patches();
        let g = grid_clusters(&pts, &cand, 40, 10, &links(), 30, 10_000, |_, _| true);
        assert_eq!(g.iter().map(Vec::len).collect::<Vec<_>>(), [100, 240]);
        let v = voxel_clusters(&pts, &cand, 0.02, 30, 10_000);
        let mut sizes: Vec<usize> = v.iter().map(Vec::len).collect();
        sizes.sort();
        assert_eq!(sizes, [100, 240]);
    }

    #[test]
    fn small_clusters_are_dropped_and_a_bridge_joins() {
        let (pts, mut cand) = two_patches();
        cand[10..16].fill(true);
        let g = grid_clusters(&pts, &cand, 40, 10, &links(), 30, 10_000, |_, _| true);
        assert_eq!(g.len(), 1);
        assert_eq!(g[0].len(), 346);
        assert!(grid_clusters(&pts, &cand, 40, 10, &links(), 400, 10_000, |_, _| true).is_empty());
    }

    #[test]
    fn a_point_between_two_surfaces_along_the_ray_does_not_bridge_them() {
        // Three pixels in a row seen from the origin at 1.000, 1.012 (mixed) and 1.024 m.
        // Each step (12 mm) is under the tolerance, but it runs along the ray.
        let pts = [[0.0f32, 0.0, 1.0], [0.002, 0.0, 1.012], [0.004, 0.0, 1.024]];
        let g = grid_clusters(&pts, &[true; 3], 3, 1, &links(), 1, 10, |_, _| true);
        assert_eq!(g.len(), 3);
    }
}
