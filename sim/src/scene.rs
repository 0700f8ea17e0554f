//! Scenes: the table, the objects on it (from the Table-I library or described in place), an
//! optional seeded generator, the robot's starting state and calibration error, and how far one
//! trial may vary from all that, read from YAML. Every error names the file and either the YAML
//! location (from the parser) or the entry.

use std::path::Path;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector2};
use serde::{Deserialize, Serialize};

use crate::camera::CameraModel;
use crate::compute::ComputeCharge;
use crate::error::SimError;
use crate::finger_bias::FingerTorqueBias;
use crate::library;
use crate::material::Material;
use crate::missed_cycles::MissedCycles;
use crate::placement::{self, PlacementRequest};
use crate::shape::{Part, ShapeSpec, parts_aabb, rpy};
use crate::variation::Variation;

/// The table: a slab whose top is at `height`. Its top is melamine laminate: each object's
/// [`Material`] carries its friction against it, so the table itself has no friction setting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Table {
    /// Centre of the top, x and y (m).
    pub center: [f64; 2],
    /// Extent along x and y (m).
    pub size: [f64; 2],
    /// Height of the top above the floor (m).
    pub height: f64,
    /// Thickness of the slab below the top (m), no more than `height`.
    pub thickness: f64,
    /// Removed: friction belongs to pairs of surfaces, and each object's material carries its
    /// coefficients against the table top (`table` in the library's materials; an object's
    /// `friction:` or `material:` in a scene sets them). A scene that still sets
    /// `table.friction` is refused with a message that says so, rather than silently ignored.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<f64>,
    /// Near-infrared reflectivity of the top for the camera (0-1).
    pub reflectivity: f64,
    /// Colour for pictures (RGB).
    pub colour: [u8; 3],
}

impl Default for Table {
    fn default() -> Self {
        Self {
            center: [0.75, 0.0],
            size: [0.8, 1.2],
            height: 0.75,
            thickness: 0.04,
            friction: None,
            reflectivity: 0.55,
            colour: [170, 130, 90],
        }
    }
}

impl Table {
    /// True when `(x, y)` is over the table top.
    pub fn covers(&self, x: f64, y: f64) -> bool {
        (x - self.center[0]).abs() <= self.size[0] / 2.0
            && (y - self.center[1]).abs() <= self.size[1] / 2.0
    }
}

/// The mounts' calibration error: how far the true mounts are from what the robot believes.
/// Camera angles are roll, pitch, yaw about the camera's forward, left and up axes (positive
/// pitch looks further down); offsets are in metres along those axes. The default camera mount
/// is off by about 1.2 degrees and half a centimetre, the "degree or two" of a real head
/// calibration (issue 3): enough that a table seen 1.5 m away appears tilted by a couple of
/// centimetres across the view. [`CalibrationError::none`] is the ideal robot, for geometry tests.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CalibrationError {
    /// Camera mount rotation error: roll, pitch, yaw (degrees) about the camera's forward, left
    /// and up axes.
    pub camera_rpy_deg: [f64; 3],
    /// Camera mount offset (m) along the camera's forward, left and up axes.
    pub camera_xyz: [f64; 3],
    /// Pan-tilt base rotation error: roll, pitch, yaw (degrees) about the base's own x, y and z.
    pub pan_tilt_rpy_deg: [f64; 3],
    /// Arm base offset (m) along the nominal arm-base frame's x, y and z.
    pub arm_base_xyz: [f64; 3],
}

impl Default for CalibrationError {
    fn default() -> Self {
        Self {
            camera_rpy_deg: [0.5, 0.9, -0.6],
            camera_xyz: [0.003, -0.002, 0.004],
            pan_tilt_rpy_deg: [0.0; 3],
            arm_base_xyz: [0.0; 3],
        }
    }
}

impl CalibrationError {
    /// No error at all.
    pub fn none() -> Self {
        Self {
            camera_rpy_deg: [0.0; 3],
            camera_xyz: [0.0; 3],
            pan_tilt_rpy_deg: [0.0; 3],
            arm_base_xyz: [0.0; 3],
        }
    }

    /// As mount offsets.
    pub fn as_calibration(&self) -> rosie_drivers::frames::Calibration {
        let v = |a: [f64; 3]| Translation3::new(a[0], a[1], a[2]);
        rosie_drivers::frames::Calibration {
            arm_base: Isometry3::from_parts(v(self.arm_base_xyz), UnitQuaternion::identity()),
            pan_tilt_base: Isometry3::from_parts(
                Translation3::identity(),
                rpy(self.pan_tilt_rpy_deg),
            ),
            // Given in the camera's body axes (x forward, z up), applied in its optical frame.
            camera: {
                let r = rosie_drivers::frames::optical_in_body();
                let body = Isometry3::from_parts(v(self.camera_xyz), rpy(self.camera_rpy_deg));
                Isometry3::from_parts(Translation3::identity(), r.inverse())
                    * body
                    * Isometry3::from_parts(Translation3::identity(), r)
            },
        }
    }
}

/// The robot at the start of the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotSetup {
    /// Initial arm joints (rad); the default holds the arm beside the table, out of the view.
    pub arm_q: [f64; 7],
    /// Initial pan (rad), about the pan-tilt base's z axis; positive turns the head left.
    pub pan: f64,
    /// Positive tilt looks down; the default looks at the middle of the table.
    pub tilt: f64,
    /// How far the true mounts are from the model the robot believes.
    pub calibration_error: CalibrationError,
    /// Consecutive missed 2 ms command cycles after which the arm controller stops the arm
    /// (default [`DEFAULT_MISSED_CYCLE_LIMIT`](crate::DEFAULT_MISSED_CYCLE_LIMIT)).
    pub missed_cycle_limit: u32,
    /// Pan and tilt ranges, `[min, max]` (rad). docs/hardware.md gives ±1.57 and ±1.3 rad as
    /// *unverified*: the default, for a head whose real stops may differ.
    pub pan_range: [f64; 2],
    /// Tilt range `[min, max]` (rad), within ±pi; see `pan_range`.
    pub tilt_range: [f64; 2],
    /// Finger segment lengths, proximal, middle, distal (m). docs/hardware.md gives about 0.068 and
    /// 0.030 m (finger ~0.1 m overall) as *unverified*: the default. Both the robot's model and the
    /// simulated hand use them (a wrong length is a model error, not a calibration error).
    pub finger_segments: [f64; 3],
    /// The finger torque sensors' zero offsets and drifts (default none). A varied trial draws
    /// its own ([`Variation::finger_torque_offset`](crate::Variation::finger_torque_offset)).
    pub finger_torque_bias: FingerTorqueBias,
    /// Missed arm cycles to inject (default none: every cycle runs). `{}` gives the measured
    /// rate, 0.22 % of cycles with gaps up to 32 ms; see [`MissedCycles`].
    pub missed_cycles: Option<MissedCycles>,
    /// How compute time (perception, planning) is charged to simulated time; see
    /// [`ComputeCharge`].
    pub compute: ComputeCharge,
}

impl RobotSetup {
    /// The head's limits with this setup's ranges.
    pub fn pan_tilt_limits(&self) -> rosie_drivers::PanTiltLimits {
        rosie_drivers::PanTiltLimits {
            pan: (self.pan_range[0], self.pan_range[1]),
            tilt: (self.tilt_range[0], self.tilt_range[1]),
            ..Default::default()
        }
    }
}

impl Default for RobotSetup {
    fn default() -> Self {
        Self {
            arm_q: [-0.9, 0.35, 0.0, -1.75, 0.0, 0.9, 0.0],
            pan: 0.0,
            tilt: 0.85,
            calibration_error: CalibrationError::default(),
            missed_cycle_limit: crate::arm::DEFAULT_MISSED_CYCLE_LIMIT,
            pan_range: {
                let (lo, hi) = rosie_drivers::PanTiltLimits::default().pan;
                [lo, hi]
            },
            tilt_range: {
                let (lo, hi) = rosie_drivers::PanTiltLimits::default().tilt;
                [lo, hi]
            },
            finger_segments: rosie_drivers::HandKinematics::default().segment,
            finger_torque_bias: FingerTorqueBias::default(),
            missed_cycles: None,
            compute: ComputeCharge::default(),
        }
    }
}

/// The generator's part of a scene file: `count` library objects placed on the table from
/// `seed`, without overlap, either spread over a region or in clutter (each new object a few
/// centimetres from one already placed).
///
/// Gaps are measured between the real shapes at their resting poses (parry's exact distance
/// between every pair of parts), not between circles around them: a circle about a 17 cm bottle
/// would keep its neighbours 5 cm further off its flat faces than "a few centimetres", and a
/// cluttered scene must put faces a few centimetres apart, as the hand meets them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GenerateSpec {
    /// Library objects to draw from (default: all 15).
    #[serde(default)]
    pub from: Vec<String>,
    /// How many objects to place.
    pub count: usize,
    /// Seed of the placement: the same file gives the same scene (default 0).
    #[serde(default)]
    pub seed: u64,
    /// Place objects a few centimetres apart instead of spread out.
    #[serde(default)]
    pub clutter: bool,
    /// Place the objects in touching pairs: every second object against the one before it
    /// (shapes in contact), the pairs spread or in clutter as `clutter` says.
    #[serde(default)]
    pub touching: bool,
    /// Region of the table for the objects' centres, `[x_min, y_min, x_max, y_max]` (m, world
    /// frame; default: the reachable front).
    #[serde(default)]
    pub region: Option<[f64; 4]>,
}

/// One object entry of a scene file.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectEntry {
    /// Unique name in the scene (default: the library name in `from`, else `object_<index>`).
    pub name: Option<String>,
    /// A library object to start from; the fields below override it.
    pub from: Option<String>,
    /// Geometry in the object frame; required without `from`.
    pub shape: Option<ShapeSpec>,
    /// Mass (kg), positive; required without `from`.
    pub mass: Option<f64>,
    /// A library material (`paperboard`, `glazed_ceramic`, ...; see
    /// [`library::materials`](crate::library::materials)) for the surface, instead of the
    /// library object's.
    pub material: Option<String>,
    /// Shorthand for the friction (0-3): the static coefficient against the finger pads. The
    /// surface's other coefficients (sliding, and both against the table) keep their proportion
    /// to it: those of `material`, else of the library object's material. With neither, the one
    /// coefficient is used for everything, static and sliding, against the pads and the table.
    /// An object without `from` needs `material` or `friction`.
    pub friction: Option<f64>,
    /// Near-infrared reflectivity for the camera (0-1); required without `from`.
    pub reflectivity: Option<f64>,
    /// Colour for pictures (RGB; default: the library's, else grey).
    pub colour: Option<[u8; 3]>,
    /// `[x, y]` to rest on the table (or the floor, off the table), or `[x, y, z]` for the object
    /// frame's exact height.
    pub position: Vec<f64>,
    /// Rotation about the world's z axis (degrees); exclusive with `rpy_deg`.
    pub yaw_deg: Option<f64>,
    /// Roll, pitch, yaw (degrees) of the object frame in the world; exclusive with `yaw_deg`.
    pub rpy_deg: Option<[f64; 3]>,
}

/// A scene file as written.
///
/// ```yaml
/// table: { center: [0.75, 0.0], size: [0.8, 1.2], height: 0.75 }
/// objects:
///   - { from: shower_gel, position: [0.62, -0.05], yaw_deg: 90 }
///   - name: block
///     shape: { box: { size: [0.05, 0.05, 0.12] } }
///     mass: 0.2
///     material: paperboard            # or `friction: 0.5` for one coefficient
///     reflectivity: 0.7
///     position: [0.55, 0.12]          # z omitted: resting on the table
/// generate: { count: 4, seed: 7, clutter: true }
/// robot: { tilt: 0.85, calibration_error: { camera_rpy_deg: [1.0, 1.5, 0.0] } }
/// variation: { friction_factor: [0.8, 1.2], yaw_deg: 30 }    # or `variation: none`
/// ```
///
/// # The scene and its trials
///
/// What a file describes is the nominal scene. [`Simulation::new`](crate::Simulation::new)`(&scene,
/// seed)` runs the seed's trial of it ([`Trial`](crate::Trial)): each object's friction and mass
/// scaled, each object resting on the table moved within a disc about the position given here
/// (an explicit `position` is the centre of that disc, not an exact placement) and turned about
/// the vertical, the camera mount's rotation error and the arm base's offset drawn afresh (in
/// place of `robot.calibration_error`'s `camera_rpy_deg` and `arm_base_xyz` x and y), and the
/// finger torque sensors given offsets and drifts; one seed is one trial, the same seed the same
/// trial. `variation:` sets the ranges ([`Variation`]); `variation: none` runs the file exactly
/// as written, for tests of geometry that need an exact placement. The robot's timing is set
/// under `robot:` too: `missed_cycles` (off by default) and `compute`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SceneFile {
    /// The table (default: 0.8 x 1.2 m, top at 0.75 m, centred 0.75 m in front of the robot).
    pub table: Table,
    /// Objects placed by hand.
    pub objects: Vec<ObjectEntry>,
    /// Objects placed by the seeded generator, after and clear of `objects`.
    pub generate: Option<GenerateSpec>,
    /// The robot's starting joints, head pose, limits and calibration error.
    pub robot: RobotSetup,
    /// The camera's error model and timing.
    pub camera: CameraModel,
    /// How far one trial may differ from the scene as written (default: issue 11's ranges);
    /// `variation: none` runs it exactly as written. See [`Variation`].
    #[serde(deserialize_with = "crate::variation::deserialize")]
    pub variation: Variation,
}

/// A body ready for the world: geometry, material and pose.
#[derive(Debug, Clone)]
pub struct BodySpec {
    /// Unique name in the scene.
    pub name: String,
    /// Collision parts in the object frame.
    pub parts: Vec<Part>,
    /// Mass (kg).
    pub mass: f64,
    /// The surface: friction against the finger pads and the table top.
    pub material: Material,
    /// Near-infrared reflectivity for the camera (0-1).
    pub reflectivity: f64,
    /// Colour for pictures (RGB).
    pub colour: [u8; 3],
    /// Starting pose of the object frame in the world.
    pub pose: Isometry3<f64>,
}

/// A resolved scene.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The checked table.
    pub table: Table,
    /// Every object, hand-placed first, then generated; names unique.
    pub bodies: Vec<BodySpec>,
    /// The checked robot setup.
    pub robot: RobotSetup,
    /// The checked camera model (before the unit's own offset is drawn).
    pub camera: CameraModel,
    /// The checked variation: what [`Simulation::new`](crate::Simulation::new) draws each
    /// trial's differences from ([`Trial`](crate::Trial)).
    pub variation: Variation,
}

/// The pose that rests `parts`, turned by `rotation`, on a surface at height `z`, with the
/// object's frame over `(x, y)`.
pub fn resting_pose(
    parts: &[Part],
    x: f64,
    y: f64,
    rotation: UnitQuaternion<f64>,
    z: f64,
) -> Isometry3<f64> {
    let probe = Isometry3::from_parts(Translation3::new(x, y, 0.0), rotation);
    let (lo, _) = parts_aabb(parts, &probe);
    Isometry3::from_parts(Translation3::new(x, y, z - lo.z), rotation)
}

impl Scene {
    /// Parse a scene from YAML text; `file` names it in errors.
    pub fn from_yaml(text: &str, file: &str) -> Result<Self, SimError> {
        let raw: SceneFile =
            rosie_yaml::from_str(text, &rosie_yaml::Limits::default()).map_err(|e| {
                SimError::SceneSyntax {
                    file: file.to_string(),
                    line: e.line,
                    column: e.column,
                    message: e.message,
                }
            })?;
        Self::resolve(raw, file)
    }

    /// Read and parse a scene file.
    pub fn load(path: &Path) -> Result<Self, SimError> {
        let limit = rosie_yaml::Limits::default().max_file_bytes;
        let text = rosie_yaml::read_file(path, limit).map_err(|e| SimError::SceneSyntax {
            file: path.display().to_string(),
            line: 1,
            column: 1,
            message: e.to_string(),
        })?;
        Self::from_yaml(&text, &path.display().to_string())
    }

    /// The default table with one library object resting at a reachable, visible spot.
    pub fn single(object: &str) -> Result<Self, SimError> {
        let file = SceneFile {
            objects: vec![ObjectEntry {
                from: Some(object.to_string()),
                position: vec![0.62, -0.05],
                ..Default::default()
            }],
            ..Default::default()
        };
        Self::resolve(file, "<library scene>")
    }

    /// Check and resolve a parsed scene file.
    pub fn resolve(raw: SceneFile, file: &str) -> Result<Self, SimError> {
        let invalid = |place: String, message: String| SimError::SceneInvalid {
            file: file.to_string(),
            place,
            message,
        };
        let t = &raw.table;
        let table_checks = [
            (
                "table.center",
                t.center.iter().all(|c| c.is_finite() && c.abs() <= 100.0),
                "must be finite, within 100 m of the origin",
            ),
            (
                "table.size",
                t.size
                    .iter()
                    .all(|s| s.is_finite() && (0.05..=100.0).contains(s)),
                "must be 0.05..100 m a side",
            ),
            (
                "table.height",
                t.height.is_finite() && t.height > 0.0 && t.height <= 10.0,
                "must be in (0, 10] m",
            ),
            (
                "table.thickness",
                t.thickness.is_finite() && t.thickness > 0.0 && t.thickness <= t.height,
                "must be positive and no more than the height (m)",
            ),
            (
                "table.friction",
                t.friction.is_none(),
                "is no longer read: friction belongs to each object's material, which carries its \
                 coefficients against the table top (give an object `material:` or `friction:`)",
            ),
            (
                "table.reflectivity",
                (0.0..=1.0).contains(&t.reflectivity),
                "must be in 0..1",
            ),
        ];
        if let Some((field, _, message)) = table_checks.iter().find(|c| !c.1) {
            return Err(invalid(field.to_string(), message.to_string()));
        }
        raw.camera
            .check()
            .map_err(|e| invalid(format!("camera.{}", e.field), e.message))?;
        let limits = rosie_drivers::ArmLimits::lwr4();
        let q = rosie_drivers::JointVector::from_column_slice(&raw.robot.arm_q);
        if let Some(j) = limits.position_violation(&q) {
            return Err(invalid(
                "robot.arm_q".into(),
                format!(
                    "joint {} at {} rad is outside its limit of ±{:.3} rad",
                    j + 1,
                    q[j],
                    limits.position[j]
                ),
            ));
        }
        if raw.robot.missed_cycle_limit == 0 {
            return Err(invalid(
                "robot.missed_cycle_limit".into(),
                "must be at least 1 cycle".into(),
            ));
        }
        for (field, [lo, hi]) in [
            ("robot.pan_range", raw.robot.pan_range),
            ("robot.tilt_range", raw.robot.tilt_range),
        ] {
            let pi = std::f64::consts::PI;
            if !(lo.is_finite() && hi.is_finite() && -pi <= lo && lo < hi && hi <= pi) {
                return Err(invalid(
                    field.into(),
                    format!("must be [min, max] with -pi <= min < max <= pi rad, got [{lo}, {hi}]"),
                ));
            }
        }
        if !raw
            .robot
            .finger_segments
            .iter()
            .all(|s| s.is_finite() && (0.005..=0.2).contains(s))
        {
            return Err(invalid(
                "robot.finger_segments".into(),
                "each segment must be 0.005..0.2 m".into(),
            ));
        }
        raw.robot
            .pan_tilt_limits()
            .check(raw.robot.pan, raw.robot.tilt, 1.0)
            .map_err(|e| invalid("robot.pan/tilt".into(), e.to_string()))?;
        if let Some((field, message)) = trial_and_timing_problem(&raw) {
            return Err(invalid(field, message));
        }
        let mut bodies = Vec::new();
        for (i, entry) in raw.objects.iter().enumerate() {
            let label = entry
                .name
                .as_deref()
                .or(entry.from.as_deref())
                .unwrap_or("?");
            let place = format!("objects[{i}] (`{label}`)");
            bodies.push(resolve_object(entry, &raw.table, file, &place, i)?);
        }
        if let Some(g) = &raw.generate {
            let names: Vec<&str> = if g.from.is_empty() {
                library::names()
            } else {
                g.from.iter().map(String::as_str).collect()
            };
            for n in &names {
                if library::object(n).is_none() {
                    return Err(library::unknown(file, "generate.from".into(), n));
                }
            }
            let region = g
                .region
                .unwrap_or_else(|| placement::default_region(&raw.table));
            let request = PlacementRequest {
                objects: names,
                count: g.count,
                seed: g.seed,
                clutter: g.clutter,
                touching: g.touching,
                region,
                avoid: bodies.clone(),
                taken_names: bodies.iter().map(|b| b.name.clone()).collect(),
            };
            bodies.extend(placement::place(&request, &raw.table)?);
        }
        let mut seen = std::collections::HashSet::new();
        for b in &bodies {
            if !seen.insert(b.name.clone()) {
                return Err(invalid(
                    "objects".into(),
                    format!("two objects are named `{}`", b.name),
                ));
            }
        }
        Ok(Scene {
            table: raw.table,
            bodies,
            robot: raw.robot,
            camera: raw.camera,
            variation: raw.variation,
        })
    }
}

/// The first problem of the settings a trial and its timing are drawn from, as `(field, what it
/// must be)`: the variation, the finger torque bias, the missed cycles and the compute charge.
fn trial_and_timing_problem(raw: &SceneFile) -> Option<(String, String)> {
    raw.variation
        .problem()
        .or_else(|| raw.robot.finger_torque_bias.problem())
        .or_else(|| {
            raw.robot
                .missed_cycles
                .as_ref()
                .and_then(MissedCycles::problem)
        })
        .or_else(|| raw.robot.compute.problem())
}

/// Radius of a circle about the body's frame's vertical axis that covers its footprint (a bound
/// for searches; gaps between bodies are measured on the shapes, [`gap`](crate::geometry::gap)).
pub fn footprint(b: &BodySpec) -> f64 {
    let (lo, hi) = parts_aabb(
        &b.parts,
        &Isometry3::from_parts(Translation3::identity(), b.pose.rotation),
    );
    let c = Vector2::new(lo.x.abs().max(hi.x.abs()), lo.y.abs().max(hi.y.abs()));
    c.norm()
}

/// The lightest object a scene may hold (kg): 0.1 g, well above where f32 rounds to zero.
const MIN_MASS: f64 = 1e-4;
/// The heaviest (kg).
const MAX_MASS: f64 = 100.0;
/// How far from the world's origin (m) an object may be put: the solver works in f32, whose
/// steps are 1 um at 10 m and 8 um at 100 m; a room is well inside.
const MAX_COORDINATE: f64 = 100.0;

fn resolve_object(
    entry: &ObjectEntry,
    table: &Table,
    file: &str,
    place: &str,
    index: usize,
) -> Result<BodySpec, SimError> {
    let invalid = |message: String| SimError::SceneInvalid {
        file: file.to_string(),
        place: place.to_string(),
        message,
    };
    let base = match &entry.from {
        Some(n) => {
            Some(library::object(n).ok_or_else(|| library::unknown(file, place.to_string(), n))?)
        }
        None => None,
    };
    let shape = entry
        .shape
        .clone()
        .or_else(|| base.map(|b| b.shape.clone()))
        .ok_or_else(|| invalid("needs a `shape` or a library object in `from`".into()))?;
    shape.check().map_err(invalid)?;
    let need = |v: Option<f64>, lib: Option<f64>, what: &str| {
        v.or(lib).ok_or_else(|| {
            invalid(format!(
                "needs `{what}` (no library object to take it from)"
            ))
        })
    };
    let mass = need(entry.mass, base.map(|b| b.mass), "mass")?;
    let named = match &entry.material {
        Some(n) => Some(
            library::material(n)
                .ok_or_else(|| library::unknown_material(file, place.to_string(), n))?
                .material(),
        ),
        None => None,
    };
    let material = match (
        named.or_else(|| base.map(|b| b.material.clone())),
        entry.friction,
    ) {
        (Some(m), None) => m,
        (Some(m), Some(f)) => m.with_pad_stick(f),
        (None, Some(f)) => Material::uniform("custom", f),
        (None, None) => {
            return Err(invalid(
                "needs `material` or `friction` (no library object to take it from)".into(),
            ));
        }
    };
    let reflectivity = need(
        entry.reflectivity,
        base.map(|b| b.reflectivity),
        "reflectivity",
    )?;
    // The solver holds masses in f32: below 0.1 g a body would round to an immovable zero mass,
    // and nothing on a kitchen table weighs more than 100 kg.
    if !(mass.is_finite() && (MIN_MASS..=MAX_MASS).contains(&mass)) {
        return Err(invalid(format!(
            "mass must be in {MIN_MASS}..={MAX_MASS} kg, got {mass}"
        )));
    }
    if let Some(f) = entry.friction
        && !(f.is_finite() && (0.0..=3.0).contains(&f))
    {
        return Err(invalid(format!("friction must be in 0..3, got {f}")));
    }
    if let Some(p) = material.problem() {
        return Err(invalid(format!("material `{}` {p}", material.name)));
    }
    if !(0.0..=1.0).contains(&reflectivity) {
        return Err(invalid(format!(
            "reflectivity must be in 0..1, got {reflectivity}"
        )));
    }
    let rotation = match (entry.rpy_deg, entry.yaw_deg) {
        (Some(_), Some(_)) => return Err(invalid("give `rpy_deg` or `yaw_deg`, not both".into())),
        (Some(r), None) => rpy(r),
        (None, Some(y)) => rpy([0.0, 0.0, y]),
        (None, None) => UnitQuaternion::identity(),
    };
    if entry
        .position
        .iter()
        .any(|v| !(v.is_finite() && v.abs() <= MAX_COORDINATE))
    {
        return Err(invalid(format!(
            "position must be finite and within {MAX_COORDINATE} m of the origin"
        )));
    }
    let parts = shape.parts();
    let pose = match entry.position.as_slice() {
        [x, y] => {
            // On the table where it covers (x, y), else on the floor.
            let support = if table.covers(*x, *y) {
                table.height
            } else {
                0.0
            };
            resting_pose(&parts, *x, *y, rotation, support)
        }
        [x, y, z] => Isometry3::from_parts(Translation3::new(*x, *y, *z), rotation),
        _ => {
            return Err(invalid(format!(
                "position needs [x, y] (resting on the table) or [x, y, z], got {} numbers",
                entry.position.len()
            )));
        }
    };
    let name = entry
        .name
        .clone()
        .or_else(|| entry.from.clone())
        .unwrap_or_else(|| format!("object_{index}"));
    Ok(BodySpec {
        name,
        parts,
        mass,
        material,
        reflectivity,
        colour: entry
            .colour
            .or(base.map(|b| b.colour))
            .unwrap_or([160, 160, 160]),
        pose,
    })
}

/// The vertical extent of a body at its pose.
pub fn height_range(b: &BodySpec) -> (f64, f64) {
    let (lo, hi) = parts_aabb(&b.parts, &b.pose);
    (lo.z, hi.z)
}
