//! Pieces of one object put back together: a handle, a spout or a knob that came out as a small
//! cluster of its own joins the cluster it touches.
//!
//! The clustering parts two surfaces wherever the camera sees a step between them, and a cup's
//! handle or a teapot's spout stands in front of its body with such a step (and mixed pixels
//! between, which no link crosses). The rule that puts them back is a physical statement about
//! what a separate object on a table does not look like: a cluster that shows the camera less
//! than `max_area` (its pixels' area across the rays) joins the cluster it touches most (pixels
//! within `reach` in 3-D, within `radius` pixels in the image), when that one is larger. Every
//! object of the seed's set shows the camera more than that wherever it stands, unless another
//! hides nearly all of it; a handle or a spout shows less. This is issue 12's rule: keep small
//! appendages with the region they touch, split only where both sides are object-sized.
//!
//! Not done: joining a lid to the body it stands on (a cluster whose centroid projects inside a
//! neighbour's footprint). Measured on the clutter benchmark (BENCHMARKS.md), that rule merged
//! more pairs of objects than it joined lids: the seed's teapot lid stays with its body anyway.

use std::collections::HashMap;

use super::grid::{Frame, column_row, window};
use super::joins::ClusterJoins;

/// How [`join_appendages`] decides.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AppendageSettings {
    /// Largest visible area (m^2) of an appendage.
    pub max_area: f64,
    /// Largest 3-D distance (m) between touching pixels of two clusters.
    pub reach: f64,
    /// Half-width (pixels) of the window touching pixels are looked for in.
    pub radius: usize,
    /// Fewest pixels of a body an appendage may join (an object's, `min_cluster_size`): pieces
    /// join objects, never each other, so the rule cannot grow clusters the clustering did not.
    pub min_body: usize,
}

/// Joins the appendages among `clusters` (pixel indices of `frame`) to their bodies: every
/// cluster under `max_area`, or, given `pieces`, those of them it marks (the pieces that stand
/// on nothing, `floating.rs`). Returns the clusters, each sorted, in the order of their first
/// pixel, and how many were joined.
pub fn join_appendages(
    frame: &Frame<'_>,
    clusters: Vec<Vec<u32>>,
    s: &AppendageSettings,
    pieces: Option<&[bool]>,
) -> (Vec<Vec<u32>>, usize) {
    if clusters.len() < 2 || !frame.consistent() {
        return (clusters, 0);
    }
    let (points, width, height) = (frame.points, frame.width, frame.height);
    let n = points.len();
    let mut area: Vec<f64> = clusters.iter().map(|m| frame.area(m)).collect();
    let mut label = vec![u32::MAX; n];
    for (k, m) in clusters.iter().enumerate() {
        for &i in m {
            label[i as usize] = k as u32;
        }
    }
    let mut joined = ClusterJoins::new(&clusters);
    let reach2 = (s.reach * s.reach) as f32;
    // Smallest first, each into the larger cluster (as joined so far) it touches most.
    let mut order: Vec<usize> = (0..clusters.len())
        .filter(|&k| area[k] < s.max_area && pieces.is_none_or(|p| p.get(k) == Some(&true)))
        .collect();
    order.sort_by(|&a, &b| area[a].total_cmp(&area[b]).then(a.cmp(&b)));
    let mut joins = 0;
    let mut count: HashMap<usize, usize> = HashMap::new();
    for k in order {
        let me = joined.root(k);
        if area[me] >= s.max_area {
            continue;
        }
        count.clear();
        for &i in &clusters[k] {
            let i = i as usize;
            let p = points[i];
            let (u, v) = column_row(i, width);
            for (_, _, j) in window(u, v, s.radius, width, height) {
                let l = label[j];
                if l == u32::MAX {
                    continue;
                }
                let other = joined.root(l as usize);
                if other == me {
                    continue;
                }
                let q = points[j];
                let d = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2);
                if d < reach2 {
                    *count.entry(other).or_default() += 1;
                }
            }
        }
        let body = count
            .iter()
            .filter(|(l, _)| area[**l] > area[me] && joined.pixels(**l) >= s.min_body)
            .max_by_key(|(l, c)| (**c, usize::MAX - **l))
            .map(|(l, _)| *l);
        if let Some(body) = body {
            joined.join(body, me);
            area[body] += area[me];
            joins += 1;
        }
    }
    let mut out = joined.gather(clusters);
    out.sort_by_key(|m| m[0]);
    (out, joins)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> AppendageSettings {
        AppendageSettings {
            max_area: 0.001,
            reach: 0.015,
            radius: 2,
            min_body: 30,
        }
    }

    /// The test frames' camera: 1 m above, 5 mm pixels.
    fn at(pts: &[[f32; 3]]) -> Frame<'_> {
        Frame {
            points: pts,
            width: 30,
            height: 20,
            viewpoint: [0.0, 0.0, 1.0],
            pitch: 0.005,
        }
    }

    /// A 30 x 20 frame at 1 m, 5 mm pixels.
    fn frame() -> Vec<[f32; 3]> {
        (0..600)
            .map(|i| [(i % 30) as f32 * 0.005, (i / 30) as f32 * 0.005, 0.0])
            .collect()
    }

    fn columns(range: std::ops::Range<usize>) -> Vec<u32> {
        (0..600u32)
            .filter(|i| range.contains(&(*i as usize % 30)))
            .collect()
    }

    #[test]
    fn a_small_piece_joins_the_cluster_it_touches_and_large_ones_stay() {
        // Columns 0-13 and 18-29: 14 and 12 x 20 pixels of 25 mm^2 (70 and 60 cm^2); a
        // one-column strip (5 cm^2) at column 14, touching the first only (the second is three
        // columns off, beyond the window).
        let clusters = vec![columns(0..14), columns(14..15), columns(18..30)];
        let (out, joins) = join_appendages(&at(&frame()), clusters, &settings(), None);
        assert_eq!(joins, 1);
        let mut sizes: Vec<usize> = out.iter().map(Vec::len).collect();
        sizes.sort_unstable();
        assert_eq!(sizes, [240, 300], "the strip joined the first block");
    }

    #[test]
    fn given_pieces_only_those_marked_join() {
        // The strip (cluster 1) joins the first block only when it is marked; a mark list too
        // short to reach it does not mark it.
        let cases: [(&[bool], usize); 3] = [
            (&[false, false, false], 0),
            (&[false, true, false], 1),
            (&[false], 0),
        ];
        for (marks, want) in cases {
            let clusters = vec![columns(0..14), columns(14..15), columns(18..30)];
            let (out, joins) = join_appendages(&at(&frame()), clusters, &settings(), Some(marks));
            assert_eq!((out.len(), joins), (3 - want, want), "{marks:?}");
        }
        // A marked cluster over the area bound (three columns, 15 cm^2, against 10) is no
        // piece, though it touches a larger one.
        let clusters = vec![columns(0..14), columns(14..17), columns(19..30)];
        let (out, joins) = join_appendages(&at(&frame()), clusters, &settings(), Some(&[true; 3]));
        assert_eq!((out.len(), joins), (3, 0));
    }

    #[test]
    fn a_small_piece_alone_stays_alone() {
        let mut pts = frame();
        // The strip 5 cm above the rest: beyond reach.
        for i in columns(15..16) {
            pts[i as usize][2] = 0.05;
        }
        let clusters = vec![columns(0..14), columns(15..16)];
        let (out, joins) = join_appendages(&at(&pts), clusters, &settings(), None);
        assert_eq!((out.len(), joins), (2, 0));
    }
}
