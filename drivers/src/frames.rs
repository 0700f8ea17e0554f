//! The robot's frame tree: world, robot base, arm base, flange, palm, fingertips, pan-tilt base
//! and head, camera; each mount with a calibration offset.
//!
//! A small error in the camera's mount (a degree or two) moves every perceived object by
//! centimetres, so the calibration offsets are explicit: `child_in_parent = nominal * offset`.
//!
//! **Naming.** Every transform is named `a_in_b`: the pose of frame `a` expressed in frame `b`,
//! which maps coordinates in `a` to coordinates in `b`. Products then chain by touching names —
//! `palm_in_world = flange_in_world * palm_in_flange` — and a wrong product looks wrong
//! (`palm_in_flange * flange_in_world` has mismatched inner names). The inverse of `a_in_b` is
//! `b_in_a`.
//! [`RobotModel`] holds the mounts and offsets and builds the tree from joint states; the
//! simulator gives the true world a slightly different model than the one the robot believes.

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::arm::JointVector;
use crate::body::LinkRadii;
use crate::hand::{Finger, HandJoints};
use crate::hand_kinematics::HandKinematics;
use crate::lwr4::Lwr4;

/// A named frame of the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrameId {
    /// The fixed world frame (z up, the floor at z = 0); the root of the tree, every `pose` of a
    /// thing in the world is expressed in it.
    World,
    /// The mobile platform, child of [`FrameId::World`] (x forward, z up); the arm and the
    /// pan-tilt unit are mounted on it.
    RobotBase,
    /// The LWR-4's base, below joint 1, child of [`FrameId::RobotBase`] through the calibrated arm
    /// mount; the arm's kinematics are expressed in it.
    ArmBase,
    /// The arm's flange (tool plate), child of [`FrameId::ArmBase`], posed by the arm's forward
    /// kinematics.
    Flange,
    /// The hand's palm frame (see [`HandKinematics`]: origin at the centre of the palm
    /// surface, z along the approach), child of [`FrameId::Flange`].
    Palm,
    /// The tip of one finger, child of [`FrameId::Palm`]: a pure translation (palm axes) to the
    /// end of the finger's distal segment at the current hand joints.
    Fingertip(Finger),
    /// The pan-tilt unit's base on its pan axis, child of [`FrameId::RobotBase`] through the
    /// calibrated mount.
    PanTiltBase,
    /// The pan-tilt head (x forward, z up at zero pan and tilt), child of
    /// [`FrameId::PanTiltBase`]: pan about z, then tilt about y at the tilt height.
    PanTiltHead,
    /// The camera's optical frame (z forward, x right, y down).
    Camera,
}

/// A frame lookup that failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrameError {
    /// The frame (or one of its ancestors) has no entry in the tree.
    #[error("frame {0:?} is not in the tree")]
    Unknown(FrameId),
    /// Following parents from this frame never reaches the root.
    #[error("frame {0:?} has a parent cycle")]
    Cycle(FrameId),
}

/// One edge of the tree.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrameEntry {
    /// The frame this entry poses (the child end of the edge).
    pub frame: FrameId,
    /// The frame it is expressed in; `None` only for the root, [`FrameId::World`].
    pub parent: Option<FrameId>,
    /// Nominal pose of the frame in its parent (`frame_in_parent` before calibration).
    pub nominal_in_parent: Isometry3<f64>,
    /// Calibration offset applied after the nominal pose (`frame_in_parent = nominal_in_parent *
    /// calibration`, so it is expressed in the nominal frame); identity when uncalibrated.
    pub calibration: Isometry3<f64>,
}

/// A tree of frames. Small (a dozen frames), so a vector is the right container.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FrameTree {
    /// One entry per frame, in insertion order; a frame appears at most once.
    pub entries: Vec<FrameEntry>,
}

impl FrameTree {
    /// Add or replace a frame.
    pub fn set(&mut self, frame: FrameId, parent: Option<FrameId>, in_parent: Isometry3<f64>) {
        self.set_calibrated(frame, parent, in_parent, Isometry3::identity());
    }

    /// Add or replace a frame with a calibration offset.
    pub fn set_calibrated(
        &mut self,
        frame: FrameId,
        parent: Option<FrameId>,
        in_parent: Isometry3<f64>,
        calibration: Isometry3<f64>,
    ) {
        let entry = FrameEntry {
            frame,
            parent,
            nominal_in_parent: in_parent,
            calibration,
        };
        match self.entries.iter_mut().find(|e| e.frame == frame) {
            Some(e) => *e = entry,
            None => self.entries.push(entry),
        }
    }

    fn entry(&self, frame: FrameId) -> Result<&FrameEntry, FrameError> {
        self.entries
            .iter()
            .find(|e| e.frame == frame)
            .ok_or(FrameError::Unknown(frame))
    }

    /// `frame_in_world`: the pose of `frame` in the root (world) frame.
    pub fn in_world(&self, frame: FrameId) -> Result<Isometry3<f64>, FrameError> {
        let mut t = Isometry3::identity();
        let mut cur = Some(frame);
        let mut hops = 0;
        while let Some(f) = cur {
            let e = self.entry(f)?;
            t = e.nominal_in_parent * e.calibration * t;
            cur = e.parent;
            hops += 1;
            if hops > self.entries.len() {
                return Err(FrameError::Cycle(frame));
            }
        }
        Ok(t)
    }

    /// `frame_in_reference`: the pose of `frame` in `reference`, which maps coordinates in
    /// `frame` to coordinates in `reference` (`tree.frame_in(Camera, RobotBase)` is the camera
    /// in the robot base).
    pub fn frame_in(
        &self,
        frame: FrameId,
        reference: FrameId,
    ) -> Result<Isometry3<f64>, FrameError> {
        Ok(self.in_world(reference)?.inverse() * self.in_world(frame)?)
    }
}

/// Calibration offsets of the robot's mounts (identity = nominal).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct Calibration {
    /// Offset of the arm base from its nominal mount, in the nominal arm-base frame.
    pub arm_base: Isometry3<f64>,
    /// Offset of the pan-tilt base from its nominal mount, in the nominal pan-tilt base frame.
    pub pan_tilt_base: Isometry3<f64>,
    /// Offset of the camera's optical frame from its nominal mount on the head, in the nominal
    /// optical frame (z forward, x right, y down). A degree here moves perceived objects by
    /// centimetres.
    pub camera: Isometry3<f64>,
}

impl Calibration {
    /// `self` followed by `error` on every mount: what the world is when the robot believes
    /// `self`.
    pub fn perturbed(&self, error: &Calibration) -> Calibration {
        Calibration {
            arm_base: self.arm_base * error.arm_base,
            pan_tilt_base: self.pan_tilt_base * error.pan_tilt_base,
            camera: self.camera * error.camera,
        }
    }
}

/// The robot's geometry: where the arm, hand and head are mounted, and the kinematic models.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RobotModel {
    /// Robot base in the world.
    #[serde(alias = "world_to_base")]
    pub robot_base_in_world: Isometry3<f64>,
    /// Arm base (below joint 1) in the robot base.
    #[serde(alias = "base_to_arm")]
    pub arm_base_in_robot_base: Isometry3<f64>,
    /// Palm frame in the flange frame.
    #[serde(alias = "flange_to_palm")]
    pub palm_in_flange: Isometry3<f64>,
    /// Pan-tilt base (pan axis) in the robot base.
    #[serde(alias = "base_to_pan_tilt")]
    pub pan_tilt_base_in_robot_base: Isometry3<f64>,
    /// Tilt axis above the pan axis (m).
    pub tilt_height: f64,
    /// Camera optical centre in the pan-tilt head frame (x forward, z up at zero pan and tilt).
    #[serde(alias = "head_to_camera")]
    pub camera_origin_in_head: Vector3<f64>,
    /// The arm's kinematic model (DH table and flange), giving `flange_in_arm_base`.
    pub arm: Lwr4,
    /// The hand's finger geometry in the palm frame, giving the fingertips.
    pub hand: HandKinematics,
    /// Radii of the arm's link capsules ([`RobotBody`](crate::body::RobotBody)).
    pub links: LinkRadii,
    /// Calibration offsets applied to the arm, pan-tilt and camera mounts.
    pub calibration: Calibration,
}

impl Default for RobotModel {
    fn default() -> Self {
        Self {
            robot_base_in_world: Isometry3::identity(),
            arm_base_in_robot_base: Isometry3::translation(0.05, -0.25, 0.80),
            palm_in_flange: Isometry3::translation(0.0, 0.0, 0.095),
            pan_tilt_base_in_robot_base: Isometry3::translation(0.05, 0.0, 1.40),
            tilt_height: 0.07,
            camera_origin_in_head: Vector3::new(0.03, 0.0, 0.06),
            arm: Lwr4::default(),
            hand: HandKinematics::default(),
            links: LinkRadii::default(),
            calibration: Calibration::default(),
        }
    }
}

/// The optical frame (z forward, x right, y down) in a body frame (x forward, z up): its columns
/// are the optical axes in body coordinates.
pub fn optical_in_body() -> UnitQuaternion<f64> {
    let m = Matrix3::new(0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, -1.0, 0.0);
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m))
}

impl RobotModel {
    /// The pan-tilt head frame in the pan-tilt base: pan about z, then tilt about y (positive
    /// tilt looks down).
    pub fn head_in_pan_tilt_base(&self, pan: f64, tilt: f64) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), pan),
        ) * Isometry3::from_parts(
            Translation3::new(0.0, 0.0, self.tilt_height),
            UnitQuaternion::from_axis_angle(&Vector3::y_axis(), tilt),
        )
    }

    /// The camera's optical frame in the head frame (before calibration).
    pub fn camera_in_head(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::from(self.camera_origin_in_head),
            optical_in_body(),
        )
    }

    /// The frame tree at these joint states.
    pub fn frame_tree(
        &self,
        arm_q: &JointVector,
        hand: &HandJoints,
        pan: f64,
        tilt: f64,
    ) -> FrameTree {
        use FrameId::*;
        let mut t = FrameTree::default();
        let c = &self.calibration;
        t.set(World, None, Isometry3::identity());
        t.set(RobotBase, Some(World), self.robot_base_in_world);
        t.set_calibrated(
            ArmBase,
            Some(RobotBase),
            self.arm_base_in_robot_base,
            c.arm_base,
        );
        t.set(Flange, Some(ArmBase), self.arm.forward(arm_q));
        t.set(Palm, Some(Flange), self.palm_in_flange);
        for (f, chain) in Finger::ALL.iter().zip(self.hand.fingers(hand)) {
            t.set(
                Fingertip(*f),
                Some(Palm),
                Isometry3::translation(chain.tip().x, chain.tip().y, chain.tip().z),
            );
        }
        t.set_calibrated(
            PanTiltBase,
            Some(RobotBase),
            self.pan_tilt_base_in_robot_base,
            c.pan_tilt_base,
        );
        t.set(
            PanTiltHead,
            Some(PanTiltBase),
            self.head_in_pan_tilt_base(pan, tilt),
        );
        t.set_calibrated(Camera, Some(PanTiltHead), self.camera_in_head(), c.camera);
        t
    }

    /// World pose of the arm base.
    pub fn arm_base_in_world(&self) -> Isometry3<f64> {
        self.robot_base_in_world * self.arm_base_in_robot_base * self.calibration.arm_base
    }

    /// World pose of the camera's optical frame.
    pub fn camera_in_world(&self, pan: f64, tilt: f64) -> Isometry3<f64> {
        self.robot_base_in_world
            * self.pan_tilt_base_in_robot_base
            * self.calibration.pan_tilt_base
            * self.head_in_pan_tilt_base(pan, tilt)
            * self.camera_in_head()
            * self.calibration.camera
    }
}
