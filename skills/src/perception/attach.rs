//! Pixels that may not link two objects still belong to one: after the clusters are grown from
//! the pixels that can be trusted to link (the *core*: valid, confident, not mixed), every other
//! pixel with a range above the table joins the cluster of its nearest core neighbour, when that
//! neighbour is near enough to link to. It never joins two clusters: it has one nearest
//! neighbour.
//!
//! Why: the tests that keep a cluster from bridging two objects (the jump-edge pair test, the
//! camera's confidence, the mixed-pixel test; `jump_edges.rs`) take the pixels that *could* be a
//! bridge, and on a frame at 1.2-1.5 m that is a large share of a small object's pixels (its
//! outline, its grazing faces, its dark patches). Left
//! out, they pull the Gaussian's mean toward the object's well-lit middle and away from the
//! visible surface's centroid (issue 12), and a cluster holds under half of what the camera saw
//! of its object. Joined to the object they touch, they count for it without linking anything.

use super::clusters::GridLinks;
use super::grid::{column_row, window};

/// Assigns each `attachable` pixel (not a core pixel) of an organised `width` x `height` frame
/// to the cluster of its nearest labelled core pixel among those it would link to (`links`: the
/// clustering's window, tolerance and viewing-ray test, `clusters::GridLinks`). `label` holds
/// each core pixel's cluster (`< clusters`) and is updated in place; returns the pixels joined
/// with their clusters.
pub fn attach_to_nearest(
    points: &[[f32; 3]],
    attachable: &[bool],
    label: &mut [u32],
    clusters: usize,
    (width, height): (usize, usize),
    links: &GridLinks,
) -> Vec<(u32, u32)> {
    let n = points.len();
    if width.checked_mul(height) != Some(n) || attachable.len() != n || label.len() != n {
        return Vec::new();
    }
    let test = links.test();
    let mut joined = Vec::new();
    // The attachable pixels found by a scan of their flags alone (most pixels are not), each
    // one's window by `for_each` (the window's plain loops).
    for (i, _) in attachable.iter().enumerate().filter(|(_, a)| **a) {
        if (label[i] as usize) < clusters {
            continue;
        }
        let (u, v) = column_row(i, width);
        let p = points[i];
        let mut best: Option<(f32, u32)> = None;
        window(u, v, links.radius, width, height).for_each(|(_, _, j)| {
            // Core pixels only: a pixel joined in this pass does not carry others.
            if attachable[j] || (label[j] as usize) >= clusters {
                return;
            }
            if let Some(dd) = test.linked_distance2(p, points[j])
                && best.is_none_or(|(b, _)| dd < b)
            {
                best = Some((dd, label[j]));
            }
        });
        if let Some((_, k)) = best {
            joined.push((i as u32, k));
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
            (6, 1),
            &GridLinks {
                radius: 2,
                tolerance: 0.02,
                viewpoint: [0.0, 0.0, 0.0],
                min_angle: 15f64.to_radians(),
            },
        );
        assert_eq!(joined, [(2, 0)]);
        assert_eq!(label, [0, 0, 0, 1, 1, u32::MAX]);
    }
}
