//! Clusters cut apart by pixels without a usable range: one surface seen in two pieces becomes
//! one cluster again.
//!
//! Euclidean clustering on the pixel grid links neighbours within the tolerance, so it cuts an
//! object wherever a band of pixels has no range it can trust, even when the surface plainly
//! goes on across the band. On the SR4000 that happens three ways: the near, bright face of a
//! carton saturates (the pixels return no range at all, a band across the face); an object in
//! front hides the middle of one behind it (the two sides are two clusters); and where one part
//! of an object stands in front of another (a teapot's spout or handle against its body) the
//! pixels straddling the join are mixed, low in confidence and dropped. Each piece then becomes
//! its own Gaussian, and the grasp planner sees two objects where there is one.
//!
//! The test ([`bridge_gaps`]) asks what the camera would have to see for the pieces to be one
//! surface, along every image row and column: a pixel of one cluster and a pixel of another
//! facing each other across a run of pixels that are either *without a usable range* (no
//! return, saturated, on a jump edge, under the confidence threshold, dropped as mixed) or
//! *nearer to the camera than both ends* by more than the tolerance (an occluder, which hides
//! whatever is behind it). Any pixel in the run with a usable range that is *not* nearer (the
//! table, the background, an object behind) is the camera looking through the gap: the surface
//! does not go on there, and that row says nothing. Across such a run, each end is compared
//! with the plane fitted to the other cluster's own pixels around the other end (7 x 7
//! pixels), along the end's own viewing ray. The run joins the two when
//! - both ends lie on the other's plane within the link tolerance: one face goes on across the
//!   run (a saturated band across the front of a carton, or a face behind an occluder); or
//! - nothing nearer is in the run and neither end lies in front of the other's plane by more
//!   than the tolerance: the two planes then cross between the two rays, in front of both
//!   ends, which is an edge of one convex object hidden in the band (the carton's top and
//!   front, the saturated band covering the edge between them).
//!
//! An end in front of the other's plane is a depth step, a nearer surface before a farther one,
//! and never joins: that is how two objects look, one before the other. Two clusters merge when
//! at least `min_lines` rows or columns join them and more join than do not.
//!
//! Why this and not a larger clustering window or tolerance: those link across the gap between
//! two objects too, where the camera sees the table through it. The gap test keeps the one thing
//! that separates two objects 3 cm apart, a view of something farther between them, and lets
//! through only what the camera cannot see: a run of missing ranges, or a nearer object. Why the
//! local planes and not the ends' distance: a saturated band is 10-25 pixels (4-10 cm) wide, far
//! beyond any tolerance, but a face continues on its plane. Why only convex edges: the concave
//! crossing (both ends in front of the other's plane) is also what the top of a short box makes
//! with the face of a tall one behind it, two objects; letting it join merged such pairs on the
//! simulator's spread scenes. Why no edge behind an occluder: any two faces of two objects
//! cross somewhere behind a wide enough occluder; letting them join merged pairs 3-17 cm apart
//! on the cluttered scenes. Why not the faces alone (coplanar pieces only): the saturated
//! cartons of the simulator's scenes lost the edge between their top and their front, and
//! nothing joined.
//!
//! What it can get wrong: two objects whose facing surfaces lie on one plane (or meet at a
//! convex edge) with nothing but missing ranges or a nearer object between them, as two cartons
//! side by side with their fronts aligned behind a cup that hides the gap. Those merge. What it
//! does not join: a curved face across a long band (it leaves its local plane, the safe way to
//! fail), and the pieces of an object whose edge an occluder hides. The figures it was checked on
//! are at `PerceptionConfig::bridge_gaps`.

use nalgebra::Vector3;

use super::grid::column_row;
use super::joins::ClusterJoins;
use super::local_plane::Plane;

/// How [`bridge_gaps`] decides.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GapSettings {
    /// Link tolerance (m): the largest distance of an end from the other side's plane, and the
    /// margin by which an occluder must be nearer than both ends.
    pub tolerance: f64,
    /// The camera's optical centre, in the points' frame.
    pub viewpoint: [f32; 3],
    /// Half-width of the pixel window the local planes are fitted in.
    pub window: usize,
    /// Fewest agreeing rows and columns for two clusters to merge.
    pub min_lines: usize,
    /// Largest merged cluster.
    pub max_size: usize,
}

/// Merge the `clusters` (pixel indices into an organised `width` x `height` frame, robot frame
/// `points`, NaN where there is no point) that are one surface cut apart by pixels without a
/// usable range or hidden behind something nearer (see the module docs). `usable[i]` says
/// whether pixel `i`'s point may be trusted (it passed the validity, confidence and mixed-pixel
/// tests). Merged clusters keep the position of their first member in `clusters`, sorted.
/// Returns how many merges were made.
pub fn bridge_gaps(
    points: &[[f32; 3]],
    usable: &[bool],
    width: usize,
    height: usize,
    clusters: &mut Vec<Vec<u32>>,
    settings: &GapSettings,
) -> usize {
    let n = width * height;
    if clusters.len() < 2 || points.len() != n || usable.len() != n {
        return 0;
    }
    let mut label = vec![u32::MAX; n];
    // Each row's and each column's first and last cluster pixel (column, row), from the
    // members: a find along every line of the frame reads far more pixels than there are
    // members.
    let mut row_ends = vec![(usize::MAX, 0); height];
    let mut column_ends = vec![(usize::MAX, 0); width];
    for (k, members) in clusters.iter().enumerate() {
        for &i in members {
            label[i as usize] = k as u32;
            let (u, v) = column_row(i as usize, width);
            let (row, column) = (&mut row_ends[v], &mut column_ends[u]);
            *row = (row.0.min(u), row.1.max(u));
            *column = (column.0.min(v), column.1.max(v));
        }
    }
    let o = Vector3::new(
        settings.viewpoint[0] as f64,
        settings.viewpoint[1] as f64,
        settings.viewpoint[2] as f64,
    );
    let at = |i: usize| {
        let p = points[i];
        Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64)
    };
    let tol = settings.tolerance;
    // Each line (row, then column: its first pixel, the step to the next, its span) is scanned
    // from its first cluster pixel to its last: before the first nothing is open, and after the
    // last nothing opens, so nothing there can vote.
    let lines: Vec<(usize, usize, std::ops::RangeInclusive<usize>)> = row_ends
        .iter()
        .enumerate()
        .map(|(v, &ends)| (v * width, 1usize, ends))
        .chain(
            column_ends
                .iter()
                .enumerate()
                .map(|(u, &ends)| (u, width, ends)),
        )
        .filter(|(_, _, (first, _))| *first != usize::MAX)
        .map(|(start, step, (first, last))| (start, step, first..=last))
        .collect();
    // The range of every pixel scanned, worked out once: the scan asks for an open end's range
    // at every pixel it passes. (Most pixels are on a row's span and a column's: one still
    // without a range is one the rows left, or one without a point, whose range is NaN again.)
    let mut ranges = vec![f64::NAN; n];
    for (start, step, span) in &lines {
        for s in span.clone() {
            let i = start + s * step;
            if ranges[i].is_nan() {
                ranges[i] = (at(i) - o).norm();
            }
        }
    }
    let range = |i: usize| ranges[i];

    // Evidence per pair of clusters (smaller index first): rows/columns agreeing, disagreeing.
    let mut votes: std::collections::HashMap<(u32, u32), (usize, usize)> = Default::default();
    let mut planes: std::collections::HashMap<usize, Option<Plane>> = Default::default();
    let mut plane_at = |i: usize| -> Option<Plane> {
        *planes
            .entry(i)
            .or_insert_with(|| local_plane(points, &label, width, height, i, settings.window))
    };
    for (start, step, span) in lines {
        // The cluster pixels still open on this line: each is the last pixel of a run of its
        // cluster, followed only by pixels without a usable range or nearer than it by more
        // than the tolerance. With each, its position on the line, the range of the farthest
        // usable pixel since it, and how many usable (so nearer) pixels lie since it.
        let mut open: Vec<(usize, usize, f64, usize, f64)> = Vec::new();
        for s in span {
            let i = start + s * step;
            let k = label[i];
            if !usable[i] {
                // An unusable pixel with a range beyond an end still shows the camera looking
                // through: a mixed pixel in the gap between two objects mixes in the table
                // behind them.
                let r = range(i);
                if r.is_finite() {
                    for (_, _, _, _, beyond) in &mut open {
                        *beyond = beyond.max(r);
                    }
                }
                continue;
            }
            let r = range(i);
            if k != u32::MAX && (s == 0 || label[i - step] != k) {
                // The first pixel of a run of cluster k: it faces every open end of another
                // cluster across the run between them (not a neighbour: those the clustering
                // already refused to link).
                for &(a, sa, farthest, nearer, beyond) in &open {
                    let ka = label[a];
                    if ka == k
                        || sa + 1 == s
                        || farthest >= range(a).min(r) - tol
                        || beyond > range(a).max(r) + tol
                    {
                        continue;
                    }
                    if let (Some(pa), Some(pb)) = (plane_at(a), plane_at(i)) {
                        let (xa, xb) = (at(a), at(i));
                        let (da, db) = ((xa - o) / range(a), (xb - o) / r);
                        // How far the end itself lies beyond the other side's plane, along its
                        // own ray.
                        let (fa, fb) = match (pb.range(&o, &da), pa.range(&o, &db)) {
                            (Some(rb_at_a), Some(ra_at_b)) => (range(a) - rb_at_a, r - ra_at_b),
                            _ => continue,
                        };
                        let agree = joins(fa, fb, tol, nearer > 0);
                        let e = votes.entry((ka.min(k), ka.max(k))).or_default();
                        if agree {
                            e.0 += 1;
                        } else {
                            e.1 += 1;
                        }
                    }
                }
            }
            // Pixel i is part of the run after every other open end: it keeps an end open only
            // when it is nearer than that end (an occluder). (Most pixels find no end open.)
            // By hand rather than `retain_mut`: most pixels of a run find the one end of their
            // own run open, and the call's setup cost more than the work.
            let mut kept = 0;
            for j in 0..open.len() {
                let (a, sa, farthest, nearer, beyond) = open[j];
                if label[a] == k {
                    continue;
                }
                let range_a = range(a);
                open[kept] = (a, sa, farthest.max(r), nearer + 1, beyond);
                kept += usize::from(r < range_a - tol);
            }
            open.truncate(kept);
            if k != u32::MAX {
                open.push((i, s, f64::NEG_INFINITY, 0, f64::NEG_INFINITY));
            }
        }
    }

    // Union the agreeing pairs, strongest evidence first, within the size limit.
    let mut pairs: Vec<((u32, u32), (usize, usize))> = votes
        .into_iter()
        .filter(|(_, (yes, no))| *yes >= settings.min_lines && yes > no)
        .collect();
    pairs.sort_by(|a, b| b.1.0.cmp(&a.1.0).then(a.0.cmp(&b.0)));
    let mut joins = ClusterJoins::new(clusters);
    let mut merges = 0;
    for ((a, b), _) in pairs {
        let (ra, rb) = (joins.root(a as usize), joins.root(b as usize));
        if ra == rb || joins.pixels(ra) + joins.pixels(rb) > settings.max_size {
            continue;
        }
        joins.join(ra.min(rb), ra.max(rb));
        merges += 1;
    }
    if merges == 0 {
        return 0;
    }
    *clusters = joins.gather(std::mem::take(clusters));
    merges
}

/// Whether two ends, `fa` and `fb` (m) beyond the other side's local plane along their own
/// rays, are one surface across the run: both on the other's plane within `tol` (one face
/// continues), or, where nothing nearer hides the run (`occluded` false), neither in front of
/// the other's plane by more than `tol` (the two planes cross between the rays in front of
/// both ends: two faces of one convex object meeting at an edge inside a band of missing
/// ranges, as the top and the front of a carton; `tol` is the noise margin of an end that lies
/// on the other's plane). An end in front of the other's plane is a depth step, a nearer
/// surface before a farther one: the top of a short box before the face of a tall one makes a
/// concave crossing, both ends in front, and is two objects as often as one. Behind an
/// occluder only a face that continues counts: the edge would be hidden, and any two faces
/// cross somewhere behind a wide enough occluder.
fn joins(fa: f64, fb: f64, tol: f64, occluded: bool) -> bool {
    (fa.abs() < tol && fb.abs() < tol) || (!occluded && fa > -tol && fb > -tol)
}

/// The plane of the pixels of pixel `i`'s cluster within `window` pixels of it; `None` when
/// they are too few or lie on a line (a one-pixel strip fixes no plane).
fn local_plane(
    points: &[[f32; 3]],
    label: &[u32],
    width: usize,
    height: usize,
    i: usize,
    window: usize,
) -> Option<Plane> {
    let k = label[i];
    let (u, v) = (i % width, i / width);
    let (u0, u1) = (u.saturating_sub(window), (u + window).min(width - 1));
    let (v0, v1) = (v.saturating_sub(window), (v + window).min(height - 1));
    let mut pts = Vec::with_capacity((2 * window + 1).pow(2));
    for vv in v0..=v1 {
        for uu in u0..=u1 {
            let j = vv * width + uu;
            if label[j] == k {
                let p = points[j];
                pts.push(Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64));
            }
        }
    }
    Plane::fit(&pts)
}

#[cfg(test)]
mod tests {
    use super::*;

    const W: usize = 40;
    const H: usize = 20;

    /// A 40 x 20 frame seen from the origin (5 mm pitch at 1 m): the surface `depth(x)` (z at
    /// image x), with columns 17..23 a band that `band` describes (`None`: no usable range;
    /// `Some(z)`: a usable pixel at that depth, in no cluster). The two sides are the two
    /// clusters.
    fn frame(
        depth: impl Fn(f32) -> f32,
        band: Option<f32>,
    ) -> (Vec<[f32; 3]>, Vec<bool>, Vec<Vec<u32>>) {
        let mut points = vec![[f32::NAN; 3]; W * H];
        let mut usable = vec![true; W * H];
        let mut sides = vec![Vec::new(), Vec::new()];
        for v in 0..H {
            for u in 0..W {
                let i = v * W + u;
                let (x, y) = ((u as f32 - 20.0) * 0.005, (v as f32 - 10.0) * 0.005);
                let in_band = (17..23).contains(&u);
                let z = if in_band { band } else { Some(depth(x)) };
                match z {
                    Some(z) => points[i] = [x * z, y * z, z],
                    None => usable[i] = false,
                }
                if !in_band {
                    sides[(u >= 23) as usize].push(i as u32);
                }
            }
        }
        (points, usable, sides)
    }

    fn settings() -> GapSettings {
        GapSettings {
            tolerance: 0.02,
            viewpoint: [0.0; 3],
            window: 3,
            min_lines: 3,
            max_size: W * H,
        }
    }

    fn bridged(depth: impl Fn(f32) -> f32, band: Option<f32>) -> usize {
        let (points, usable, mut clusters) = frame(depth, band);
        let merges = bridge_gaps(&points, &usable, W, H, &mut clusters, &settings());
        assert_eq!(clusters.len(), 2 - merges);
        merges
    }

    #[test]
    fn a_face_cut_by_a_band_without_ranges_is_one_cluster() {
        // A frontal face at 1 m with a saturated band 6 pixels (3 cm) wide across it.
        assert_eq!(bridged(|_| 1.0, None), 1);
        // And a slanted one (45 degrees).
        assert_eq!(bridged(|x| 1.0 + x, None), 1);
    }

    #[test]
    fn two_faces_with_the_table_seen_between_them_stay_apart() {
        // The same face, but the camera sees something farther through the band.
        assert_eq!(bridged(|_| 1.0, Some(1.1)), 0);
    }

    #[test]
    fn a_depth_step_behind_a_band_stays_apart() {
        // The right side 8 cm behind the left: the left end is in front of the right's plane.
        assert_eq!(bridged(|x| if x < 0.0 { 1.0 } else { 1.08 }, None), 0);
    }

    #[test]
    fn a_convex_edge_in_the_band_joins_and_a_concave_one_does_not() {
        // Two faces at 45 degrees meeting in the band: an edge turned to the camera (the top
        // and the front of a box) is one object; one turned away (the top of a short box
        // before the face of a tall one) may be two.
        assert_eq!(bridged(|x| 1.0 + x.abs(), None), 1);
        assert_eq!(bridged(|x| 1.0 - x.abs(), None), 0);
    }

    #[test]
    fn behind_an_occluder_only_a_continued_face_joins() {
        // Something 10 cm nearer hides the band: a face that goes on behind it is one object,
        // an edge hidden behind it is not taken on trust.
        assert_eq!(bridged(|_| 1.0, Some(0.9)), 1);
        assert_eq!(bridged(|x| 1.0 + x.abs(), Some(0.85)), 0);
    }
}
