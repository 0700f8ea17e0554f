//! Pieces with bare table under them: a cluster whose every point stands clear of the table,
//! while the camera sees the table itself under its centroid, stands on nothing. It is part of
//! something it touches: a teapot's spout or handle, seen in front of the body with a depth step
//! all round it.
//!
//! Why: the appendage rule (`appendages.rs`) joins pieces by their size alone, under 10 cm^2,
//! because a separate object of the seed's set shows the camera more than that. A teapot's spout
//! seen from under a metre shows 10-15 cm^2 (87 pixels, 11.5 cm^2, in the frame looked into),
//! and the spout or the handle came out as a Gaussian of its own in 5 of the clutter
//! benchmark's 234 frames of the objects that must be one. Size cannot tell the two apart;
//! support can. An object stands on the table (or on another object), so under its middle
//! lies its own base, hidden from the camera by the object itself, or whatever it stands on.
//! Where the camera sees bare table at the foot of a piece's centroid, nothing there holds the
//! piece up.
//!
//! The test is in 3-D, at the foot of the piece's centroid, not along the image's columns
//! below its lowest pixels. A cup whose walls were set aside as mixed pixels has a cluster
//! whose lowest pixels are its rim, 2.5-4.5 cm above the table, with the table showing just
//! below the rim in the image: a test along the columns calls it floating (a first version
//! did). Under the cup's centroid, though, lies its own base, which the cup hides from the
//! camera. A piece found floating joins the cluster it touches most, as an appendage does
//! (`appendages.rs`), across the band of set-aside pixels a depth step leaves
//! (`PerceptionConfig::floating_radius`).
//!
//! Measured over nine sets of the clutter benchmark (2022 frames of the cups, the teapot and
//! the paper towel; BENCHMARKS.md, "Perception in clutter"), the rule leaves 82 frames with one
//! of them in pieces, not 96, and finds as many objects, merges as many pairs and splits as
//! many touching pairs. It does not always join the right body. In 12-object clutter seed 1025
//! the teapot's spout comes within 4 mm of a can beside it, nearer than its own body (19 mm,
//! across the step), and it joins the can: the can is then merged, and the set of 1000 finds one
//! object fewer. The set of 3000 finds one more.

use super::grid::window;
use super::pipeline::LABEL_TABLE;

/// How [`floating`] decides.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FloatingSettings {
    /// Every point of the piece stands at least this high (m) above the table.
    pub clearance: f32,
    /// A table point within this distance (m) of the foot of the piece's centroid is the table
    /// under it.
    pub foot_radius: f32,
    /// Half-width (pixels) of the image window, around the piece's pixel nearest its centroid,
    /// the table under it is looked for in.
    pub search: usize,
}

/// Per cluster of `clusters` (pixel indices of a `width` x `height` frame of robot-frame
/// `points`, whose heights above the table are `heights` and whose table pixels `labels` marks
/// [`LABEL_TABLE`]; `up` the table's unit normal), whether it floats: all its points stand at
/// or above `clearance`, and the camera sees table at the foot of its centroid. Only the clusters
/// `asked` says are looked at.
#[allow(clippy::too_many_arguments)]
pub fn floating(
    clusters: &[Vec<u32>],
    asked: impl Fn(usize) -> bool,
    points: &[[f32; 3]],
    heights: &[f32],
    labels: &[u32],
    (width, height): (usize, usize),
    up: [f32; 3],
    s: &FloatingSettings,
) -> Vec<bool> {
    let n = points.len();
    if width.checked_mul(height) != Some(n) || heights.len() != n || labels.len() != n {
        return vec![false; clusters.len()];
    }
    let d2 = |a: [f32; 3], b: [f32; 3]| {
        (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)
    };
    clusters
        .iter()
        .enumerate()
        .map(|(k, members)| {
            if !asked(k) || members.is_empty() || members.iter().any(|&i| i as usize >= n) {
                return false;
            }
            // A height that is NaN or under the clearance: the piece reaches down to the table.
            if members.iter().any(|&i| {
                let h = heights[i as usize];
                h.is_nan() || h < s.clearance
            }) {
                return false;
            }
            let mut sum = [0.0f64; 4];
            for &i in members {
                let (p, h) = (points[i as usize], heights[i as usize]);
                for (a, v) in sum.iter_mut().zip([p[0], p[1], p[2], h]) {
                    *a += v as f64;
                }
            }
            let m = members.len() as f64;
            let c = [
                (sum[0] / m) as f32,
                (sum[1] / m) as f32,
                (sum[2] / m) as f32,
            ];
            let h = (sum[3] / m) as f32;
            let foot = [c[0] - h * up[0], c[1] - h * up[1], c[2] - h * up[2]];
            // The piece's pixel nearest its centroid: the table under it lies near it in the image.
            let Some(&centre) = members
                .iter()
                .min_by(|&&a, &&b| d2(points[a as usize], c).total_cmp(&d2(points[b as usize], c)))
            else {
                return false;
            };
            let centre = centre as usize;
            let r2 = s.foot_radius * s.foot_radius;
            window(centre % width, centre / width, s.search, width, height)
                .any(|(_, _, j)| labels[j] == LABEL_TABLE && d2(points[j], foot) < r2)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::perception::pipeline::{LABEL_INVALID, LABEL_NONE};

    const W: usize = 30;
    const H: usize = 30;
    const UP: [f32; 3] = [0.0, 0.0, 1.0];

    fn settings() -> FloatingSettings {
        FloatingSettings {
            clearance: 0.02,
            foot_radius: 0.006,
            search: 15,
        }
    }

    /// A 30 x 30 frame of table (z = 0, 5 mm pixels, every pixel labelled table) with a 5 x 5
    /// piece at columns and rows 10..15 standing `lift` above it, its points 8 rows further on
    /// than its pixels: the table under its centroid is what pixel (12, 20) sees.
    struct Scene {
        points: Vec<[f32; 3]>,
        heights: Vec<f32>,
        labels: Vec<u32>,
        clusters: Vec<Vec<u32>>,
    }

    impl Scene {
        fn new(lift: f32) -> Self {
            let mut points: Vec<[f32; 3]> = (0..W * H)
                .map(|i| [(i % W) as f32 * 0.005, (i / W) as f32 * 0.005, 0.0])
                .collect();
            let mut labels = vec![LABEL_TABLE; W * H];
            let mut piece = Vec::new();
            for v in 10..15 {
                for u in 10..15 {
                    let i = v * W + u;
                    points[i] = [u as f32 * 0.005, (v + 8) as f32 * 0.005, lift];
                    labels[i] = 0;
                    piece.push(i as u32);
                }
            }
            let heights = points.iter().map(|p| p[2]).collect();
            Self {
                points,
                heights,
                labels,
                clusters: vec![piece],
            }
        }

        fn floats(&self, s: &FloatingSettings) -> Vec<bool> {
            let (p, h, l) = (&self.points, &self.heights, &self.labels);
            floating(&self.clusters, |_| true, p, h, l, (W, H), UP, s)
        }
    }

    #[test]
    fn a_piece_over_bare_table_floats() {
        assert_eq!(Scene::new(0.05).floats(&settings()), [true]);
    }

    #[test]
    fn a_piece_whose_foot_is_hidden_stands() {
        // The table under it is not seen: those pixels see something else (the piece's own
        // body, or an object in front).
        let mut scene = Scene::new(0.05);
        for v in 16..25 {
            for u in 0..W {
                scene.labels[v * W + u] = LABEL_NONE;
            }
        }
        assert_eq!(scene.floats(&settings()), [false]);
    }

    #[test]
    fn a_piece_reaching_down_to_the_table_stands() {
        let mut scene = Scene::new(0.05);
        scene.heights[12 * W + 12] = 0.01;
        assert_eq!(scene.floats(&settings()), [false]);
        // A NaN height is no evidence of standing clear (it also makes the foot NaN).
        scene.heights[12 * W + 12] = f32::NAN;
        assert_eq!(scene.floats(&settings()), [false]);
        assert_eq!(Scene::new(0.015).floats(&settings()), [false]);
    }

    #[test]
    fn the_table_must_lie_under_the_centroid_within_the_search() {
        // The foot is seen 8 rows from the piece's centre pixel (and, within the 6 mm radius,
        // by the pixel 7 rows away): a window of 5 does not reach it.
        let near = FloatingSettings {
            search: 5,
            ..settings()
        };
        assert_eq!(Scene::new(0.05).floats(&near), [false]);
    }

    #[test]
    fn a_piece_at_the_clearance_floats() {
        assert_eq!(Scene::new(settings().clearance).floats(&settings()), [true]);
    }

    #[test]
    fn set_aside_pixels_are_not_table() {
        let mut scene = Scene::new(0.05);
        for (l, p) in scene.labels.iter_mut().zip(&scene.points) {
            if *l == LABEL_TABLE && p[1] > 0.09 {
                *l = LABEL_INVALID;
            }
        }
        assert_eq!(scene.floats(&settings()), [false]);
    }

    #[test]
    fn the_foot_is_along_the_tables_normal() {
        // The table tilted about the x axis, every point its height along the tilted normal.
        // Taken straight down the frame's z instead, the foot of the piece (5 cm up) lands 7.5
        // mm along the table from where it is, 2.5 mm from the nearest table point.
        let (s, c) = (0.15f32, (1.0f32 - 0.15 * 0.15).sqrt());
        let up = [0.0, -s, c];
        let mut scene = Scene::new(0.05);
        for (p, &h) in scene.points.iter_mut().zip(&scene.heights) {
            let y = p[1];
            *p = [p[0], y * c - h * s, y * s + h * c];
        }
        let tight = FloatingSettings {
            foot_radius: 0.002,
            ..settings()
        };
        let (p, h, l) = (&scene.points, &scene.heights, &scene.labels);
        let got = floating(&scene.clusters, |_| true, p, h, l, (W, H), up, &tight);
        assert_eq!(got, [true]);
        let got = floating(&scene.clusters, |_| true, p, h, l, (W, H), UP, &tight);
        assert_eq!(got, [false]);
    }

    #[test]
    fn the_search_starts_at_the_pixel_nearest_the_centroid() {
        // Only pixel (12, 20) sees the foot within 4 mm: 8 rows from the centre pixel (12, 12),
        // inside a window of 9, and 10 rows from the piece's first pixel (10, 10), outside it.
        let tight = FloatingSettings {
            search: 9,
            foot_radius: 0.004,
            ..settings()
        };
        assert_eq!(Scene::new(0.05).floats(&tight), [true]);
    }

    #[test]
    fn each_piece_is_judged_on_its_own() {
        // A second piece, standing on the table at the frame's far corner, beside the floating one.
        let mut scene = Scene::new(0.05);
        let standing: Vec<u32> = (25..28)
            .flat_map(|v| (25..28).map(move |u| (v * W + u) as u32))
            .collect();
        for &i in &standing {
            scene.heights[i as usize] = 0.03;
            scene.labels[i as usize] = 1;
        }
        scene.heights[26 * W + 26] = 0.0;
        scene.clusters.push(standing);
        assert_eq!(scene.floats(&settings()), [true, false]);
    }

    #[test]
    fn only_asked_pieces_and_consistent_frames_are_looked_at() {
        let Scene {
            points: p,
            heights: h,
            labels: l,
            clusters: c,
        } = Scene::new(0.05);
        let s = settings();
        assert_eq!(floating(&c, |_| false, &p, &h, &l, (W, H), UP, &s), [false]);
        assert_eq!(
            floating(&c, |_| true, &p, &h, &l, (W, H - 1), UP, &s),
            [false]
        );
        assert_eq!(
            floating(&c, |_| true, &p, &h[1..], &l, (W, H), UP, &s),
            [false]
        );
        let outside = vec![vec![(W * H) as u32]];
        assert_eq!(
            floating(&outside, |_| true, &p, &h, &l, (W, H), UP, &s),
            [false]
        );
        assert_eq!(
            floating(&[vec![]], |_| true, &p, &h, &l, (W, H), UP, &s),
            [false]
        );
    }
}
