//! The grasp planner's reachability filter, answered by the arm's own inverse kinematics.
//!
//! The planner ranks grasps by cost and keeps the best one the arm can actually take (the
//! paper's "checks if the new desired position is reachable by the hand using a
//! position-inverse-kinematics algorithm"). The planner works in the robot base, where the
//! perceived Gaussians are; the motion code's reach query works in the world: this adapter is the
//! one place that joins the two.

use crate::grasp::Reachability;
use nalgebra::Isometry3;
use rosie_drivers::JointVector;
use rosie_drivers::frames::RobotModel;
use rosie_drivers::ik::{HandMount, IkError, ReachQuery};

/// Reachability of a palm pose for the robot's arm.
#[derive(Debug, Clone)]
pub struct ArmReachability {
    query: ReachQuery,
    robot_base_in_world: Isometry3<f64>,
    seed: Option<JointVector>,
}

impl ArmReachability {
    /// For the robot as modelled (its nominal calibration).
    pub fn new(model: &RobotModel) -> Result<Self, IkError> {
        Ok(ArmReachability {
            query: ReachQuery::new(model.arm.clone(), HandMount::from_robot(model))?,
            robot_base_in_world: model.robot_base_in_world,
            seed: None,
        })
    }

    /// Tries these joints first (the arm's current ones, so the answer stays near them).
    pub fn with_seed(mut self, q: JointVector) -> Self {
        self.seed = Some(q);
        self
    }
}

impl Reachability for ArmReachability {
    fn reach(&self, palm: &Isometry3<f64>) -> Option<JointVector> {
        let target = self.robot_base_in_world * palm;
        self.query.reach(&target, self.seed.as_ref()).ok()?.joints()
    }
}
