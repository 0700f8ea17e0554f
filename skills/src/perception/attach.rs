//! Pixels that may not link two objects still belong to one: after the clusters are grown from
//! the pixels that can be trusted to link (the *core*: valid, confident, not mixed), every other
//! pixel with a range above the table joins the cluster of its nearest core neighbour, when that
//! neighbour is near enough to link to. It never joins two clusters: it has one nearest
//! neighbour.
//!
//! Why: the tests that keep a cluster from bridging two objects (the jump-edge pair test, the
//! camera's confidence, the mixed-pixel test; `jump_edges.rs`) take the pixels that *could* be a
//! bridge, and on a frame at 1.2-1.5 m that is a large share of a small object's pixels (its
//! outline, its grazing faces, its dark patches: a third to a half of the on-surface pixels of
//! the clutter benchmark's objects 1.2-1.45 m away, before the range filter). Left
//! out, they pull the Gaussian's mean toward the object's well-lit middle and away from the
//! visible surface's centroid (issue 12), and a cluster holds under half of what the camera saw
//! of its object. Joined to the object they touch, they count for it without linking anything.

use super::grid::window;

/// Assigns each `attachable` pixel (not a core pixel) of an organised `width` x `height` frame
/// to the cluster of its nearest labelled core pixel within `radius` pixels and `tolerance` (m),
/// skipping neighbours whose difference runs within the link angle of the viewing ray (a step
/// across a depth discontinuity, as in `clusters::grid_clusters`). `label` holds each core
/// pixel's cluster (`< clusters`) and is updated in place; returns how many pixels joined.
#[allow(clippy::too_many_arguments)]
pub fn attach_to_nearest(
    points: &[[f32; 3]],
    attachable: &[bool],
    label: &mut [u32],
    clusters: usize,
    width: usize,
    height: usize,
    radius: usize,
    tolerance: f64,
    viewpoint: [f32; 3],
    min_angle: f64,
) -> Vec<(u32, u32)> {
    let n = points.len();
    if width * height != n || attachable.len() != n || label.len() != n {
        return Vec::new();
    }
    let tol2 = (tolerance * tolerance) as f32;
    let cos = min_angle.cos() as f32;
    let cos2 = cos * cos;
    let o = viewpoint;
    let mut joined = Vec::new();
    for v in 0..height {
        for u in 0..width {
            let i = v * width + u;
            if !attachable[i] || (label[i] as usize) < clusters {
                continue;
            }
            let p = points[i];
            let ray = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
            let rr = ray[0] * ray[0] + ray[1] * ray[1] + ray[2] * ray[2];
            let mut best = (tol2, u32::MAX);
            for (_, _, j) in window(u, v, radius, width, height) {
                // Core pixels only: a pixel joined in this pass does not carry others.
                if attachable[j] || (label[j] as usize) >= clusters {
                    continue;
                }
                let q = points[j];
                let d = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
                let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                if dd < best.0 {
                    let along = ray[0] * d[0] + ray[1] * d[1] + ray[2] * d[2];
                    if along * along <= cos2 * rr * dd {
                        best = (dd, label[j]);
                    }
                }
            }
            if best.1 != u32::MAX {
                joined.push((i as u32, best.1));
            }
        }
    }
    for &(i, k) in &joined {
        label[i as usize] = k;
    }
    joined
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pixel_between_two_clusters_joins_the_nearer_and_a_far_one_joins_none() {
        // A row at 1 m: cluster 0 at x = 0, 0.005; a mixed pixel at 0.008; cluster 1 at
        // 0.015, 0.02; and a pixel 5 cm off everything.
        let pts = [
            [0.0f32, 0.0, 1.0],
            [0.005, 0.0, 1.0],
            [0.008, 0.0, 1.0],
            [0.015, 0.0, 1.0],
            [0.02, 0.0, 1.0],
            [0.2, 0.0, 1.0],
        ];
        let attachable = [false, false, true, false, false, true];
        let mut label = [0, 0, u32::MAX, 1, 1, u32::MAX];
        let joined = attach_to_nearest(
            &pts,
            &attachable,
            &mut label,
            2,
            6,
            1,
            2,
            0.02,
            [0.0, 0.0, 0.0],
            15f64.to_radians(),
        );
        assert_eq!(joined, [(2, 0)]);
        assert_eq!(label, [0, 0, 0, 1, 1, u32::MAX]);
    }
}
