//! Results that say when they cannot be right: after the pipeline has answered, a few checks of
//! the answer against what a table scene can look like, each a [`PerceptionWarning`] that says
//! where and what, with its numbers.
//!
//! Why warnings and not errors: each of these results can still be what the scene holds (a tray
//! is flat and wide, a table can be empty), so the answer is given and the doubt goes with it;
//! the caller decides. Why here and not in the stages: a wrong camera pose or a setting below
//! the camera's resolution does not make any one stage fail, it makes every stage succeed on the
//! wrong input (the table found as an object, every object cut into pieces too small to keep),
//! and only the whole answer shows it.
//!
//! The checks:
//! - the table plane tilts more than [`MAX_TABLE_TILT_DEG`] from the robot's z axis: the camera
//!   pose is probably wrong;
//! - an object covers more of the plane than the table's outline allows
//!   ([`MAX_OUTLINE_SHARE`], [`MIN_OVERSIZED_FOOTPRINT_M2`]), or is flat and wide like the table
//!   itself ([`FLAT_MAX_THICKNESS_SD`], [`FLAT_MIN_WIDTH_SD`]);
//! - no object was found;
//! - the clustering tolerance is below [`SPACING_FACTOR`] times the spacing of neighbouring
//!   points at the objects' range, measured on the frame itself.
//!
//! The thresholds were set against the simulator's SR4000 frames of the Table-I objects (one
//! object, and 6- and 12-object scenes spread and cluttered, with the camera pose the robot
//! believes and with the identity pose instead); each constant gives its figures.

use std::fmt;

use serde::{Deserialize, Serialize};

use super::config::PerceptionConfig;
use super::gaussian::ObjectGaussian;
use super::local_plane::point;
use super::outline::{Outline, convex_hull};
use super::pipeline::{CloudView, LABEL_TABLE};
use super::plane::PlaneFit;

/// Largest tilt (degrees) of the fitted table's normal from the robot's z axis that a right
/// camera pose leaves. The mount's calibration error is at most about 2 degrees (the simulator
/// draws 0.5-2) and a table is level to well under a degree, so a right pose gives a tilt of
/// 2-3 degrees at most (measured 0.3-1.1 on the simulator's frames); RANSAC's horizontal prior
/// ([`PerceptionConfig::max_plane_tilt_deg`], 15) admits much more so that a wrong pose still
/// finds a plane. The identity pose on the same frames gave 6-14 degrees. 5 leaves the
/// calibration error a margin of 2.5 times and catches all of those.
pub const MAX_TABLE_TILT_DEG: f64 = 5.0;

/// An object whose footprint on the plane (the convex hull of its points projected on it) is
/// more than this share of the table outline's area cannot be standing on that table. Measured:
/// at most 3 % for a Table-I object with the table in view (the paper-towel roll and the
/// cookies box); the table itself, found as an object through the identity pose, 170-640 %.
pub const MAX_OUTLINE_SHARE: f64 = 0.5;

/// ... and larger than this (m², a 25 x 25 cm square): an object the hand could take is far
/// smaller (the largest Table-I footprint seen is 0.015 m²), and the floor keeps a cup from
/// being called oversized when only a sliver of the table is in view (the plane needs only
/// [`PerceptionConfig::min_plane_inliers`] pixels, 0.02 m² at 1 m). The table found as an
/// object measured 0.21-0.46 m².
pub const MIN_OVERSIZED_FOOTPRINT_M2: f64 = 0.0625;

/// An object whose smallest principal standard deviation is under this (m) is flat: a
/// surface's spread across itself is the camera's range noise (3.7 mm for the table found as an
/// object); anything solid standing on the table and seen from above and the side spreads more
/// (but a box seen from its top only measured 3.9 mm, so flatness alone says nothing).
pub const FLAT_MAX_THICKNESS_SD: f64 = 0.01;

/// ... and whose middle principal standard deviation is over this (m) is wide: a uniform patch's
/// standard deviation is its side over √12, so 5 cm is a surface at least 17 cm wide both ways.
/// The widest Table-I object measured 3.1 cm (the green teapot); the table found as an object
/// 7.8-17 cm.
pub const FLAT_MIN_WIDTH_SD: f64 = 0.05;

/// The clustering tolerance should be at least this many times the spacing of neighbouring
/// points at the objects' range (the angular pitch times the range: the spacing across the
/// rays). Below one spacing no two pixels of a surface link; between one and two, the diagonal
/// neighbours (1.4 spacings), the surfaces seen obliquely (a face at 60 degrees from face-on has
/// its pixels 2 spacings apart) and the range noise break the links, and objects come apart
/// into pieces `min_cluster_size` then drops. Measured on the can of peas at 0.8 m (3.5 mm
/// across the rays there, 5 mm between the can's neighbouring pixels) with the pipeline of
/// commit f9f5699 (no range filter, no joining of the pixels that do not link; `rosie perceive
/// peas.pcd --cluster-tolerance T` there): nothing found at tolerances of 5 and 6 mm, a fifth
/// of its pixels at 8 mm, a third at 10 mm, 80 % at 15 mm.
pub const SPACING_FACTOR: f64 = 2.0;

/// Points of an unorganised cloud whose nearest neighbour is measured for the spacing.
const NEAREST_SAMPLE: usize = 64;

/// Unorganised clouds with more valid points than this get no spacing check: the nearest
/// neighbours are found by brute force (the sample against every point, 64 x 4 M distances, about
/// as long as the rest of perception on such a cloud), and a cloud this large is a merged scan
/// whose point spacing the user chose.
const NEAREST_MAX_POINTS: usize = 4_000_000;

/// Something in a perception result that is probably wrong, with the numbers that say so.
///
/// Serialised with its kind as a `kind` field (`"table_tilted"`, ...) beside the numbers;
/// [`fmt::Display`] gives the message for a person.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum PerceptionWarning {
    /// The fitted table's normal tilts more than [`MAX_TABLE_TILT_DEG`] from the robot's z
    /// axis: the camera pose is probably wrong.
    TableTilted {
        /// The normal's angle from the robot's z axis (degrees).
        tilt_deg: f64,
        /// [`MAX_TABLE_TILT_DEG`].
        limit_deg: f64,
        /// The plane's unit normal (robot base frame).
        normal: [f64; 3],
    },
    /// An object covers more of the plane than the table's outline allows.
    OversizedObject {
        /// The object's index in the result.
        object: usize,
        /// Its mean (m, robot base frame).
        mean: [f64; 3],
        /// Its points.
        points: usize,
        /// Its footprint: the area of its points' convex hull on the plane (m²).
        footprint_m2: f64,
        /// The area of the table's outline (m²).
        outline_m2: f64,
    },
    /// An object that is flat and wide: a surface, most likely the table itself seen through a
    /// wrong camera pose.
    TableLikeObject {
        /// The object's index in the result.
        object: usize,
        /// Its mean (m, robot base frame).
        mean: [f64; 3],
        /// Its points.
        points: usize,
        /// Its smallest principal standard deviation (m).
        thickness_sd_m: f64,
        /// Its two larger principal standard deviations (m), smaller first.
        width_sd_m: [f64; 2],
        /// The angle between its flat side and the table plane (degrees; 0 is parallel).
        angle_to_plane_deg: f64,
    },
    /// No object was found.
    NoObjects {
        /// Points that passed the validity tests.
        valid_points: usize,
        /// Of those, the points in the height band above the plane that objects are taken from.
        above_table: usize,
        /// The bottom of that band (m): [`PerceptionConfig::min_height`] or the plane's noise
        /// band, whichever is higher.
        min_height_m: f64,
        /// [`PerceptionConfig::max_height`] (m).
        max_height_m: f64,
        /// [`PerceptionConfig::min_cluster_size`].
        min_cluster_size: usize,
        /// [`PerceptionConfig::cluster_tolerance`] (m).
        cluster_tolerance_m: f64,
    },
    /// The clustering tolerance is below [`SPACING_FACTOR`] times the spacing of neighbouring
    /// points at the objects' range (or the frame's).
    ToleranceBelowSpacing {
        /// [`PerceptionConfig::cluster_tolerance`] (m).
        cluster_tolerance_m: f64,
        /// The spacing of neighbouring points at `range_m` (m).
        spacing_m: f64,
        /// The range the spacing is taken at (m from the camera).
        range_m: f64,
        /// Whose range that is.
        range_of: SpacingRange,
        /// How the spacing was measured.
        basis: SpacingBasis,
        /// Pairs (organised) or sampled points (unorganised) the median is over.
        samples: usize,
        /// The smallest tolerance this check accepts, [`SPACING_FACTOR`] x `spacing_m` (m).
        suggested_m: f64,
    },
}

/// How the point spacing of [`PerceptionWarning::ToleranceBelowSpacing`] was measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpacingBasis {
    /// Organised cloud: the median over horizontally adjacent valid pixels of their distance
    /// over their range (the camera's angular spacing on the surfaces it sees), times the range.
    HorizontalNeighbours,
    /// Unorganised cloud: the median distance from a sample of points to their nearest other
    /// point.
    NearestNeighbours,
}

/// Whose range the spacing of [`PerceptionWarning::ToleranceBelowSpacing`] is taken at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpacingRange {
    /// The median range of the objects' points.
    Objects,
    /// The median range of the frame's valid points (no object was found).
    Frame,
}

impl PerceptionWarning {
    /// The warning's kind, as serialised in its `kind` field.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::TableTilted { .. } => "table_tilted",
            Self::OversizedObject { .. } => "oversized_object",
            Self::TableLikeObject { .. } => "table_like_object",
            Self::NoObjects { .. } => "no_objects",
            Self::ToleranceBelowSpacing { .. } => "tolerance_below_spacing",
        }
    }
}

/// `(x, y, z)` with centimetre precision.
struct At<'a>(&'a [f64; 3]);

impl fmt::Display for At<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [x, y, z] = self.0;
        write!(f, "({x:.2}, {y:.2}, {z:.2}) m")
    }
}

impl fmt::Display for PerceptionWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TableTilted {
                tilt_deg,
                limit_deg,
                normal,
            } => write!(
                f,
                "the table plane tilts {tilt_deg:.1}° from the robot's z axis (normal \
                 [{:.3}, {:.3}, {:.3}] in the robot base), more than the {limit_deg}° a right \
                 camera pose leaves (the mount's calibration error is at most about 2°): the \
                 camera pose is probably wrong",
                normal[0], normal[1], normal[2]
            ),
            Self::OversizedObject {
                object,
                mean,
                points,
                footprint_m2,
                outline_m2,
            } => {
                write!(
                    f,
                    "object {object} ({points} points at {}) is larger than the table allows: \
                     its footprint on the plane is {footprint_m2:.3} m², ",
                    At(mean)
                )?;
                if *outline_m2 > 0.0 {
                    write!(
                        f,
                        "{:.0} % of the table outline's {outline_m2:.3} m² (an object on the \
                         table covers at most {:.0} %)",
                        100.0 * footprint_m2 / outline_m2,
                        100.0 * MAX_OUTLINE_SHARE,
                    )?;
                } else {
                    write!(f, "and the table's outline has no area")?;
                }
                write!(
                    f,
                    ": probably the table or a wall seen through a wrong camera pose, not an \
                     object"
                )
            }
            Self::TableLikeObject {
                object,
                mean,
                points,
                thickness_sd_m,
                width_sd_m,
                angle_to_plane_deg,
            } => write!(
                f,
                "object {object} ({points} points at {}) looks like a surface, not an object: \
                 {:.1} mm thick and {:.0} x {:.0} cm wide (standard deviations), its flat side \
                 at {angle_to_plane_deg:.0}° to the table plane: {}",
                At(mean),
                thickness_sd_m * 1000.0,
                width_sd_m[0] * 100.0,
                width_sd_m[1] * 100.0,
                if *angle_to_plane_deg < 15.0 {
                    "a second table top, a shelf or a tray, or the table itself seen through a \
                     wrong camera pose"
                } else {
                    "probably the table itself seen through a wrong camera pose"
                }
            ),
            Self::NoObjects {
                valid_points,
                above_table,
                min_height_m,
                max_height_m,
                min_cluster_size,
                cluster_tolerance_m,
            } => {
                write!(f, "no object found: of {valid_points} valid points, ")?;
                if *above_table == 0 {
                    write!(
                        f,
                        "none stands {min_height_m}-{max_height_m} m above the table plane"
                    )
                } else {
                    write!(
                        f,
                        "{above_table} stand {min_height_m}-{max_height_m} m above the table \
                         plane, and no cluster of them within cluster_tolerance \
                         {cluster_tolerance_m} m reached {min_cluster_size} points over the \
                         table"
                    )
                }
            }
            Self::ToleranceBelowSpacing {
                cluster_tolerance_m,
                spacing_m,
                range_m,
                range_of,
                basis,
                samples,
                suggested_m,
            } => {
                let (how, of) = match basis {
                    SpacingBasis::HorizontalNeighbours => ("horizontally adjacent pixels", "pairs"),
                    SpacingBasis::NearestNeighbours => ("nearest neighbours", "sampled points"),
                };
                let whose = match range_of {
                    SpacingRange::Objects => "the objects' median range",
                    SpacingRange::Frame => "the frame's median range",
                };
                write!(
                    f,
                    "cluster_tolerance {cluster_tolerance_m} m is less than {SPACING_FACTOR} \
                     times the spacing of neighbouring points: {:.1} mm between {how} at \
                     {range_m:.2} m ({whose}; median of {samples} {of}), so the points of one \
                     surface do not link and objects fall apart or vanish; use at least \
                     {suggested_m} m",
                    spacing_m * 1000.0
                )
            }
        }
    }
}

/// What the checks look at: the pipeline's inputs and its answer.
pub(crate) struct CheckInput<'a> {
    /// The cloud as given (camera frame).
    pub cloud: CloudView<'a>,
    /// Per point: it passed the validity, jump-edge and confidence tests.
    pub valid: &'a [bool],
    /// Per point: robot base frame (NaN where there is no return).
    pub base: &'a [[f32; 3]],
    /// The camera's angular pitch and the pixel pairs it was measured on (organised clouds;
    /// `pitch::angular_pitch`).
    pub pitch: Option<(f64, usize)>,
    /// Per point: the pipeline's label (an object index, or one of the `LABEL_*`).
    pub labels: &'a [u32],
    /// The table plane.
    pub fit: &'a PlaneFit,
    /// The table's outline, when the pipeline made one.
    pub outline: Option<&'a Outline>,
    /// The objects, indexed by the labels.
    pub objects: &'a [ObjectGaussian],
    /// The settings the answer was found with.
    pub config: &'a PerceptionConfig,
    /// The height (m) above the plane objects were taken from: `min_height` or the plane's
    /// noise band, whichever is higher.
    pub min_height: f64,
}

/// Every warning for one perception result, in the order of the module's list.
pub(crate) fn check(input: &CheckInput<'_>) -> Vec<PerceptionWarning> {
    let mut out = Vec::new();
    out.extend(table_tilt(input.fit));
    object_sizes(input, &mut out);
    out.extend(no_objects(input));
    out.extend(spacing(input));
    out
}

fn table_tilt(fit: &PlaneFit) -> Option<PerceptionWarning> {
    let tilt_deg = fit.tilt.to_degrees();
    let n = fit.plane.normal;
    (tilt_deg > MAX_TABLE_TILT_DEG).then_some(PerceptionWarning::TableTilted {
        tilt_deg,
        limit_deg: MAX_TABLE_TILT_DEG,
        normal: [n.x, n.y, n.z],
    })
}

/// Area of a simple polygon (m²).
fn area(polygon: &[[f64; 2]]) -> f64 {
    let n = polygon.len();
    let twice: f64 = (0..n)
        .map(|k| {
            let (a, b) = (polygon[k], polygon[(k + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum();
    twice.abs() / 2.0
}

fn object_sizes(input: &CheckInput<'_>, out: &mut Vec<PerceptionWarning>) {
    let objects = input.objects;
    if objects.is_empty() {
        return;
    }
    let plane = &input.fit.plane;
    let own;
    let outline = match input.outline {
        Some(o) => o,
        None => {
            let table = input
                .labels
                .iter()
                .zip(input.base)
                .filter(|(l, _)| **l == LABEL_TABLE)
                .map(|(_, p)| point(p));
            own = Outline::from_points(plane, table);
            &own
        }
    };
    let outline_m2 = area(&outline.hull);
    let mut flat: Vec<Vec<[f64; 2]>> = vec![Vec::new(); objects.len()];
    let mut push = |i: usize| {
        if let Some(f) = flat.get_mut(input.labels[i] as usize) {
            let d = point(&input.base[i]) - outline.origin;
            if d.iter().all(|c| c.is_finite()) {
                f.push([d.dot(&outline.e1), d.dot(&outline.e2)]);
            }
        }
    };
    let cloud = &input.cloud;
    if cloud.organised() {
        // Per image row, an object's first and last pixel: the footprint's hull from those is
        // within a pixel of the hull of all its points (the check is coarse), at a fraction of
        // the cost.
        let w = cloud.width;
        let mut ends: Vec<Option<(usize, usize)>> = vec![None; objects.len()];
        for v in 0..cloud.height {
            ends.fill(None);
            for i in v * w..(v + 1) * w {
                if let Some(e) = ends.get_mut(input.labels[i] as usize) {
                    *e = Some(e.map_or((i, i), |(first, _)| (first, i)));
                }
            }
            for (first, last) in ends.iter().flatten() {
                push(*first);
                if last != first {
                    push(*last);
                }
            }
        }
    } else {
        for i in 0..input.labels.len() {
            push(i);
        }
    }
    for (object, (g, mut pts)) in objects.iter().zip(flat).enumerate() {
        let mean = [g.mean.x, g.mean.y, g.mean.z];
        let footprint_m2 = area(&convex_hull(&mut pts));
        if footprint_m2 > MIN_OVERSIZED_FOOTPRINT_M2
            && footprint_m2 > MAX_OUTLINE_SHARE * outline_m2
        {
            out.push(PerceptionWarning::OversizedObject {
                object,
                mean,
                points: g.count,
                footprint_m2,
                outline_m2,
            });
        }
        let (sd, axes) = g.principal_axes();
        if sd[0] < FLAT_MAX_THICKNESS_SD && sd[1] > FLAT_MIN_WIDTH_SD {
            let cos = axes.column(0).dot(&plane.normal).abs().min(1.0);
            out.push(PerceptionWarning::TableLikeObject {
                object,
                mean,
                points: g.count,
                thickness_sd_m: sd[0],
                width_sd_m: [sd[1], sd[2]],
                angle_to_plane_deg: cos.acos().to_degrees(),
            });
        }
    }
}

fn no_objects(input: &CheckInput<'_>) -> Option<PerceptionWarning> {
    if !input.objects.is_empty() {
        return None;
    }
    let c = input.config;
    let plane = &input.fit.plane;
    let low = input.min_height;
    let mut valid_points = 0;
    let mut above_table = 0;
    for (ok, p) in input.valid.iter().zip(input.base) {
        if *ok {
            valid_points += 1;
            let h = plane.height(&point(p));
            above_table += usize::from(h > low && h < c.max_height);
        }
    }
    Some(PerceptionWarning::NoObjects {
        valid_points,
        above_table,
        min_height_m: low,
        max_height_m: c.max_height,
        min_cluster_size: c.min_cluster_size,
        cluster_tolerance_m: c.cluster_tolerance,
    })
}

fn norm(p: &[f32; 3]) -> f64 {
    point(p).norm()
}

/// The median of `v` (reordered), `None` when empty.
fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let mid = v.len() / 2;
    let (_, m, _) = v.select_nth_unstable_by(mid, f64::total_cmp);
    Some(*m)
}

/// Indices of the points the spacing is measured at: the objects' points, else every valid one.
fn reference_points(input: &CheckInput<'_>) -> (Vec<usize>, SpacingRange) {
    let n = input.objects.len();
    let objects: Vec<usize> = input
        .labels
        .iter()
        .zip(input.valid)
        .enumerate()
        .filter(|(_, (label, ok))| (**label as usize) < n && **ok)
        .map(|(i, _)| i)
        .collect();
    if objects.is_empty() {
        let all = (0..input.valid.len()).filter(|&i| input.valid[i]).collect();
        (all, SpacingRange::Frame)
    } else {
        (objects, SpacingRange::Objects)
    }
}

fn spacing(input: &CheckInput<'_>) -> Option<PerceptionWarning> {
    let cloud = &input.cloud;
    let (at, range_of) = reference_points(input);
    let (spacing_m, range_m, basis, samples) = if cloud.organised() {
        // The camera's angular pitch (from horizontally adjacent pixels, a sample of them)
        // times the reference points' median range: the spacing of neighbours at that range.
        let (pitch, samples) = input.pitch?;
        let mut ranges: Vec<f64> = at.iter().map(|&i| norm(&cloud.points[i])).collect();
        let range = median(&mut ranges)?;
        (
            pitch * range,
            range,
            SpacingBasis::HorizontalNeighbours,
            samples,
        )
    } else {
        let valid: Vec<usize> = (0..input.valid.len()).filter(|&i| input.valid[i]).collect();
        if valid.len() > NEAREST_MAX_POINTS || at.is_empty() {
            return None;
        }
        let step = at.len().div_ceil(NEAREST_SAMPLE).max(1);
        let sample: Vec<usize> = at.iter().copied().step_by(step).collect();
        let mut nearest: Vec<f64> = sample
            .iter()
            .filter_map(|&i| {
                let p = point(&cloud.points[i]);
                // Exact duplicates (distance 0) are left out: they say nothing of the spacing.
                valid
                    .iter()
                    .map(|&j| (point(&cloud.points[j]) - p).norm_squared())
                    .filter(|d| *d > 0.0)
                    .min_by(f64::total_cmp)
                    .map(f64::sqrt)
            })
            .collect();
        let mut ranges: Vec<f64> = sample.iter().map(|&i| norm(&cloud.points[i])).collect();
        let samples = nearest.len();
        (
            median(&mut nearest)?,
            median(&mut ranges)?,
            SpacingBasis::NearestNeighbours,
            samples,
        )
    };
    let tolerance = input.config.cluster_tolerance;
    let needed = SPACING_FACTOR * spacing_m;
    (spacing_m.is_finite() && tolerance < needed).then(|| {
        PerceptionWarning::ToleranceBelowSpacing {
            cluster_tolerance_m: tolerance,
            spacing_m,
            range_m,
            range_of,
            basis,
            samples,
            // Rounded up to the millimetre.
            suggested_m: (needed * 1000.0).ceil() / 1000.0,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn every_kind() -> Vec<PerceptionWarning> {
        vec![
            PerceptionWarning::TableTilted {
                tilt_deg: 12.34,
                limit_deg: MAX_TABLE_TILT_DEG,
                normal: [0.1, 0.2, 0.97],
            },
            PerceptionWarning::OversizedObject {
                object: 0,
                mean: [0.6, -0.05, 0.8],
                points: 15_681,
                footprint_m2: 0.4,
                outline_m2: 0.0,
            },
            PerceptionWarning::TableLikeObject {
                object: 2,
                mean: [f64::NAN; 3],
                points: 15_681,
                thickness_sd_m: 0.0037,
                width_sd_m: [0.16, 0.23],
                angle_to_plane_deg: 3.0,
            },
            PerceptionWarning::NoObjects {
                valid_points: 100,
                above_table: 0,
                min_height_m: 0.015,
                max_height_m: 0.6,
                min_cluster_size: 30,
                cluster_tolerance_m: 0.02,
            },
            PerceptionWarning::ToleranceBelowSpacing {
                cluster_tolerance_m: 0.005,
                spacing_m: 0.0061,
                range_m: 0.99,
                range_of: SpacingRange::Frame,
                basis: SpacingBasis::HorizontalNeighbours,
                samples: 23_000,
                suggested_m: 0.013,
            },
        ]
    }

    #[test]
    fn warnings_serialise_with_their_kind_and_read_back() {
        for w in every_kind() {
            let v = serde_json::to_value(&w).unwrap();
            assert_eq!(v["kind"], w.kind(), "{v}");
            if !w.to_string().contains("NaN") {
                let back: PerceptionWarning = serde_json::from_value(v).unwrap();
                assert_eq!(back, w);
            }
        }
    }

    #[test]
    fn messages_say_what_and_where_with_their_numbers_even_degenerate_ones() {
        let text: Vec<String> = every_kind().iter().map(|w| w.to_string()).collect();
        assert!(text[0].contains("tilts 12.3°"), "{}", text[0]);
        assert!(text[1].contains("object 0 (15681 points at (0.60, -0.05, 0.80) m)"));
        assert!(
            text[1].contains("the table's outline has no area"),
            "{}",
            text[1]
        );
        assert!(
            text[2].contains("3.7 mm thick and 16 x 23 cm"),
            "{}",
            text[2]
        );
        assert!(text[2].contains("a second table top"), "{}", text[2]);
        assert!(
            text[3].contains("none stands 0.015-0.6 m above"),
            "{}",
            text[3]
        );
        assert!(text[4].contains("6.1 mm between horizontally adjacent pixels at 0.99 m"));
        assert!(text[4].contains("use at least 0.013 m"), "{}", text[4]);
    }

    #[test]
    fn medians_and_areas_of_nothing_are_nothing() {
        assert_eq!(median(&mut []), None);
        assert_eq!(median(&mut [3.0, f64::NAN, 1.0]), Some(3.0));
        assert_eq!(area(&[]), 0.0);
        assert_eq!(area(&[[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]), 2.0);
    }
}
