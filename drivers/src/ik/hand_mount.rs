//! Where the hand is on the arm and where the arm is in the world: the two fixed transforms
//! between a hand goal in the world and the flange pose the arm's kinematics solve for.

use nalgebra::Isometry3;
use serde::{Deserialize, Serialize};

use super::error::{IkError, finite};
use crate::frames::RobotModel;
use crate::lwr4::ChainFrames;

/// The arm's base in the world and the hand (palm frame) on the flange.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HandMount {
    /// Arm base (below joint 1) in the world.
    pub arm_base_in_world: Isometry3<f64>,
    /// Palm frame in the flange frame: the frame the goal pose is given for.
    pub palm_in_flange: Isometry3<f64>,
}

impl HandMount {
    /// The mount the robot believes in (nominal calibration).
    pub fn from_robot(model: &RobotModel) -> Self {
        Self {
            arm_base_in_world: model.arm_base_in_world(),
            palm_in_flange: model.palm_in_flange,
        }
    }

    /// An [`IkError::NotFinite`] if either transform has a NaN or infinite component.
    pub fn validate(&self) -> Result<(), IkError> {
        finite("arm base", self.arm_base_in_world.translation.vector.iter())?;
        finite(
            "arm base rotation",
            self.arm_base_in_world.rotation.coords.iter(),
        )?;
        finite("hand offset", self.palm_in_flange.translation.vector.iter())?;
        finite("hand rotation", self.palm_in_flange.rotation.coords.iter())
    }

    /// The hand pose in the world for these chain frames.
    pub fn hand(&self, chain: &ChainFrames) -> Isometry3<f64> {
        self.arm_base_in_world * chain.flange * self.palm_in_flange
    }
}
