//! Faces seen near grazing: the pixels of a face that turns away from the camera join the
//! cluster whose surface they continue.
//!
//! Why: at 1.2-1.45 m a box's side, or the top of a low box seen from the far end of the table,
//! meets the viewing rays at a few degrees. Its pixels then step 2-4 cm apart along the ray,
//! more than the clustering's link tolerance, so they link to nothing; and the mixed-pixel test
//! (`jump_edges.rs`) takes most of them, since on a dark face the noise (5-20 mm) breaks the
//! uniform slope it looks for. The attachment to the nearest core pixel (`attach.rs`) takes only
//! those within the link tolerance. Left out, a far box is a cluster of its top alone, holding
//! under half of what the camera saw of it (the benchmark's definition of found): 9 of the 31
//! objects the clutter benchmark did not find at 8973669 (`PERCEPTION_DEBUG=1`; BENCHMARKS.md).
//!
//! What tells a face from a step between two surfaces is that a face goes on: along an image
//! row or column its 3-D steps are alike (a plane cut by the fan of rays), while the mixed
//! pixels of a step lie between two surfaces that each go on at their own, small steps. So a
//! loose pixel `p` (in the height band, in no cluster, confident enough to be a surface) joins
//! cluster `k` through its neighbour `a` in `k` when the step `s = p - a` is at most
//! `max_step` and agrees with the step before it (`a - a2`, `a2` the next pixel on in `k`) or
//! the step after it (`b - p`, `b` the pixel on the other side, loose or in `k`): agreeing is
//! a difference under [`AGREE_ABSOLUTE`] + [`AGREE_RELATIVE`] of the step. The growth runs in
//! passes, each one pixel deep from the labels as they stood before it (so that two clusters
//! growing into one region meet half way, whatever the scan order), and a pixel two clusters
//! could take joins neither. It never links two clusters: a pixel joins one.
//!
//! The risk is a neighbour's pixels: where two objects stand within a few centimetres, the
//! loose pixels between them, and the far one's own grazing face, continue the near one's
//! surface as well as anything. So a pixel with a pixel of another cluster within `exclusion`
//! pixels, as the labels stand at the start of the pass (earlier passes' joins included), is
//! left alone. Measured on nine sets of 120 frames (BENCHMARKS.md): with an exclusion of 6
//! pixels the growth finds 21 objects more of some 7,090 than without it, with as many merged
//! pairs at 1 cm or more (28) and 7 touching pairs more split; with 4 pixels it finds 10 fewer
//! than with 6 and merges 5 pairs more; on the benchmark's frames alone no exclusion merges 9
//! pairs at 1 cm or more, not 1. The gain is on the six sets the benchmark's frames are one of:
//! the three held out find 2 objects fewer (2235 of 2370), within a set's noise.
//!
//! What it can get wrong: a loose pixel is any pixel in the height band outside the clusters,
//! so the pixels of a cluster dropped as too small or outside the table's outline (a sleeve
//! reaching in from the image border) are loose too, and a cluster takes up to `passes` of them
//! in a row wherever their steps go on from its own. The exclusion does not see such a dropped
//! cluster. Each joined pixel is counted in the result's `grazing`.

use super::grid::{column_row, set_flags};

/// Two steps agree when they differ by less than this (m) ...
pub const AGREE_ABSOLUTE: f32 = 0.005;
/// ... plus this share of the step. The difference of two steps carries the range noise of
/// three pixels, about 2.5 times one pixel's: some 1 cm on a dark face at 1.4 m after the range
/// filter, a third of a 3 cm step, while a mixed pixel's step and the flat surface after it
/// differ by the step itself. Development runs over the nine sets with 0.2 and 0.5 found within
/// 5 objects of 0.3.
pub const AGREE_RELATIVE: f32 = 0.3;

/// How far the faces are followed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GrazingSettings {
    /// Longest 3-D step (m) from a pixel of the face to the next; one that is not positive
    /// (or NaN) joins nothing.
    pub max_step: f32,
    /// Passes of the growth, each one pixel deep; 0 joins nothing, and more than 254 run as
    /// 254 (the passes are marked in a byte; the configuration allows 100).
    pub passes: usize,
    /// A pixel with a pixel of another cluster than the one it continues within this many
    /// pixels (the Chebyshev distance on the image) joins none.
    pub exclusion: usize,
}

/// Joins the `loose` pixels of an organised `width` x `height` frame (`points` in the robot
/// frame) to the clusters whose faces they continue (see the module docs). `label` holds each
/// clustered pixel's cluster (`< clusters`) and is updated in place; returns the pixels joined,
/// with their clusters, in the order they joined.
pub fn join_grazing_faces(
    points: &[[f32; 3]],
    loose: &[bool],
    label: &mut [u32],
    clusters: usize,
    (width, height): (usize, usize),
    s: &GrazingSettings,
) -> Vec<(u32, u32)> {
    let n = points.len();
    let mut joined = Vec::new();
    let sizes_agree = width.checked_mul(height) == Some(n) && loose.len() == n && label.len() == n;
    if !sizes_agree || s.max_step.is_nan() || s.max_step <= 0.0 {
        return joined;
    }
    let in_cluster = |l: u32| (l as usize) < clusters;
    let max2 = s.max_step * s.max_step;
    // Each pass asks the pixels whose answer may have changed: in the first, every loose
    // pixel; then those within two pixels along a row or column of a pixel the pass before
    // joined (the pixels `continued_cluster` reads). `asked` holds the pass a pixel was last
    // put on the list in, so it is listed once, or `NEAR_OTHER` once it is found near another
    // cluster than the one it continues, which no growth undoes (the cluster it continues is
    // within the window too: it is a neighbour): the exclusion is asked only of a pixel about
    // to join (most loose pixels are far from any face), and once.
    const NEAR_OTHER: u8 = u8::MAX;
    let mut asked = vec![0u8; n];
    let mut ask: Vec<usize> = set_flags(loose)
        .filter(|&p| !in_cluster(label[p]))
        .collect();
    let mut this_pass: Vec<(usize, u32)> = Vec::new();
    for pass in 1..=s.passes.min(usize::from(NEAR_OTHER - 1)) {
        this_pass.clear();
        for &p in &ask {
            let Some(k) =
                continued_cluster(points, loose, label, clusters, p, (width, height), max2)
            else {
                continue;
            };
            if no_other_cluster_near(label, clusters, k, p, (width, height), s.exclusion) {
                this_pass.push((p, k));
            } else {
                asked[p] = NEAR_OTHER;
            }
        }
        if this_pass.is_empty() {
            break;
        }
        // Written after the pass: every pixel of it read the labels as they stood before.
        for &(p, k) in &this_pass {
            label[p] = k;
            joined.push((p as u32, k));
        }
        ask.clear();
        let mark = pass as u8;
        for &(p, _) in &this_pass {
            let (u, v) = column_row(p, width);
            let near = [
                (u >= 1).then(|| p - 1),
                (u >= 2).then(|| p - 2),
                (u + 1 < width).then(|| p + 1),
                (u + 2 < width).then(|| p + 2),
                (v >= 1).then(|| p - width),
                (v >= 2).then(|| p - 2 * width),
                (v + 1 < height).then(|| p + width),
                (v + 2 < height).then(|| p + 2 * width),
            ];
            for q in near.into_iter().flatten() {
                if loose[q] && !in_cluster(label[q]) && asked[q] != mark && asked[q] != NEAR_OTHER {
                    asked[q] = mark;
                    ask.push(q);
                }
            }
        }
    }
    joined
}

/// Whether no pixel of a cluster other than `k` lies within `radius` pixels of pixel `p`. Per
/// row of the window, as one reduction over its slice without a branch per pixel (a loop the
/// compiler vectorises): this is asked of every pixel about to join, 13 x 13 labels each by
/// default.
fn no_other_cluster_near(
    label: &[u32],
    clusters: usize,
    k: u32,
    p: usize,
    (width, height): (usize, usize),
    radius: usize,
) -> bool {
    let (u, v) = column_row(p, width);
    let reach = radius.saturating_add(1);
    let (u0, u1) = (u.saturating_sub(radius), u.saturating_add(reach).min(width));
    let clusters = clusters.min(u32::MAX as usize) as u32;
    (v.saturating_sub(radius)..v.saturating_add(reach).min(height)).all(|row| {
        let slice = &label[row * width + u0..row * width + u1];
        !slice
            .iter()
            .fold(false, |other, &l| other | ((l < clusters) & (l != k)))
    })
}

/// The cluster whose face pixel `p` continues along its row or column, if exactly one does.
fn continued_cluster(
    points: &[[f32; 3]],
    loose: &[bool],
    label: &[u32],
    clusters: usize,
    p: usize,
    (width, height): (usize, usize),
    max2: f32,
) -> Option<u32> {
    let (u, v) = column_row(p, width);
    let sub = |a: [f32; 3], b: [f32; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let norm2 = |d: [f32; 3]| d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    let in_cluster = |l: u32| (l as usize) < clusters;
    // Per direction toward the neighbour `a`: its offset, and how many pixels lie that way and
    // the other way from `p`.
    let w = width as isize;
    let directions = [
        (-1, u, width - 1 - u),
        (1, width - 1 - u, u),
        (-w, v, height - 1 - v),
        (w, height - 1 - v, v),
    ];
    let at = |k: isize| (p as isize + k) as usize;
    let mut found: Option<u32> = None;
    for (d, toward, away) in directions {
        if toward == 0 {
            continue;
        }
        let a = at(d);
        let k = label[a];
        if !in_cluster(k) {
            continue;
        }
        let step = sub(points[p], points[a]);
        let len2 = norm2(step);
        // NaN (a neighbour without a return) is not a step.
        if len2.is_nan() || len2 > max2 {
            continue;
        }
        let tolerance = AGREE_ABSOLUTE + AGREE_RELATIVE * len2.sqrt();
        let agrees = |other: [f32; 3]| norm2(sub(other, step)) < tolerance * tolerance;
        let before = toward >= 2 && {
            let a2 = at(2 * d);
            label[a2] == k && agrees(sub(points[a], points[a2]))
        };
        let after = away >= 1 && {
            let b = at(-d);
            let open_or_own = (loose[b] && !in_cluster(label[b])) || label[b] == k;
            open_or_own && agrees(sub(points[b], points[p]))
        };
        if before || after {
            if found.is_some_and(|f| f != k) {
                return None;
            }
            found = Some(k);
        }
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    const NONE: u32 = u32::MAX;

    fn settings() -> GrazingSettings {
        GrazingSettings {
            max_step: 0.04,
            passes: 8,
            exclusion: 2,
        }
    }

    /// One image row: points along x at 6 mm, with depth (z) offsets per pixel.
    fn row(z: &[f32]) -> Vec<[f32; 3]> {
        z.iter()
            .enumerate()
            .map(|(i, &z)| [0.006 * i as f32, 0.0, z])
            .collect()
    }

    #[test]
    fn a_face_that_goes_on_joins_its_cluster_pixel_by_pixel() {
        // A flat top (cluster 0), then a face stepping 3 cm a pixel, noisy by a few mm.
        let pts = row(&[0.0, 0.0, 0.0, 0.03, 0.058, 0.091, 0.12, 0.152]);
        let loose = [false, false, false, true, true, true, true, true];
        let mut label = [0, 0, 0, NONE, NONE, NONE, NONE, NONE];
        let joined = join_grazing_faces(&pts, &loose, &mut label, 1, (8, 1), &settings());
        assert_eq!(label, [0; 8], "{joined:?}");
        // One pixel deep a pass: the first joins first (by the step after it, the corner
        // breaks the step before), the rest in order.
        let order: Vec<u32> = joined.iter().map(|j| j.0).collect();
        assert_eq!(order, [3, 4, 5, 6, 7]);
    }

    #[test]
    fn a_surface_behind_a_step_does_not_join() {
        // A flat front (cluster 0), a step of 3.5 cm, then a flat surface behind that is in no
        // cluster: the first step does not go on, and the flat steps do not continue it.
        let pts = row(&[0.0, 0.0, 0.0, 0.035, 0.035, 0.035, 0.035]);
        let loose = [false, false, false, true, true, true, true];
        let mut label = [0, 0, 0, NONE, NONE, NONE, NONE];
        let joined = join_grazing_faces(&pts, &loose, &mut label, 1, (7, 1), &settings());
        assert!(joined.is_empty(), "{joined:?}");
        // A step longer than the longest allowed does not join even where it goes on.
        let pts = row(&[0.0, 0.05, 0.1, 0.15]);
        let mut label = [0, NONE, NONE, NONE];
        let loose = [false, true, true, true];
        let joined = join_grazing_faces(&pts, &loose, &mut label, 1, (4, 1), &settings());
        assert!(joined.is_empty(), "{joined:?}");
    }

    #[test]
    fn pixels_near_two_clusters_join_neither() {
        // Two clusters facing each other across a ramp: every loose pixel is within 3 pixels
        // of both.
        let pts = row(&[0.0, 0.0, 0.03, 0.06, 0.09, 0.12, 0.12]);
        let loose = [false, false, true, true, true, false, false];
        let mut label = [0, 0, NONE, NONE, NONE, 1, 1];
        let s = GrazingSettings {
            exclusion: 3,
            ..settings()
        };
        let joined = join_grazing_faces(&pts, &loose, &mut label, 2, (7, 1), &s);
        assert!(joined.is_empty(), "{joined:?}");
        // With no exclusion each cluster takes the pixel next to it that it continues, and the
        // middle one, which both continue in the next pass, joins neither.
        let s = GrazingSettings {
            exclusion: 0,
            ..settings()
        };
        let joined = join_grazing_faces(&pts, &loose, &mut label, 2, (7, 1), &s);
        assert_eq!(joined, [(2, 0), (4, 1)]);
        assert_eq!(label, [0, 0, 0, NONE, 1, 1, 1]);
    }

    #[test]
    fn only_loose_pixels_join_and_no_passes_join_nothing() {
        let pts = row(&[0.0, 0.0, 0.03, 0.06]);
        let mut label = [0, 0, NONE, NONE];
        let loose = [false, false, false, true];
        let joined = join_grazing_faces(&pts, &loose, &mut label, 1, (4, 1), &settings());
        assert!(
            joined.is_empty(),
            "pixel 2 is not loose and carries nothing: {joined:?}"
        );
        let loose = [false, false, true, true];
        let s = GrazingSettings {
            passes: 0,
            ..settings()
        };
        assert!(join_grazing_faces(&pts, &loose, &mut label, 1, (4, 1), &s).is_empty());
        // A frame whose sizes do not agree joins nothing.
        assert!(join_grazing_faces(&pts, &loose, &mut label, 1, (3, 1), &settings()).is_empty());
    }

    #[test]
    fn pixels_joining_in_one_pass_side_by_side_join_once() {
        // Two rows of the first test's face: the two pixels next to the cluster join in the
        // same pass and are neighbours; the next pass must not ask either of them again.
        let pts: Vec<[f32; 3]> = (0..8)
            .map(|i| {
                let (u, v) = (i % 4, i / 4);
                [
                    0.006 * u as f32,
                    0.006 * v as f32,
                    [0.0, 0.0, 0.03, 0.06][u],
                ]
            })
            .collect();
        let loose = [false, false, true, true, false, false, true, true];
        let mut label = [0, 0, NONE, NONE, 0, 0, NONE, NONE];
        let mut joined = join_grazing_faces(&pts, &loose, &mut label, 1, (4, 2), &settings());
        assert_eq!(label, [0; 8]);
        joined.sort_unstable();
        assert_eq!(joined, [(2, 0), (3, 0), (6, 0), (7, 0)]);
    }

    #[test]
    fn a_pixel_next_to_the_border_has_no_step_before_its_neighbour() {
        // Pixel 1's neighbour in the cluster is pixel 0, with nothing before it: only the step
        // after pixel 1 can agree, and it does.
        let pts = row(&[0.0, 0.03, 0.06]);
        let loose = [false, true, true];
        let mut label = [0, NONE, NONE];
        join_grazing_faces(&pts, &loose, &mut label, 1, (3, 1), &settings());
        assert_eq!(label, [0, 0, 0]);
    }

    #[test]
    fn a_step_continues_only_its_own_cluster_and_its_own_face() {
        let s = GrazingSettings {
            exclusion: 0,
            ..settings()
        };
        // The step before pixel 2 runs from cluster 1 into cluster 0: it is no face of cluster
        // 0, and the step after pixel 2 (flat) does not agree either.
        let pts = row(&[0.0, 0.03, 0.06, 0.06]);
        let loose = [false, false, true, true];
        let mut label = [1, 0, NONE, NONE];
        assert!(join_grazing_faces(&pts, &loose, &mut label, 2, (4, 1), &s).is_empty());
        // The step after pixel 2 agrees, but ends on a pixel of another cluster: no face of
        // cluster 0 goes on through it.
        let pts = row(&[0.0, 0.0, 0.03, 0.06]);
        let loose = [false, false, true, false];
        let mut label = [0, 0, NONE, 1];
        assert!(join_grazing_faces(&pts, &loose, &mut label, 2, (4, 1), &s).is_empty());
        // ... nor on a pixel that is neither loose nor clustered (set aside for good).
        let mut label = [0, 0, NONE, NONE];
        assert!(join_grazing_faces(&pts, &loose, &mut label, 1, (4, 1), &s).is_empty());
    }

    #[test]
    fn another_cluster_in_the_window_rows_above_or_below_excludes_a_pixel() {
        // The first test's face on row 1 of a 3-row image, and a pixel of cluster 1 on row 0 or
        // row 2: diagonally next to the first loose pixel (8), which it then excludes with an
        // exclusion of 1, or three columns off, which it does not.
        let face = [0.0, 0.0, 0.0, 0.03, 0.058];
        let pts: Vec<[f32; 3]> = (0..15)
            .map(|i| {
                let (u, v) = (i % 5, i / 5);
                [0.006 * u as f32, 0.006 * v as f32, face[u] + 0.5 * v as f32]
            })
            .collect();
        let mut loose = [false; 15];
        loose[8] = true;
        loose[9] = true;
        let s = GrazingSettings {
            exclusion: 1,
            ..settings()
        };
        for (other, excluded) in [
            (0, false),
            (2, true),
            (4, true),
            (10, false),
            (12, true),
            (14, true),
        ] {
            let mut label = [NONE; 15];
            label[5..8].fill(0);
            label[other] = 1;
            let joined = join_grazing_faces(&pts, &loose, &mut label, 2, (5, 3), &s);
            assert_eq!(
                joined.iter().any(|j| j.0 == 8),
                !excluded,
                "cluster 1 at {other}: {joined:?}"
            );
        }
    }

    #[test]
    fn a_neighbour_without_a_return_is_not_a_step() {
        let pts = [
            [0.0, 0.0, 0.0],
            [0.006, 0.0, 0.0],
            [f32::NAN; 3],
            [0.018, 0.0, 0.09],
        ];
        let loose = [false, false, true, true];
        let mut label = [0, 0, NONE, NONE];
        assert!(join_grazing_faces(&pts, &loose, &mut label, 1, (4, 1), &settings()).is_empty());
        // Nor does a step limit that is not positive join anything.
        let pts = row(&[0.0, 0.0, 0.03, 0.06]);
        for max_step in [0.0, -0.04, f32::NAN] {
            let s = GrazingSettings {
                max_step,
                ..settings()
            };
            let mut label = [0, 0, NONE, NONE];
            assert!(join_grazing_faces(&pts, &loose, &mut label, 1, (4, 1), &s).is_empty());
        }
    }

    #[test]
    fn a_column_is_followed_like_a_row() {
        // The first test's face down a column of a 1-pixel-wide image.
        let pts: Vec<[f32; 3]> = row(&[0.0, 0.0, 0.0, 0.03, 0.058, 0.091])
            .into_iter()
            .map(|p| [0.0, p[0], p[2]])
            .collect();
        let loose = [false, false, false, true, true, true];
        let mut label = [0, 0, 0, NONE, NONE, NONE];
        join_grazing_faces(&pts, &loose, &mut label, 1, (1, 6), &settings());
        assert_eq!(label, [0; 6]);
    }
}
