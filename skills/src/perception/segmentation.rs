//! Objects on an organised frame: euclidean clusters on the pixel grid, cut where two objects
//! meet, with the pieces of one object put back.
//!
//! 1. The *core* pixels (above the table, valid, confident, not mixed) link to those within
//!    `links.radius` pixels and the tolerance, not along the viewing ray (`clusters.rs`). With a
//!    window wider than the eight neighbours, a link that skips pixels does not run past one
//!    that sees farther than both ends (the camera looking through a gap, the table between two
//!    objects; a pixel without a range is only a hole).
//! 2. Each cluster is cut at its narrowest neck while both sides are object-sized
//!    (`cuts.rs`), its links weighed by the surface test (`surfaces.rs`: no depth step, no
//!    concave crease between the two pixels' tangent planes).
//! 3. Pieces smaller than any object (a handle, a spout) join the cluster they touch
//!    (`appendages.rs`).
//! 4. Clusters of fewer than `min_size` or more than `max_size` pixels are dropped.
//!
//! Pixels left out of the core join the object they touch afterwards (`attach.rs`).

use super::appendages::{AppendageSettings, join_appendages};
use super::clusters::{GridLinks, grid_clusters};
use super::cuts::{CutSettings, split_clusters};
use super::grid::Frame;
use super::pitch::visible_area;
use super::surfaces::{NormalField, SurfaceTest};

/// Settings of [`segment`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentSettings {
    /// The euclidean links.
    pub links: GridLinks,
    /// A link that skips a pixel is refused when that pixel sees farther than both ends by
    /// this much (m).
    pub gap_depth: f64,
    /// Half-width (pixels) of the window a normal is estimated in.
    pub normal_radius: usize,
    /// Largest step (m) of a link off the other pixel's tangent plane.
    pub step: f64,
    /// Largest angle (rad) between the normals of a concave link.
    pub crease: f64,
    /// The cuts.
    pub cuts: CutSettings,
    /// Largest visible area (m^2) of a piece that joins the cluster it touches.
    pub appendage_area: f64,
    /// Largest 3-D distance (m) between the touching pixels of an appendage and its body.
    pub appendage_reach: f64,
    /// The camera's angular pitch (rad; `pitch::angular_pitch`).
    pub pitch: f64,
    /// Fewest pixels of an object.
    pub min_size: usize,
    /// Most pixels of an object.
    pub max_size: usize,
}

/// What [`segment`] found.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Segments {
    /// Pixel indices of each object, sorted.
    pub clusters: Vec<Vec<u32>>,
    /// Clusters cut in two.
    pub cuts: usize,
    /// Pieces joined to the cluster they touch.
    pub appendages: usize,
}

/// Segments the `core` pixels of an organised `width` x `height` frame (`points` in the robot
/// frame, NaN where there is no point; pixels outside the core keep their points, which the
/// gap test reads).
pub fn segment(
    points: &[[f32; 3]],
    core: &[bool],
    width: usize,
    height: usize,
    s: &SegmentSettings,
) -> Segments {
    let n = points.len();
    if width * height != n || core.len() != n {
        return Segments::default();
    }
    let o = s.links.viewpoint;
    // Only a window over one pixel wide has links that skip pixels (see below).
    let range: Vec<f32> = if s.links.radius >= 2 {
        points
            .iter()
            .map(|p| ((p[0] - o[0]).powi(2) + (p[1] - o[1]).powi(2) + (p[2] - o[2]).powi(2)).sqrt())
            .collect()
    } else {
        Vec::new()
    };
    // A link that skips pixels (a window over one pixel wide) does not run past one that sees
    // farther than both ends: every pixel on the line between them is looked at.
    let through_gap = |i: usize, j: usize| {
        let (ui, vi) = ((i % width) as isize, (i / width) as isize);
        let (du, dv) = ((j % width) as isize - ui, (j / width) as isize - vi);
        let steps = du.abs().max(dv.abs());
        if steps < 2 {
            return false;
        }
        let far = range[i].max(range[j]) + s.gap_depth as f32;
        (1..steps).any(|t| {
            let (a, b) = ((du * t).div_euclid(steps), (dv * t).div_euclid(steps));
            let m = (vi + b) as usize * width + (ui + a) as usize;
            range[m] > far
        })
    };
    let clusters = grid_clusters(
        points,
        core,
        width,
        height,
        &s.links,
        1,
        usize::MAX,
        |i, j| !through_gap(i, j),
    );
    // Normals only where a cut may be made: the clusters large enough to hold two objects.
    let pitch = s.pitch;
    let mut cuttable = vec![false; n];
    if s.cuts.max_neck > 0.0 {
        for m in &clusters {
            if visible_area(points, m, o, pitch) >= 2.0 * s.cuts.min_area {
                for &i in m {
                    cuttable[i as usize] = true;
                }
            }
        }
    }
    let link = s.links.test();
    let normal = NormalField::new(
        points,
        &cuttable,
        width,
        height,
        s.links.tolerance,
        o,
        s.normal_radius,
    );
    let test = SurfaceTest::new(o, s.step, s.crease);
    let frame = Frame {
        points,
        width,
        height,
        viewpoint: o,
        pitch,
    };
    let (clusters, cuts) = split_clusters(
        &frame,
        clusters,
        |i, j| link.link(points[i], points[j]),
        |i, j| test.accepts(points, |k| normal.at(k), i, j),
        |i| normal.at(i),
        &CutSettings {
            radius: s.links.radius,
            ..s.cuts
        },
    );
    let (mut clusters, appendages) = join_appendages(
        &frame,
        clusters,
        &AppendageSettings {
            max_area: s.appendage_area,
            reach: s.appendage_reach,
            radius: s.links.radius,
            min_body: s.min_size,
        },
        None,
    );
    clusters.retain(|m| (s.min_size..=s.max_size).contains(&m.len()));
    Segments {
        clusters,
        cuts,
        appendages,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> SegmentSettings {
        let viewpoint = [0.0, 0.0, 1.0];
        SegmentSettings {
            links: GridLinks {
                radius: 2,
                tolerance: 0.015,
                viewpoint,
                min_angle: 15f64.to_radians(),
            },
            gap_depth: 0.01,
            normal_radius: 1,
            step: 0.008,
            crease: 30f64.to_radians(),
            cuts: CutSettings {
                max_neck: 0.0,
                min_area: 0.0015,
                rejected_weight: 0.1,
                radius: 2,
                patch_size: 5,
                patch_spread: 0.01,
                patch_normal_weight: 0.0,
                concave_cos: 1.0,
                resting_share: 0.7,
                up: [0.0, 0.0, 1.0],
                settle_seams: false,
                cylinder_rms: 0.0,
            },
            appendage_area: 0.0,
            appendage_reach: 0.015,
            pitch: 0.005,
            min_size: 10,
            max_size: 10_000,
        }
    }

    /// Two 10 x 10 patches of a plane 1 m below the camera, 5 mm pixels, with column 10
    /// between them at depth `between` (NaN: no return).
    fn frame(between: f32) -> (Vec<[f32; 3]>, Vec<bool>) {
        let (w, h) = (21, 10);
        let mut pts = Vec::new();
        let mut core = Vec::new();
        for v in 0..h {
            for u in 0..w {
                let z = if u == 10 { between } else { 0.0 };
                pts.push([u as f32 * 0.005, v as f32 * 0.005, z]);
                core.push(u != 10);
            }
        }
        (pts, core)
    }

    #[test]
    fn a_link_skips_a_hole_but_not_a_view_through_a_gap() {
        let (pts, core) = frame(f32::NAN);
        let hole = segment(&pts, &core, 21, 10, &settings());
        assert_eq!(hole.clusters.len(), 1, "a pixel without a range is a hole");
        // The column sees the table 10 cm below (farther from the camera than both sides).
        let (pts, core) = frame(-0.1);
        let gap = segment(&pts, &core, 21, 10, &settings());
        assert_eq!(gap.clusters.len(), 2, "the camera looks through the gap");
        assert_eq!(gap.clusters.iter().map(Vec::len).sum::<usize>(), 200);
    }
}
