//! The perception pipeline with the seed robot's parameters (docs/hardware.md, "Reference parameters
//! from the seed robot's software") where they hold: set aside invalid, jump-edge and
//! low-confidence pixels, move the points into the robot frame, find the table by RANSAC, filter
//! the ranges of what stands on it, set aside the mixed pixels among those (the ones that would
//! bridge two objects), segment (`segmentation.rs`), keep the clusters inside the table's
//! outline, join the clusters that are one surface cut apart by missing ranges or an occluder,
//! and the pieces standing on nothing to the object they touch (`floating.rs`),
//! let the pixels set aside join the object they touch and those of a face seen near grazing the
//! cluster whose face they continue (`grazing.rs`), give one Gaussian per cluster, and check the
//! answer (`checks.rs`).

use nalgebra::{Isometry3, IsometryMatrix3, Point3, Vector3};
use rosie_drivers::RangeFrame;
use rosie_drivers::frames::FrameId;
use serde::{Deserialize, Serialize};

use super::appendages::{AppendageSettings, join_appendages};
use super::attach::attach_to_nearest;
use super::checks::{self, CheckInput, PerceptionWarning};
use super::clusters::{GridLinks, UNLABELLED, voxel_clusters};
use super::config::PerceptionConfig;
use super::cuts::CutSettings;
use super::denoise::bilateral;
use super::error::PerceptionError;
use super::extent::ViewExtent;
use super::floating::{FloatingSettings, floating};
use super::gaps::{GapSettings, bridge_gaps};
use super::gaussian::{ObjectGaussian, edge_flags};
use super::grazing::{GrazingSettings, join_grazing_faces};
use super::grid::Frame;
use super::jump_edges::{self, drop_low_confidence, finite, mixed_pixels, ranges, valid_mask};
use super::outline::Outline;
use super::patches::normal_weight;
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
    /// Pixels of faces seen near grazing that joined the cluster whose face they continue
    /// (`grazing.rs`).
    #[serde(default)]
    pub grazing: usize,
    /// Clusters cut in two where two objects met (`cuts.rs`).
    #[serde(default)]
    pub cuts: usize,
    /// Small pieces joined to the object they touch (`appendages.rs`).
    #[serde(default)]
    pub appendages: usize,
    /// Pieces standing on nothing, with bare table under them, joined to the object they touch
    /// (`floating.rs`).
    #[serde(default)]
    pub floating: usize,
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
    if cloud.width.checked_mul(cloud.height) != Some(n) {
        return Err(PerceptionError::SizeMismatch {
            width: cloud.width,
            height: cloud.height,
            len: n,
        });
    }
    if let Some(c) = cloud.confidence
        && c.len() != n
    {
        return Err(PerceptionError::ConfidenceMismatch {
            points: n,
            confidences: c.len(),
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
    // Per pixel, worked out once: whether it has a return (the jump-edge test and the move into
    // the robot frame ask) and its range from the camera (the filter, the mixed pixels and the
    // occlusion flags ask).
    let has_return: Vec<bool> = cloud.points.iter().map(finite).collect();
    let mut range = if organised {
        ranges(cloud.points)
    } else {
        Vec::new()
    };
    let valid = if organised {
        let mut keep = valid_mask(
            cloud.points,
            &has_return,
            cloud.width,
            cloud.height,
            config.jump_edge_min_angle_deg.to_radians(),
        );
        if let Some(c) = cloud.confidence {
            drop_low_confidence(&mut keep, c, config.min_confidence);
        }
        keep
    } else {
        has_return.clone()
    };

    // Into the robot frame: every point with a range (the ones the tests above dropped may
    // still join an object, `attach.rs`), the valid ones listed for the plane. By the pose's
    // rotation matrix (nalgebra's `IsometryMatrix3`): a matrix times a point is 15 operations,
    // the unit quaternion's rotation about twice that, and this is done to every pixel.
    let pose = IsometryMatrix3::from_parts(
        camera_in_robot_base.translation,
        camera_in_robot_base.rotation.to_rotation_matrix(),
    )
    .cast::<f32>();
    let to_base = |p: &[f32; 3]| {
        let q = pose * Point3::new(p[0], p[1], p[2]);
        [q.x, q.y, q.z]
    };
    let mut base: Vec<[f32; 3]> = cloud
        .points
        .iter()
        .zip(&has_return)
        .map(|(p, &ok)| if ok { to_base(p) } else { [f32::NAN; 3] })
        .collect();
    // Every index written, the count moved on only past a valid one: no branch per pixel on
    // which pixels are valid (a pattern the branch predictor cannot learn).
    let mut indices = vec![0u32; n];
    let mut valid_count = 0;
    for (i, &ok) in valid.iter().enumerate() {
        indices[valid_count] = i as u32;
        valid_count += usize::from(ok);
    }
    indices.truncate(valid_count);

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
    let plane_height = |p: &[f32; 3]| nx * p[0] + ny * p[1] + nz * p[2] + d;
    let mut height: Vec<f32> = base.iter().map(plane_height).collect();
    let mut labels: Vec<u32> = valid
        .iter()
        .zip(&height)
        .map(|(&ok, h)| {
            // Both selects worked out, without a branch: a loop the compiler vectorises.
            let on_table = if h.abs() < thr {
                LABEL_TABLE
            } else {
                LABEL_NONE
            };
            if ok { on_table } else { LABEL_INVALID }
        })
        .collect();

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
    let (filtered, filtered_range);
    let (camera_points, camera_range) = if organised && config.denoise_radius > 0 {
        let band_top = hmax + config.plane_threshold as f32;
        let above: Vec<bool> = height
            .iter()
            .map(|h| (*h > 0.5 * hmin) & (*h < band_top))
            .collect();
        filtered = bilateral(
            cloud.points,
            &range,
            &above,
            cloud.width,
            cloud.height,
            config.denoise_radius,
            config.denoise_range_sigma,
        );
        let mut moved = range.clone();
        for i in (0..n).filter(|&i| above[i]) {
            let p = &filtered[i];
            // The height from the point in hand, not read back from `base`: a load of the
            // 12-byte point just stored there waits for the store (no forwarding across its
            // two parts), a stall `perf annotate` of `perceive_timing` on clutter-6-s1000 put
            // at 3 % of the frame (043b0b4; a development A/B gained about 1 %).
            let q = to_base(p);
            base[i] = q;
            height[i] = plane_height(&q);
            moved[i] = jump_edges::range(p);
        }
        filtered_range = moved;
        (&filtered[..], &filtered_range[..])
    } else {
        (cloud.points, &range[..])
    };
    let in_band = |h: f32| (h > hmin) & (h < hmax);
    let mut candidate: Vec<bool> = valid
        .iter()
        .zip(&height)
        .map(|(&ok, &h)| ok & in_band(h))
        .collect();
    let mut mixed = 0;
    if organised && config.drop_mixed_pixels {
        mixed = mixed_pixels(
            camera_points,
            camera_range,
            cloud.width,
            cloud.height,
            &mut candidate,
            config.mixed_step,
        );
    }
    // From the final candidates: the mixed pixels (valid and in the band, no longer candidates)
    // are labelled invalid, and what the gap bridging may trust (`usable`), what may join an
    // object (`attachable`) and the ranges of the occlusion flags (valid pixels only) are set.
    // One pass each, without a branch: loops the compiler vectorises.
    let attachable: Vec<bool> = candidate
        .iter()
        .zip(&height)
        .map(|(&cand, &h)| !cand & in_band(h))
        .collect();
    for (label, (&ok, &attach)) in labels.iter_mut().zip(valid.iter().zip(&attachable)) {
        *label = if ok & attach { LABEL_INVALID } else { *label };
    }
    let usable: Vec<bool> = labels.iter().map(|&l| l != LABEL_INVALID).collect();
    if organised {
        for (r, &ok) in range.iter_mut().zip(&valid) {
            *r = if ok { *r } else { f32::NAN };
        }
    }

    // The camera's angular pitch, from the points (a file need not say what camera took it).
    let pitch = if organised {
        angular_pitch(cloud.points, cloud.width, cloud.height, [0.0; 3])
    } else {
        None
    };
    let links = GridLinks {
        radius: config.grid_radius,
        tolerance: config.cluster_tolerance,
        viewpoint,
        min_angle: config.link_min_angle_deg.to_radians(),
    };
    let (mut cuts, mut appendages) = (0, 0);
    let mut clusters = if organised {
        let seg = segment(
            &base,
            &candidate,
            cloud.width,
            cloud.height,
            &SegmentSettings {
                links,
                gap_depth: config.gap_depth,
                normal_radius: config.normal_radius,
                step: config.surface_step,
                crease: config.crease_deg.to_radians(),
                cuts: CutSettings {
                    max_neck: config.max_neck,
                    min_area: config.min_object_area,
                    rejected_weight: config.rejected_link_weight,
                    radius: config.grid_radius,
                    patch_size: config.patch_size,
                    patch_spread: config.patch_spread,
                    patch_normal_weight: normal_weight(config.patch_normal_deg),
                    concave_cos: config.patch_crease_deg.to_radians().cos(),
                    resting_share: config.resting_share,
                    up: [pl.normal.x, pl.normal.y, pl.normal.z],
                    settle_seams: config.settle_seams,
                    cylinder_rms: config.cylinder_rms,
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
    let mut floating_joins = 0;
    if organised && config.floating_area > 0.0 && clusters.len() > 1 {
        let frame = Frame {
            points: &base,
            width: cloud.width,
            height: cloud.height,
            viewpoint,
            pitch: pitch.map_or(0.0, |p| p.0),
        };
        let pieces = floating(
            &clusters,
            |k| frame.area(&clusters[k]) < config.floating_area,
            &base,
            &height,
            &labels,
            (cloud.width, cloud.height),
            [nx, ny, nz],
            &FloatingSettings {
                clearance: config.floating_clearance as f32,
                foot_radius: config.floating_foot as f32,
                search: config.floating_search,
            },
        );
        if pieces.iter().any(|&p| p) {
            let joined;
            (clusters, joined) = join_appendages(
                &frame,
                clusters,
                &AppendageSettings {
                    max_area: config.floating_area,
                    reach: config.floating_reach,
                    radius: config.floating_radius,
                    min_body: config.min_cluster_size,
                },
                Some(&pieces),
            );
            floating_joins = joined;
        }
    }
    for (k, members) in clusters.iter().enumerate() {
        for &i in members {
            labels[i as usize] = k as u32;
        }
    }
    debug_assert!(clusters.len() < UNLABELLED as usize - 3);
    let (mut attached, mut grazing) = (0, 0);
    if organised {
        // The pixels above the table that could not be trusted to link: they join the object
        // they touch (`attach.rs`).
        let joined = attach_to_nearest(
            &base,
            &attachable,
            &mut labels,
            clusters.len(),
            (cloud.width, cloud.height),
            &links,
        );
        attached = joined.len();
        for (i, k) in joined {
            clusters[k as usize].push(i);
        }
        // The pixels of faces seen near grazing, which link to nothing and lie too far from
        // a core pixel to attach: they join the cluster whose face they continue
        // (`grazing.rs`).
        if config.grazing_passes > 0 {
            let k = clusters.len();
            // In the band (which a pixel without a return is not), in no cluster, not the
            // table, and confident enough: one pass each, without a branch.
            let k32 = k as u32;
            let mut loose: Vec<bool> = labels
                .iter()
                .zip(candidate.iter().zip(&attachable))
                .map(|(&l, (&c, &a))| (c | a) & (l >= k32) & (l != LABEL_TABLE))
                .collect();
            if let Some(confidence) = cloud.confidence {
                drop_low_confidence(&mut loose, confidence, config.grazing_min_confidence);
            }
            let joined = join_grazing_faces(
                &base,
                &loose,
                &mut labels,
                k,
                (cloud.width, cloud.height),
                &GrazingSettings {
                    max_step: config.grazing_max_step as f32,
                    passes: config.grazing_passes,
                    exclusion: config.grazing_exclusion,
                },
            );
            grazing = joined.len();
            for (i, k) in joined {
                clusters[k as usize].push(i);
            }
        }
        // Each cluster's members in image order. The labels hold every member's cluster, so
        // one scan of them gives that order, at a fraction of the sorts' cost, when the
        // clusters are disjoint: when as many pixels are labelled as there are members (a
        // pixel in two clusters would be labelled once). Otherwise they are sorted.
        let k = clusters.len();
        let labelled = labels.iter().filter(|&&l| (l as usize) < k).count();
        if labelled == clusters.iter().map(Vec::len).sum::<usize>() {
            clusters.iter_mut().for_each(Vec::clear);
            for (i, &l) in labels.iter().enumerate() {
                if let Some(members) = clusters.get_mut(l as usize) {
                    members.push(i as u32);
                }
            }
        } else {
            for members in &mut clusters {
                members.sort_unstable();
            }
        }
    }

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
        g.extent = ViewExtent::of_points(&base, members, &camera_in_robot_base.translation.vector);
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
        min_height: f64::from(hmin),
    });
    Ok(Perception {
        plane: fit,
        objects,
        labels,
        valid_points: indices.len(),
        mixed_pixels: mixed,
        bridged,
        attached,
        grazing,
        cuts,
        appendages,
        floating: floating_joins,
        warnings,
    })
}
