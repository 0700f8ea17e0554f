//! The robot's channels in a mission log, beside the data they carry: what the camera saw, the
//! table and the Gaussians perception made of it, the grasp candidates and the chosen hand pose
//! with its ten model points, the frames they are in — Foxglove's well-known schemas, so its 3-D
//! panel draws them without plugins. The arm's 500 Hz channels are the motion loop's
//! ([`crate::motion::ArmTap`]).
//!
//! Every frame id here is one of [`FrameId`]'s names in snake case (`robot_base`, `camera`,
//! `palm`, [`frame_name`]); `/tf` carries the whole frame tree at 50 Hz ([`RobotLog::watch`])
//! and each chosen grasp's goal pose (`grasp_goal`).

use std::sync::Arc;
use std::time::Duration;

use nalgebra::{Isometry3, Matrix3, Point3, UnitQuaternion, Vector3};
use rosie_drivers::Finger;
use rosie_drivers::RangeFrame;
use rosie_drivers::frames::{FrameId, RobotModel};
use rosie_record::messages::{
    ArrowPrimitive, Color, CubePrimitive, FrameTransform, PackedElementField, PointCloud, Pose,
    Quaternion, SceneEntity, SceneUpdate, SpherePrimitive, TextPrimitive, Timestamp,
    Vector3 as FoxVector3, packed_element_field::NumericType,
};
use rosie_record::{Channel, Json, Protobuf, RecordError, Recorder, Schema};
use serde::{Deserialize, Serialize};

use crate::Robot;
use crate::grasp::{GraspParams, GraspPlan, HandModel};
use crate::perception::{ObjectGaussian, TablePlane};
use crate::planning::{PlanInputs, Planned};

/// `/perception/result`: what perception made of one frame, and what it was given (the frame
/// itself is the `/camera/points` message of the same time, every pixel in row order).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PerceptionRecord {
    /// The frame's columns.
    pub width: usize,
    /// The frame's rows.
    pub height: usize,
    /// The camera in the robot base when the frame was taken.
    pub camera_in_robot_base: Isometry3<f64>,
    /// The table plane.
    pub plane: TablePlane,
    /// The objects.
    pub objects: Vec<ObjectGaussian>,
}

/// What a plan chose, for `/grasp/planning`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PlanOutcome {
    /// The chosen grasp.
    pub params: GraspParams,
    /// Its cost.
    pub cost: f64,
    /// Candidates ranked.
    pub ranked: usize,
}

/// `/grasp/planning`: one plan's inputs and its outcome, what `rosie replay` plans again from.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PlanningRecord {
    /// What the planner was given.
    pub inputs: PlanInputs,
    /// What it chose, or why it could not.
    pub outcome: Result<PlanOutcome, String>,
}

/// `/head/state`: the pan-tilt head.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct HeadSample {
    /// Pan (rad), positive left.
    pub pan: f64,
    /// Tilt (rad), positive down.
    pub tilt: f64,
    /// Either axis still on its way.
    pub moving: bool,
}

/// How often [`RobotLog::watch`] samples the head and the frame tree: 50 Hz, as the head's own
/// state updates and ten times as often as a person can follow in Foxglove.
pub const WATCH_PERIOD: Duration = Duration::from_millis(20);

/// The frames `/tf` carries, each with its parent, as the robot's [`FrameTree`] links them.
const LINKS: [(FrameId, FrameId); 10] = [
    (FrameId::ArmBase, FrameId::RobotBase),
    (FrameId::Flange, FrameId::ArmBase),
    (FrameId::Palm, FrameId::Flange),
    (FrameId::Fingertip(Finger::Thumb), FrameId::Palm),
    (FrameId::Fingertip(Finger::Fore), FrameId::Palm),
    (FrameId::Fingertip(Finger::Middle), FrameId::Palm),
    (FrameId::Fingertip(Finger::Ring), FrameId::Palm),
    (FrameId::PanTiltBase, FrameId::RobotBase),
    (FrameId::PanTiltHead, FrameId::PanTiltBase),
    (FrameId::Camera, FrameId::PanTiltHead),
];

/// A frame's id in the log: its name in snake case.
pub fn frame_name(f: FrameId) -> String {
    match f {
        FrameId::World => "world".into(),
        FrameId::RobotBase => ROBOT_BASE.into(),
        FrameId::ArmBase => "arm_base".into(),
        FrameId::Flange => "flange".into(),
        FrameId::Palm => PALM.into(),
        FrameId::Fingertip(finger) => format!("fingertip_{}", finger.name().to_lowercase()),
        FrameId::PanTiltBase => "pan_tilt_base".into(),
        FrameId::PanTiltHead => "pan_tilt_head".into(),
        FrameId::Camera => CAMERA.into(),
    }
}

/// The name of the attachment holding the robot's model (what replay plans with).
pub const MODEL_ATTACHMENT: &str = "robot_model.json";

/// Frame id of the robot base.
pub const ROBOT_BASE: &str = "robot_base";
/// Frame id of the camera (the SR4000's optical frame).
pub const CAMERA: &str = "camera";
/// Frame id of the palm.
pub const PALM: &str = "palm";
/// Frame id of the chosen grasp's palm pose (a goal: where the palm is to go).
pub const GRASP_GOAL: &str = "grasp_goal";

/// The robot's channels of one mission log.
#[derive(Debug, Clone)]
pub struct RobotLog {
    /// `/camera/points`: every frame perception used, in the camera frame.
    pub points: Channel<Protobuf<PointCloud>>,
    /// `/perception/scene`: the table plane and the objects' Gaussians (2-sigma ellipsoids).
    pub perception: Channel<Protobuf<SceneUpdate>>,
    /// `/grasp/scene`: the ranked candidates (arrows along the approach) and the chosen hand
    /// pose with its ten model points.
    pub grasp: Channel<Protobuf<SceneUpdate>>,
    /// `/tf`: camera and palm in the robot base.
    pub frames: Channel<Protobuf<FrameTransform>>,
    /// `/perception/result`: perception's inputs besides the frame, and its result.
    pub seen: Channel<Json<PerceptionRecord>>,
    /// `/grasp/planning`: each plan's inputs and outcome.
    pub planning: Channel<Json<PlanningRecord>>,
    /// `/head/state`: the pan-tilt head at 50 Hz.
    pub head: Channel<Json<HeadSample>>,
}

impl RobotLog {
    /// The channels on `recorder`, and the robot's model (as the robot believes it) attached.
    pub fn new(recorder: &Recorder, model: &RobotModel) -> Result<Self, RecordError> {
        if let Ok(json) = serde_json::to_vec_pretty(model) {
            recorder.attach(MODEL_ATTACHMENT, "application/json", Duration::ZERO, json);
        }
        let schema = |name: &str| Schema::json(name, &serde_json::json!({ "type": "object" }));
        Ok(Self {
            seen: recorder.channel("/perception/result", schema("rosie.PerceptionResult"))?,
            planning: recorder.channel("/grasp/planning", schema("rosie.GraspPlanning"))?,
            head: recorder.channel("/head/state", schema("rosie.HeadState"))?,
            // Frames are few (one per look) but large: a short queue is plenty.
            points: recorder.channel_with_capacity(
                "/camera/points",
                Protobuf::<PointCloud>::schema(),
                64,
            )?,
            perception: recorder.channel("/perception/scene", Protobuf::<SceneUpdate>::schema())?,
            grasp: recorder.channel("/grasp/scene", Protobuf::<SceneUpdate>::schema())?,
            frames: recorder.channel("/tf", Protobuf::<FrameTransform>::schema())?,
        })
    }

    /// Record a frame, the camera's pose and what perception made of them.
    pub fn perception(
        &self,
        frame: &RangeFrame,
        camera_in_robot_base: &Isometry3<f64>,
        plane: &TablePlane,
        objects: &[ObjectGaussian],
    ) {
        let at = frame.stamp;
        let stamp = timestamp(self.points.unix_ns(at));
        self.frames.log(
            at,
            transform(stamp, ROBOT_BASE, CAMERA, camera_in_robot_base),
        );
        self.points.log(at, point_cloud(stamp, frame));
        self.perception.log(
            at,
            perception_scene(stamp, plane, camera_in_robot_base, objects),
        );
        self.seen.log(
            at,
            PerceptionRecord {
                width: frame.width,
                height: frame.height,
                camera_in_robot_base: *camera_in_robot_base,
                plane: *plane,
                objects: objects.to_vec(),
            },
        );
    }

    /// Record a plan's inputs and outcome (at `at` on the run's clock), and when it found a
    /// grasp its candidates and the chosen pose.
    pub fn planning(&self, at: Duration, inputs: PlanInputs, result: Result<&Planned, &String>) {
        let outcome = match result {
            Ok(p) => {
                let stamp = timestamp(self.grasp.unix_ns(at));
                self.frames.log(
                    at,
                    transform(
                        stamp,
                        ROBOT_BASE,
                        GRASP_GOAL,
                        &p.plan.chosen.palm_in_robot_base,
                    ),
                );
                self.grasp.log(at, grasp_scene(stamp, &p.plan, &p.hand));
                Ok(PlanOutcome {
                    params: p.plan.chosen.params,
                    cost: p.plan.chosen.terms.total,
                    ranked: p.plan.candidates.len(),
                })
            }
            Err(e) => Err(e.clone()),
        };
        self.planning.log(at, PlanningRecord { inputs, outcome });
    }

    /// Sample the head and the whole frame tree every [`WATCH_PERIOD`] of the run's clock, for as
    /// long as the returned future is polled (the program spawns it beside the tree and drops it
    /// with the run). It only reads the devices' latest states, as the skills do.
    pub async fn watch(self, robot: Arc<Robot>) {
        let mut next = robot.clock.now();
        loop {
            robot.clock.sleep_until(next).await;
            next = next.saturating_add(WATCH_PERIOD);
            let at = robot.clock.now();
            let (Ok(head), Ok(hand)) = (robot.pan_tilt.state(), robot.hand.state()) else {
                continue;
            };
            self.head.log(
                at,
                HeadSample {
                    pan: head.pan,
                    tilt: head.tilt,
                    moving: head.moving,
                },
            );
            let progress = robot.arm.handle().progress();
            if progress.stamp.is_zero() {
                continue;
            }
            let tree = robot
                .model
                .frame_tree(&progress.joints, &hand.joints, head.pan, head.tilt);
            let stamp = timestamp(self.frames.unix_ns(at));
            for (child, parent) in LINKS {
                if let Ok(pose) = tree.frame_in(child, parent) {
                    self.frames.log(
                        at,
                        transform(stamp, &frame_name(parent), &frame_name(child), &pose),
                    );
                }
            }
        }
    }
}

/// A recorded frame back as the camera gave it: `/camera/points` holds every pixel in row
/// order (NaN where there was no return), and its record the frame's size. `None` when the
/// two do not fit together.
pub fn frame_from(
    cloud: &PointCloud,
    record: &PerceptionRecord,
    stamp: Duration,
) -> Option<RangeFrame> {
    let n = record.width.checked_mul(record.height)?;
    let stride = cloud.point_stride as usize;
    if stride != 20 || cloud.data.len() != n.checked_mul(stride)? {
        return None;
    }
    let mut points = Vec::with_capacity(n);
    let mut amplitude = Vec::with_capacity(n);
    let mut confidence = Vec::with_capacity(n);
    for px in cloud.data.chunks_exact(stride) {
        let f =
            |k: usize| f32::from_le_bytes([px[4 * k], px[4 * k + 1], px[4 * k + 2], px[4 * k + 3]]);
        points.push([f(0), f(1), f(2)]);
        amplitude.push(f(3));
        confidence.push(f(4));
    }
    Some(RangeFrame {
        stamp,
        width: record.width,
        height: record.height,
        points,
        amplitude,
        confidence,
    })
}

fn timestamp(ns: u64) -> Option<Timestamp> {
    Timestamp::new_checked(
        u32::try_from(ns / 1_000_000_000).unwrap_or(u32::MAX),
        (ns % 1_000_000_000) as u32,
    )
}

fn vector(v: &Vector3<f64>) -> Option<FoxVector3> {
    Some(FoxVector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    })
}

fn quaternion(q: &UnitQuaternion<f64>) -> Option<Quaternion> {
    Some(Quaternion {
        x: q.i,
        y: q.j,
        z: q.k,
        w: q.w,
    })
}

fn pose(p: &Isometry3<f64>) -> Option<Pose> {
    Some(Pose {
        position: vector(&p.translation.vector),
        orientation: quaternion(&p.rotation),
    })
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Option<Color> {
    Some(Color { r, g, b, a })
}

fn transform(
    stamp: Option<Timestamp>,
    parent: &str,
    child: &str,
    child_in_parent: &Isometry3<f64>,
) -> FrameTransform {
    FrameTransform {
        timestamp: stamp,
        parent_frame_id: parent.into(),
        child_frame_id: child.into(),
        translation: vector(&child_in_parent.translation.vector),
        rotation: quaternion(&child_in_parent.rotation),
    }
}

/// Every pixel of the frame as x, y, z, amplitude, confidence (f32 each), in the camera frame,
/// row by row: NaN where there was no return (Foxglove draws none there), so the frame can be
/// rebuilt as it was ([`frame_from`]).
fn point_cloud(stamp: Option<Timestamp>, frame: &RangeFrame) -> PointCloud {
    const STRIDE: usize = 20;
    let mut data = Vec::with_capacity(frame.points.len() * STRIDE);
    for (i, p) in frame.points.iter().enumerate() {
        for v in [
            p[0],
            p[1],
            p[2],
            frame.amplitude.get(i).copied().unwrap_or(0.0),
            frame.confidence.get(i).copied().unwrap_or(0.0),
        ] {
            data.extend_from_slice(&v.to_le_bytes());
        }
    }
    let field = |name: &str, offset: u32| PackedElementField {
        name: name.into(),
        offset,
        r#type: NumericType::Float32 as i32,
    };
    PointCloud {
        timestamp: stamp,
        frame_id: CAMERA.into(),
        pose: pose(&Isometry3::identity()),
        point_stride: STRIDE as u32,
        fields: vec![
            field("x", 0),
            field("y", 4),
            field("z", 8),
            field("amplitude", 12),
            field("confidence", 16),
        ],
        data: data.into(),
    }
}

/// An entity in the robot base frame, replacing the one of the same id.
fn entity(stamp: Option<Timestamp>, id: String) -> SceneEntity {
    SceneEntity {
        timestamp: stamp,
        frame_id: ROBOT_BASE.into(),
        id,
        frame_locked: true,
        ..Default::default()
    }
}

/// The Gaussian as an ellipsoid of two standard deviations a side, along its principal axes.
fn ellipsoid(o: &ObjectGaussian) -> SpherePrimitive {
    let e = nalgebra::SymmetricEigen::new(o.covariance);
    let mut axes: Matrix3<f64> = e.eigenvectors;
    if axes.determinant() < 0.0 {
        axes.column_mut(2).neg_mut();
    }
    let rotation =
        UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(axes));
    let size = e.eigenvalues.map(|v| 4.0 * v.max(0.0).sqrt());
    SpherePrimitive {
        pose: Some(Pose {
            position: vector(&o.mean),
            orientation: quaternion(&rotation),
        }),
        size: vector(&size),
        color: color(0.2, 0.6, 1.0, 0.5),
    }
}

fn perception_scene(
    stamp: Option<Timestamp>,
    plane: &TablePlane,
    camera_in_robot_base: &Isometry3<f64>,
    objects: &[ObjectGaussian],
) -> SceneUpdate {
    let mut entities = Vec::with_capacity(objects.len() + 1);
    // The plane as a thin 1.2 m square under the camera's view, centred below the camera.
    let c = camera_in_robot_base.translation.vector;
    let centre = Vector3::new(c.x + 0.6, c.y, 0.0);
    let centre = centre - plane.normal * plane.height(&centre);
    let tilt = UnitQuaternion::rotation_between(&Vector3::z(), &plane.normal)
        .unwrap_or_else(UnitQuaternion::identity);
    let mut table = entity(stamp, "table".into());
    table.cubes.push(CubePrimitive {
        pose: Some(Pose {
            position: vector(&centre),
            orientation: quaternion(&tilt),
        }),
        size: vector(&Vector3::new(1.2, 1.2, 0.002)),
        color: color(0.6, 0.5, 0.4, 0.4),
    });
    entities.push(table);
    for (k, o) in objects.iter().enumerate() {
        let mut e = entity(stamp, format!("object/{k}"));
        e.spheres.push(ellipsoid(o));
        e.texts.push(TextPrimitive {
            pose: Some(Pose {
                position: vector(&(o.mean + Vector3::new(0.0, 0.0, 0.12))),
                orientation: quaternion(&UnitQuaternion::identity()),
            }),
            billboard: true,
            font_size: 14.0,
            scale_invariant: true,
            color: color(1.0, 1.0, 1.0, 1.0),
            text: format!("#{k} ({} points)", o.count),
        });
        entities.push(e);
    }
    SceneUpdate {
        // The previous look's objects go; this look's replace them.
        deletions: vec![rosie_record::messages::SceneEntityDeletion {
            timestamp: stamp,
            r#type: rosie_record::messages::scene_entity_deletion::Type::All as i32,
            id: String::new(),
        }],
        entities,
    }
}

fn grasp_scene(stamp: Option<Timestamp>, plan: &GraspPlan, hand: &HandModel) -> SceneUpdate {
    let mut candidates = entity(stamp, "grasp/candidates".into());
    let n = plan.candidates.len().max(1) as f64;
    for (rank, c) in plan.candidates.iter().enumerate() {
        // An arrow from the hand centre back along the approach (the palm's z points at the
        // object); green for the chosen, red for refused by the reach check, grey unchecked.
        let approach = c.palm_in_robot_base.rotation * Vector3::z();
        let shaft = 0.06;
        let start = c.hand_centre - approach * (shaft + 0.02);
        let rotation = UnitQuaternion::rotation_between(&Vector3::x(), &approach)
            .unwrap_or_else(UnitQuaternion::identity);
        let fade = 1.0 - 0.7 * rank as f64 / n;
        let col = match c.reachable {
            Some(true) if c.params == plan.chosen.params => color(0.1, 0.9, 0.2, 1.0),
            Some(false) => color(0.9, 0.2, 0.1, 0.6 * fade),
            _ => color(0.7, 0.7, 0.7, 0.5 * fade),
        };
        candidates.arrows.push(ArrowPrimitive {
            pose: Some(Pose {
                position: vector(&start),
                orientation: quaternion(&rotation),
            }),
            shaft_length: shaft,
            shaft_diameter: 0.004,
            head_length: 0.015,
            head_diameter: 0.01,
            color: col,
        });
    }
    let mut chosen = entity(stamp, "grasp/chosen".into());
    let palm = &plan.chosen.palm_in_robot_base;
    for h in &hand.points {
        let p = palm * Point3::from(h + hand.centre_in_palm);
        chosen.spheres.push(SpherePrimitive {
            pose: Some(Pose {
                position: vector(&p.coords),
                orientation: quaternion(&UnitQuaternion::identity()),
            }),
            size: vector(&Vector3::repeat(0.012)),
            color: color(1.0, 0.8, 0.1, 0.9),
        });
    }
    chosen.texts.push(TextPrimitive {
        pose: Some(Pose {
            position: vector(&(plan.chosen.hand_centre + Vector3::new(0.0, 0.0, 0.15))),
            orientation: quaternion(&UnitQuaternion::identity()),
        }),
        billboard: true,
        font_size: 14.0,
        scale_invariant: true,
        color: color(1.0, 1.0, 1.0, 1.0),
        text: format!(
            "alpha {:.2} beta {:+.2} delta {:.3} cost {:.1}",
            plan.chosen.params.alpha,
            plan.chosen.params.beta,
            plan.chosen.params.delta,
            plan.chosen.terms.total
        ),
    });
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![candidates, chosen],
    }
}
