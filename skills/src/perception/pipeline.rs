//! The perception pipeline with the seed robot's parameters (docs/hardware.md, "Reference parameters
//! from the seed robot's software") where they hold: set aside invalid, jump-edge and
//! low-confidence pixels, move the points into the robot frame, find the table by RANSAC, filter
//! the ranges of what stands on it, set aside the mixed pixels among those (the ones that would
//! bridge two objects), segment (`segmentation.rs`), keep the clusters inside the table's
//! outline, join the clusters that are one surface cut apart by missing ranges or an occluder,
//! let the pixels set aside join the object they touch, give one Gaussian per cluster, and check
//! the answer (`checks.rs`).

use nalgebra::{Isometry3, Point3, Vector3};
use rosie_drivers::RangeFrame;
use rosie_drivers::frames::FrameId;
use serde::{Deserialize, Serialize};

use super::attach::attach_to_nearest;
use super::checks::{self, CheckInput, PerceptionWarning};
use super::clusters::{GridLinks, UNLABELLED, voxel_clusters};
use super::cuts::CutSettings;
use super::denoise::bilateral;
use super::error::PerceptionError;
use super::gaps::{GapSettings, bridge_gaps};
use super::gaussian::{ObjectGaussian, edge_flags};
use super::jump_edges::{drop_low_confidence, finite, mixed_pixels, valid_mask};
use super::outline::Outline;
use super::pitch::angular_pitch;
use super::plane::{self, PlaneFit, RansacSettings};
use super::quality::visible_fraction;
use super::segmentation::{SegmentSettings, segment};

/// Label of a pixel without a return, on a jump edge, under the confidence threshold, or a mixed
/// pixel above the table.
pub const LABEL_INVALID: u32 = u32::MAX;
/// Label of a pixel on the table plane.
pub const LABEL_TABLE: u32 = u32::MAX - 1;
/// Label of a valid pixel in no object (below the table, outside its outline, too small a
/// cluster).
pub const LABEL_NONE: u32 = u32::MAX - 2;

/// Half-width (pixels) of the window the local planes of [`PerceptionConfig::bridge_gaps`] are
/// fitted in: 7 x 7 pixels, 2-3 cm at table range, enough to fix a plane through the noise and
/// small enough to stay on one face of a box.
const BRIDGE_PLANE_WINDOW: usize = 3;

/// Perception settings.
///
/// Where our defaults differ from the seed's, the field says why. Nothing is downsampled: every
/// pixel of the 176 x 144 frame is used. The segmentation's values (from `denoise_radius` to
/// `appendage_reach`) were chosen over the clutter benchmark's 120 frames (spread, 1-4 cm
/// clutter of 6 and 12 objects, touching pairs; camera 0.8-1.5 m, noise, calibration error and
/// variation on), never on one frame: the sweep, its command and the alternatives' figures are
/// in BENCHMARKS.md ("Perception in clutter").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PerceptionConfig {
    /// Half-width (pixels) of the edge-preserving range filter applied to organised frames
    /// first (`denoise.rs`); 0 turns it off (for a camera that filters on board, as the
    /// SR4000's `AM_DENOISE_ANF` mode does).
    pub denoise_radius: usize,
    /// The filter's range scale (m): a neighbour this much nearer or farther weighs e^-1/2.
    pub denoise_range_sigma: f64,
    /// Jump-edge test: a neighbour pair whose difference is within this angle of the viewing
    /// ray is a depth discontinuity (docs/hardware.md: keep 10..170 degrees).
    pub jump_edge_min_angle_deg: f64,
    /// A pixel whose confidence is under this neither fits the plane nor links (0 turns it
    /// off; see `jump_edges::drop_low_confidence`); it may still join the object it touches
    /// (`attach.rs`). The camera's confidence falls as the expected spread of the pixel's range
    /// (its noise and the local variation of the range) grows; 0.2 is where that spread reaches
    /// 2 cm on the simulator's model of the map, `1 / (1 + spread² / (1 cm)²)`, the ±1 cm of
    /// the datasheet's accuracy
    /// (`perception_sim::the_confidence_threshold_keeps_object_surfaces_and_drops_mixed_pixels`
    /// measures it). On the real camera, check it against a frame.
    pub min_confidence: f64,
    /// Mixed-pixel test on the pixels above the table (organised frames): a pixel whose range
    /// lies between those of its two row (or column) neighbours while they are farther apart
    /// than `mixed_step`, and whose range does not go on at that slope beyond them, does not
    /// link (see `jump_edges::mixed_pixels` for why); it may still join the object it touches.
    pub drop_mixed_pixels: bool,
    /// The mixed-pixel test's step (m). 2 cm: at 1.5 cm the test also takes the noisy faces of
    /// far objects and splits them (BENCHMARKS.md).
    pub mixed_step: f64,
    /// Merge clusters that are one surface cut apart by pixels without a usable range (a
    /// saturated band across a face, a dropped join) or hidden behind something nearer (an
    /// occluder in front of the middle): organised frames only, see `gaps::bridge_gaps` for the
    /// test and what it can get wrong.
    pub bridge_gaps: bool,
    /// Fewest image rows and columns on which the two pieces must continue each other's local
    /// plane for [`PerceptionConfig::bridge_gaps`] to merge them (and more of them must agree
    /// than disagree). One line can be a coincidence of noise; three are a surface.
    pub bridge_min_lines: usize,
    /// RANSAC inlier distance (m). The seed used 0.03 m, 0.01-0.02 for a clean frame; 0.02 is
    /// 4 sigma of the SR4000's noise at table range.
    pub plane_threshold: f64,
    /// RANSAC three-point hypotheses drawn per frame (at least 1).
    pub ransac_iterations: usize,
    /// Points each RANSAC hypothesis is scored on (the winner is refined on all of them).
    pub ransac_score_sample: usize,
    /// Horizontal prior: the plane's normal may tilt this far from the robot's z axis.
    pub max_plane_tilt_deg: f64,
    /// Fewest inliers for a plane to count as the table.
    pub min_plane_inliers: usize,
    /// Seed of RANSAC's sampler: the same frame and seed always give the same plane.
    pub seed: u64,
    /// Points are objects from the plane's noise band ([`PerceptionConfig::noise_band`] times
    /// the fit's RMS) up, or from this height (m) if that is higher, so an object keeps its
    /// lowest visible points wherever the table's own noise allows: 1.2 cm on the simulator's
    /// frames (RMS about 4 mm), where a fixed cut was 1.5 cm (the seed kept 0.01-0.03 m).
    pub min_height: f64,
    /// The noise band above the plane, in RMS of the plane's inliers: 3, where a table pixel
    /// rises above it once in 700.
    pub noise_band: f64,
    /// ... up to this height (m).
    pub max_height: f64,
    /// Keep only clusters over the table's outline (the hull of the plane's inliers).
    pub table_outline: bool,
    /// Growth of the outline (m).
    pub outline_margin: f64,
    /// A cluster is an object on the table when at least this fraction of its points is over
    /// the outline.
    pub outline_min_fraction: f64,
    /// A cluster on the image border may instead come this close to the outline (m): the table
    /// in front of it can be out of view.
    pub outline_border_margin: f64,
    /// Clustering tolerance (m): two pixels within `grid_radius` of each other link when their
    /// points are nearer than this. The seed used 0.03 m with a radius search over unorganised
    /// points; on the pixel grid, with the range filter, neighbours on a surface are 4-12 mm
    /// apart (12 on a far top seen near grazing), and 1.5 cm keeps objects 1-2 cm apart from
    /// linking across the camera's two-pitch footprint, which 2 cm did not (BENCHMARKS.md).
    pub cluster_tolerance: f64,
    /// Neighbours on an organised frame link only when their difference is further than this
    /// from the viewing ray (see `clusters::GridLinks::min_angle`).
    pub link_min_angle_deg: f64,
    /// Half-width of the pixel window searched for neighbours (organised frames). 1, the eight
    /// neighbours: with the range filter, the pixels set aside (a third of a small object's at
    /// 1.3-1.5 m) no longer cut objects apart, and 2 (which bridges a set-aside pixel) merged
    /// more pairs 1-2 cm apart and cost twice the time (BENCHMARKS.md).
    pub grid_radius: usize,
    /// A link that skips a pixel is refused when that pixel sees farther than both its ends by
    /// more than this (m): the camera looks through a gap there, the table between two objects.
    pub gap_depth: f64,
    /// Half-width (pixels) of the window each pixel's normal is estimated in (organised
    /// frames; `surfaces.rs`).
    pub normal_radius: usize,
    /// Surface test (`surfaces.rs`): two neighbours are on one surface when each lies within
    /// this distance (m) of the other's tangent plane, along its viewing ray (twice that for a
    /// clearly convex pair, an edge of one object) ...
    pub surface_step: f64,
    /// ... and their normals do not turn toward each other (a concave crease, where two
    /// touching objects meet) by more than this angle (degrees).
    pub crease_deg: f64,
    /// A cluster is cut where its neck (the link weight across, over the square root of the
    /// smaller side's link count, about that side's width in pixels) is under this (`cuts.rs`).
    pub max_neck: f64,
    /// ... and both sides show the camera at least this area (m^2): 15 cm², the teapot's spout
    /// or handle seen side-on (7.5 x 2 cm), under what the seed's objects show wherever they
    /// stand, unless another hides most of one.
    pub min_object_area: f64,
    /// Weight of a link the surface test rejects, against 1 for one it accepts.
    pub rejected_link_weight: f64,
    /// Side (pixels) of the tiles the cut's surface patches are seeded in (`patches.rs`).
    pub patch_size: usize,
    /// Distance (m) over which a pixel's 3-D offset from a patch centre is weighed.
    pub patch_spread: f64,
    /// A cluster showing the camera less than this area (m^2) joins the cluster it touches
    /// (a handle, a spout; `appendages.rs`) ...
    pub appendage_area: f64,
    /// ... when it has a pixel within this distance (m) of that cluster's.
    pub appendage_reach: f64,
    /// Fewest points of an object (seed: 30).
    pub min_cluster_size: usize,
    /// Most points of an object; larger clusters are dropped (default: a whole frame, so none).
    pub max_cluster_size: usize,
    /// Occlusion flag: a pixel of something else within this many pixels ...
    pub occlusion_window: usize,
    /// ... nearer to the camera by more than this (m).
    pub occlusion_jump: f64,
}

impl Default for PerceptionConfig {
    fn default() -> Self {
        Self {
            denoise_radius: 2,
            denoise_range_sigma: 0.01,
            jump_edge_min_angle_deg: 10.0,
            min_confidence: 0.2,
            drop_mixed_pixels: true,
            mixed_step: 0.02,
            bridge_gaps: true,
            bridge_min_lines: 3,
            plane_threshold: 0.02,
            ransac_iterations: 200,
            ransac_score_sample: 1000,
            max_plane_tilt_deg: 15.0,
            min_plane_inliers: 500,
            seed: 1,
            min_height: 0.005,
            noise_band: 3.0,
            max_height: 0.6,
            table_outline: true,
            outline_margin: 0.02,
            outline_min_fraction: 0.1,
            outline_border_margin: 0.1,
            cluster_tolerance: 0.015,
            link_min_angle_deg: 15.0,
            grid_radius: 1,
            gap_depth: 0.01,
            normal_radius: 1,
            surface_step: 0.008,
            crease_deg: 30.0,
            max_neck: 0.5,
            min_object_area: 0.0015,
            rejected_link_weight: 0.1,
            patch_size: 7,
            patch_spread: 0.01,
            appendage_area: 0.001,
            appendage_reach: 0.015,
            min_cluster_size: 30,
            max_cluster_size: 176 * 144,
            occlusion_window: 3,
            occlusion_jump: 0.03,
        }
    }
}

impl PerceptionConfig {
    /// The first unusable setting.
    pub fn check(&self) -> Result<(), PerceptionError> {
        let bad = |field: &'static str, reason: &str| {
            Err(PerceptionError::BadConfig {
                field,
                reason: reason.to_string(),
            })
        };
        let pos = |v: f64| v.is_finite() && v > 0.0;
        let pixels = |v: usize, most: usize| (1..=most).contains(&v);
        if self.denoise_radius > 5 || !pos(self.denoise_range_sigma) {
            return bad(
                "denoise_radius",
                "must be 0..5 pixels, with a positive denoise_range_sigma",
            );
        }
        if !(0.0..90.0).contains(&self.jump_edge_min_angle_deg) {
            return bad("jump_edge_min_angle_deg", "must be in 0..90");
        }
        if !(0.0..1.0).contains(&self.min_confidence) {
            return bad("min_confidence", "must be in 0..1");
        }
        if !pos(self.mixed_step) {
            return bad("mixed_step", "must be positive");
        }
        if !pos(self.plane_threshold) {
            return bad("plane_threshold", "must be positive");
        }
        if self.ransac_iterations == 0 || self.ransac_score_sample < 3 {
            return bad(
                "ransac_iterations",
                "needs at least one iteration on 3 points",
            );
        }
        if !(0.0..90.0).contains(&self.max_plane_tilt_deg) {
            return bad("max_plane_tilt_deg", "must be in 0..90");
        }
        if !(self.min_height.is_finite() && self.max_height > self.min_height) {
            return bad("min_height", "must be finite and below max_height");
        }
        if !(self.noise_band.is_finite() && self.noise_band >= 0.0) {
            return bad("noise_band", "must be 0 or more");
        }
        if !pos(self.cluster_tolerance) {
            return bad("cluster_tolerance", "must be positive");
        }
        if !pixels(self.grid_radius, 10) {
            return bad("grid_radius", "must be 1..10 pixels");
        }
        if !pos(self.gap_depth) {
            return bad("gap_depth", "must be positive");
        }
        if !pixels(self.normal_radius, 5) {
            return bad("normal_radius", "must be 1..5 pixels");
        }
        if !pos(self.surface_step) {
            return bad("surface_step", "must be positive");
        }
        if !(0.0..=180.0).contains(&self.crease_deg) {
            return bad("crease_deg", "must be in 0..180");
        }
        if !(self.max_neck.is_finite() && self.max_neck >= 0.0) {
            return bad("max_neck", "must be 0 or more");
        }
        if !(self.min_object_area.is_finite() && self.min_object_area >= 0.0) {
            return bad("min_object_area", "must be 0 or more");
        }
        if !(0.0..=1.0).contains(&self.rejected_link_weight) {
            return bad("rejected_link_weight", "must be in 0..1");
        }
        if !pixels(self.patch_size, 20) || !pos(self.patch_spread) {
            return bad(
                "patch_size",
                "must be 1..20 pixels, with a positive patch_spread",
            );
        }
        if !(self.appendage_area.is_finite()
            && self.appendage_area >= 0.0
            && pos(self.appendage_reach))
        {
            return bad(
                "appendage_area",
                "must be 0 or more, with a positive appendage_reach",
            );
        }
        if self.min_cluster_size == 0 || self.max_cluster_size < self.min_cluster_size {
            return bad(
                "min_cluster_size",
                "must be at least 1 and at most max_cluster_size",
            );
        }
        if self.bridge_min_lines == 0 {
            return bad("bridge_min_lines", "must be at least 1");
        }
        if !(self.outline_margin.is_finite() && self.occlusion_jump.is_finite()) {
            return bad("outline_margin", "must be finite");
        }
        Ok(())
    }
}

/// A cloud to perceive: organised (`height > 1`, row-major pixels) or not (`height == 1`).
/// Points are in the camera frame (NaN where there is no return).
#[derive(Debug, Clone, Copy)]
pub struct CloudView<'a> {
    /// The points (m, camera frame), `width * height` of them, row by row.
    pub points: &'a [[f32; 3]],
    /// Per-point confidence (0..1), when the cloud has it.
    pub confidence: Option<&'a [f32]>,
    /// Points per row (columns of the image).
    pub width: usize,
    /// Rows of the image; 1 for an unorganised cloud.
    pub height: usize,
}

impl<'a> CloudView<'a> {
    /// A view of a camera frame: its points, confidence and dimensions.
    pub fn of_frame(frame: &'a RangeFrame) -> Self {
        Self {
            points: &frame.points,
            confidence: Some(&frame.confidence),
            width: frame.width,
            height: frame.height,
        }
    }

    /// Whether the cloud keeps its pixel grid (more than one row and column), which enables the
    /// jump-edge, mixed-pixel and grid-clustering steps.
    pub fn organised(&self) -> bool {
        self.height > 1 && self.width > 1
    }
}

/// What perception found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Perception {
    /// The table plane (robot base frame) and its fit quality.
    pub plane: PlaneFit,
    /// One Gaussian per object, in the robot base frame, in image order.
    pub objects: Vec<ObjectGaussian>,
    /// Per input point: the index of its object, or [`LABEL_TABLE`], [`LABEL_NONE`],
    /// [`LABEL_INVALID`].
    pub labels: Vec<u32>,
    /// Points kept after the validity, jump-edge and confidence tests (the points the plane is
    /// fitted to).
    pub valid_points: usize,
    /// Pixels above the table dropped as mixed pixels (labelled [`LABEL_INVALID`]).
    #[serde(default)]
    pub mixed_pixels: usize,
    /// Clusters merged into another as one surface seen in pieces
    /// ([`PerceptionConfig::bridge_gaps`]).
    #[serde(default)]
    pub bridged: usize,
    /// Pixels that could not link (on a jump edge, under the confidence threshold, mixed) and
    /// joined the object they touch.
    #[serde(default)]
    pub attached: usize,
    /// Clusters cut in two where two objects met (`cuts.rs`).
    #[serde(default)]
    pub cuts: usize,
    /// Small pieces joined to the object they touch (`appendages.rs`).
    #[serde(default)]
    pub appendages: usize,
    /// What in this result is probably wrong (a tilted table, an object the size of the table,
    /// nothing found, a tolerance under the point spacing), with its numbers; empty when
    /// nothing is. The result is given either way: see `checks.rs` for why.
    #[serde(default)]
    pub warnings: Vec<PerceptionWarning>,
}

/// Perceive one camera frame. `camera_in_robot_base` is the camera's optical frame in the robot base.
pub fn perceive(
    frame: &RangeFrame,
    camera_in_robot_base: &Isometry3<f64>,
    config: &PerceptionConfig,
) -> Result<Perception, PerceptionError> {
    perceive_cloud(CloudView::of_frame(frame), camera_in_robot_base, config)
}

/// Perceive a cloud (organised or not).
pub fn perceive_cloud(
    cloud: CloudView<'_>,
    camera_in_robot_base: &Isometry3<f64>,
    config: &PerceptionConfig,
) -> Result<Perception, PerceptionError> {
    config.check()?;
    let n = cloud.points.len();
    if cloud.width * cloud.height != n {
        return Err(PerceptionError::SizeMismatch {
            width: cloud.width,
            height: cloud.height,
            len: n,
        });
    }
    let pose_ok = camera_in_robot_base
        .translation
        .vector
        .iter()
        .all(|v| v.is_finite())
        && camera_in_robot_base
            .rotation
            .coords
            .iter()
            .all(|v| v.is_finite());
    if !pose_ok {
        return Err(PerceptionError::BadPose);
    }
    let organised = cloud.organised();
    let valid = if organised {
        let mut keep = valid_mask(
            cloud.points,
            cloud.width,
            cloud.height,
            config.jump_edge_min_angle_deg.to_radians(),
        );
        if let Some(c) = cloud.confidence {
            drop_low_confidence(&mut keep, c, config.min_confidence);
        }
        keep
    } else {
        cloud.points.iter().map(finite).collect()
    };

    // Into the robot frame: every point with a range (the ones the tests above dropped may
    // still join an object, `attach.rs`), the valid ones listed for the plane.
    let pose = camera_in_robot_base.cast::<f32>();
    let mut base = vec![[f32::NAN; 3]; n];
    let mut indices = Vec::with_capacity(n);
    for i in 0..n {
        let p = cloud.points[i];
        if finite(&p) {
            let q = pose * Point3::new(p[0], p[1], p[2]);
            base[i] = [q.x, q.y, q.z];
            if valid[i] {
                indices.push(i as u32);
            }
        }
    }

    let settings = RansacSettings {
        threshold: config.plane_threshold,
        iterations: config.ransac_iterations,
        score_sample: config.ransac_score_sample,
        max_tilt: config.max_plane_tilt_deg.to_radians(),
        min_inliers: config.min_plane_inliers,
        seed: config.seed,
    };
    let fit = plane::fit(&base, &indices, &settings).map_err(|best| PerceptionError::NoPlane {
        valid: indices.len(),
        best_inliers: best,
        needed: config.min_plane_inliers,
    })?;
    let pl = fit.plane;
    let (nx, ny, nz, d) = (
        pl.normal.x as f32,
        pl.normal.y as f32,
        pl.normal.z as f32,
        pl.offset as f32,
    );
    let thr = config.plane_threshold as f32;
    let mut labels = vec![LABEL_INVALID; n];
    let mut height = vec![f32::NAN; n];
    for i in 0..n {
        let p = base[i];
        height[i] = nx * p[0] + ny * p[1] + nz * p[2] + d;
    }
    for &i in &indices {
        labels[i as usize] = if height[i as usize].abs() < thr {
            LABEL_TABLE
        } else {
            LABEL_NONE
        };
    }

    // The table's outline.
    let outline = config.table_outline.then(|| {
        let v3 = |p: [f32; 3]| Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64);
        if organised {
            let mut ends = Vec::with_capacity(2 * cloud.height);
            for v in 0..cloud.height {
                let row = v * cloud.width..(v + 1) * cloud.width;
                let first = row.clone().find(|&i| labels[i] == LABEL_TABLE);
                let last = row.rev().find(|&i| labels[i] == LABEL_TABLE);
                ends.extend(first.map(|i| v3(base[i])));
                ends.extend(last.map(|i| v3(base[i])));
            }
            Outline::from_points(&pl, ends.into_iter())
        } else {
            Outline::from_points(
                &pl,
                indices
                    .iter()
                    .filter(|&&i| labels[i as usize] == LABEL_TABLE)
                    .map(|&i| v3(base[i as usize])),
            )
        }
    });

    // Objects from the plane's noise band up, or from `min_height` if that is higher.
    let hmin = config.min_height.max(config.noise_band * fit.rms) as f32;
    let hmax = config.max_height as f32;
    let viewpoint = {
        let t = camera_in_robot_base.translation.vector;
        [t.x as f32, t.y as f32, t.z as f32]
    };
    // The pixels standing above the table, filtered (`denoise.rs`): their points and heights
    // from here on are the filtered ones.
    let filtered;
    let camera_points = if organised && config.denoise_radius > 0 {
        let above: Vec<bool> = height
            .iter()
            .map(|h| *h > 0.5 * hmin && *h < hmax + config.plane_threshold as f32)
            .collect();
        filtered = bilateral(
            cloud.points,
            &above,
            cloud.width,
            cloud.height,
            config.denoise_radius,
            config.denoise_range_sigma,
        );
        for i in (0..n).filter(|&i| above[i]) {
            let p = filtered[i];
            let q = pose * Point3::new(p[0], p[1], p[2]);
            base[i] = [q.x, q.y, q.z];
            height[i] = nx * q.x + ny * q.y + nz * q.z + d;
        }
        &filtered[..]
    } else {
        cloud.points
    };
    let mut candidate = vec![false; n];
    for &i in &indices {
        let h = height[i as usize];
        candidate[i as usize] = h > hmin && h < hmax;
    }
    let mut mixed = 0;
    if organised && config.drop_mixed_pixels {
        let above = candidate.clone();
        mixed = mixed_pixels(
            camera_points,
            cloud.width,
            cloud.height,
            &mut candidate,
            config.mixed_step,
        );
        for i in 0..n {
            if above[i] && !candidate[i] {
                labels[i] = LABEL_INVALID;
            }
        }
    }

    // The camera's angular pitch, from the points (a file need not say what camera took it).
    let pitch = if organised {
        angular_pitch(cloud.points, cloud.width, cloud.height, [0.0; 3])
    } else {
        None
    };
    let (mut cuts, mut appendages) = (0, 0);
    let mut clusters = if organised {
        let seg = segment(
            &base,
            &candidate,
            cloud.width,
            cloud.height,
            &SegmentSettings {
                links: GridLinks {
                    radius: config.grid_radius,
                    tolerance: config.cluster_tolerance,
                    viewpoint,
                    min_angle: config.link_min_angle_deg.to_radians(),
                },
                gap_depth: config.gap_depth,
                normal_radius: config.normal_radius,
                step: config.surface_step,
                crease: config.crease_deg.to_radians(),
                cuts: CutSettings {
                    max_neck: config.max_neck,
                    min_area: config.min_object_area,
                    rejected_weight: config.rejected_link_weight,
                    patch_size: config.patch_size,
                    patch_spread: config.patch_spread,
                    pitch: 0.0,
                    viewpoint,
                },
                appendage_area: config.appendage_area,
                appendage_reach: config.appendage_reach,
                pitch: pitch.map_or(0.0, |p| p.0),
                min_size: config.min_cluster_size,
                max_size: config.max_cluster_size,
            },
        );
        cuts = seg.cuts;
        appendages = seg.appendages;
        seg.clusters
    } else {
        voxel_clusters(
            &base,
            &candidate,
            config.cluster_tolerance,
            config.min_cluster_size,
            config.max_cluster_size,
        )
    };
    // A cluster stands on the table when a good part of it is over the outline. The test is per
    // cluster, not per point: the table behind an object at the far edge or at the image border
    // is hidden by the object itself, so the visible outline cuts through such objects.
    if let Some(o) = &outline {
        let (w, h) = (cloud.width, cloud.height);
        clusters.retain(|members| {
            // Whether at least `needed` members lie over the outline grown by `margin`; stops
            // counting once they do.
            let over = |margin: f64, needed: usize| {
                members
                    .iter()
                    .filter(|&&i| {
                        let p = base[i as usize];
                        o.contains(&Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64), margin)
                    })
                    .take(needed)
                    .count()
                    >= needed
            };
            let needed = (config.outline_min_fraction * members.len() as f64).ceil() as usize;
            if needed == 0 || over(config.outline_margin, needed) {
                return true;
            }
            // Cut by the image border, the table in front of the object may be out of view:
            // then it is enough to reach the outline's neighbourhood.
            let on_border = organised
                && members.iter().any(|&i| {
                    let (u, v) = (i as usize % w, i as usize / w);
                    u == 0 || v == 0 || u + 1 == w || v + 1 == h
                });
            on_border && over(config.outline_border_margin, 1)
        });
    }
    let mut bridged = 0;
    if organised && config.bridge_gaps {
        let usable: Vec<bool> = labels.iter().map(|l| *l != LABEL_INVALID).collect();
        bridged = bridge_gaps(
            &base,
            &usable,
            cloud.width,
            cloud.height,
            &mut clusters,
            &GapSettings {
                tolerance: config.cluster_tolerance,
                viewpoint: {
                    let t = camera_in_robot_base.translation.vector;
                    [t.x as f32, t.y as f32, t.z as f32]
                },
                window: BRIDGE_PLANE_WINDOW,
                min_lines: config.bridge_min_lines,
                max_size: config.max_cluster_size,
            },
        );
    }
    for (k, members) in clusters.iter().enumerate() {
        for &i in members {
            labels[i as usize] = k as u32;
        }
    }
    debug_assert!(clusters.len() < UNLABELLED as usize - 3);
    let mut attached = 0;
    if organised {
        // The pixels above the table that could not be trusted to link: they join the object
        // they touch (`attach.rs`).
        let attachable: Vec<bool> = (0..n)
            .map(|i| !candidate[i] && height[i] > hmin && height[i] < hmax)
            .collect();
        let joined = attach_to_nearest(
            &base,
            &attachable,
            &mut labels,
            clusters.len(),
            cloud.width,
            cloud.height,
            config.grid_radius,
            config.cluster_tolerance,
            viewpoint,
            config.link_min_angle_deg.to_radians(),
        );
        attached = joined.len();
        for (i, k) in joined {
            clusters[k as usize].push(i);
        }
        for members in &mut clusters {
            members.sort_unstable();
        }
    }

    let range: Vec<f32> = if organised {
        cloud
            .points
            .iter()
            .zip(&valid)
            .map(|(p, ok)| {
                if *ok {
                    (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt()
                } else {
                    f32::NAN
                }
            })
            .collect()
    } else {
        Vec::new()
    };
    let mut objects = Vec::with_capacity(clusters.len());
    for (k, members) in clusters.iter().enumerate() {
        let Some(mut g) = ObjectGaussian::of_points(&base, members, FrameId::RobotBase) else {
            continue;
        };
        if organised {
            (g.touches_border, g.occluded) = edge_flags(
                members,
                k as u32,
                &labels,
                &range,
                cloud.width,
                cloud.height,
                config.occlusion_window,
                config.occlusion_jump,
            );
            g.visible_fraction = visible_fraction(members, cloud.width);
        }
        objects.push(g);
    }
    let warnings = checks::check(&CheckInput {
        cloud,
        valid: &valid,
        base: &base,
        pitch,
        labels: &labels,
        fit: &fit,
        outline: outline.as_ref(),
        objects: &objects,
        config,
    });
    Ok(Perception {
        plane: fit,
        objects,
        labels,
        valid_points: indices.len(),
        mixed_pixels: mixed,
        bridged,
        attached,
        cuts,
        appendages,
        warnings,
    })
}
