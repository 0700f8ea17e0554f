//! The robot's channels in a mission log, beside the data they carry: what the camera saw, the
//! table and the Gaussians perception made of it, the grasp candidates and the chosen hand pose
//! with its ten model points, the frames they are in — Foxglove's well-known schemas, so its 3-D
//! panel draws them without plugins. The arm's 500 Hz channels are the motion loop's
//! ([`crate::motion::ArmTap`]).
//!
//! Every frame id here is one of [`FrameId`]'s names in snake case (`robot_base`, `camera`,
//! `palm`); `/tf` carries the camera and the chosen palm in the robot base as they change.

use std::time::Duration;

use nalgebra::{Isometry3, Matrix3, Point3, UnitQuaternion, Vector3};
use rosie_drivers::RangeFrame;
use rosie_record::messages::{
    ArrowPrimitive, Color, CubePrimitive, FrameTransform, PackedElementField, PointCloud, Pose,
    Quaternion, SceneEntity, SceneUpdate, SpherePrimitive, TextPrimitive, Timestamp,
    Vector3 as FoxVector3, packed_element_field::NumericType,
};
use rosie_record::{Channel, Protobuf, RecordError, Recorder};

use crate::grasp::{GraspPlan, HandModel};
use crate::perception::{ObjectGaussian, TablePlane};

/// Frame id of the robot base.
pub const ROBOT_BASE: &str = "robot_base";
/// Frame id of the camera (the SR4000's optical frame).
pub const CAMERA: &str = "camera";
/// Frame id of the chosen grasp's palm.
pub const PALM: &str = "palm";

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
}

impl RobotLog {
    /// The channels on `recorder`.
    pub fn new(recorder: &Recorder) -> Result<Self, RecordError> {
        Ok(Self {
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
    }

    /// Record a plan: its candidates and the chosen pose (at `at` on the run's clock).
    pub fn grasp(&self, at: Duration, plan: &GraspPlan, hand: &HandModel) {
        let stamp = timestamp(self.grasp.unix_ns(at));
        self.frames.log(
            at,
            transform(stamp, ROBOT_BASE, PALM, &plan.chosen.palm_in_robot_base),
        );
        self.grasp.log(at, grasp_scene(stamp, plan, hand));
    }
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

/// The frame's valid points as x, y, z, amplitude, confidence (f32 each), in the camera frame.
fn point_cloud(stamp: Option<Timestamp>, frame: &RangeFrame) -> PointCloud {
    const STRIDE: usize = 20;
    let valid = frame.valid_count();
    let mut data = Vec::with_capacity(valid * STRIDE);
    for (i, p) in frame.points.iter().enumerate() {
        if !(p[0].is_finite() && p[1].is_finite() && p[2].is_finite()) {
            continue;
        }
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
