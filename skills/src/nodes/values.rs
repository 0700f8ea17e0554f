//! The values skills pass each other on the blackboard: typed, and serialisable so a mission log
//! records them as they were.

use nalgebra::{Isometry3, Vector3};
use rosie_drivers::{Finger, HandJoints, HandState};
use serde::{Deserialize, Serialize};

use crate::arm_reach::ApproachPlan;
use crate::grasp::{Candidate, Contact};
use crate::perception::{ObjectGaussian, PerceptionWarning, PlaneFit};

/// What one look at the table found (robot base frame).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TableView {
    /// The table plane and its fit.
    pub plane: PlaneFit,
    /// One Gaussian per object, in image order.
    pub objects: Vec<ObjectGaussian>,
    /// Where the camera was believed to be (its optical frame in the robot base).
    pub camera_in_robot_base: Isometry3<f64>,
    /// What in the result is probably wrong.
    pub warnings: Vec<PerceptionWarning>,
    /// Time of the frame on the run's clock (s).
    pub stamp: f64,
}

impl TableView {
    /// The table top's height under `p` (robot base frame, m).
    pub fn table_z_under(&self, p: &Vector3<f64>) -> f64 {
        self.plane.plane.z_at(p.x, p.y)
    }
}

/// The grasp chosen for a target, and how the arm gets there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraspChoice {
    /// The chosen grasp, its cost terms and its palm pose (robot base frame).
    pub chosen: Candidate,
    /// How many candidates the planner ranked, the chosen one among them.
    pub ranked: usize,
    /// The approach's two legs as previewed (world frame).
    pub approach: ApproachPlan,
    /// The contacts the plan was made around (robot base frame).
    pub contacts: Vec<Contact>,
}

/// Where a finger touched something during an approach.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Touch {
    /// The finger.
    pub finger: Finger,
    /// The fingertip's position at the crossing (robot base frame, m): the contact, as the
    /// planner takes it.
    pub point: Vector3<f64>,
    /// The torque change that crossed the threshold (Nm).
    pub torque: f64,
    /// Time of the crossing on the run's clock (s).
    pub stamp: f64,
}

impl Touch {
    /// The contact as the grasp planner takes it.
    pub fn contact(&self) -> Contact {
        Contact { point: self.point }
    }
}

/// A pinch as it closed: what the fingers read before and after, so the lift check can tell a
/// loaded finger from a sensor's zero offset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PinchRecord {
    /// The hand just before the pinch closed.
    pub before: HandState,
    /// The hand once it settled on the object.
    pub after: HandState,
    /// The grasp force it closed with (N).
    pub force: f64,
    /// The joints it closed toward: where the fingers end with nothing between them.
    pub target: HandJoints,
}
