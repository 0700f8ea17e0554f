//! The robot skills as behaviour-tree nodes, and the algorithms they use.
//!
//! Skills reach the robot only through the driver traits (`rosie-drivers`), so the same skill
//! runs on the real robot and in the simulator. The `rosie` binary builds a [`Robot`] from the
//! backend it chose and gives it to the tree's build as a resource; registering the skills needs
//! no robot, so `rosie schema` and `rosie validate` run anywhere.
//!
//! Every public item has one path: the skill nodes and the values they pass are in [`nodes`]; the
//! algorithms are in three areas, [`perception`] (a frame to a table plane and one Gaussian per
//! object), [`grasp`] (the grasp optimisation on those Gaussians) and [`motion`] (the
//! vector-field controller, whose cycle the backend's arm loop runs), each re-exporting its items
//! from private files; [`compute`] is where their heavy work runs; the robot bundle and the reach
//! adapter between grasp and motion are at the root.

#![warn(missing_docs)]

mod arm_reach;
pub mod compute;
pub mod grasp;
pub mod motion;
pub mod nodes;
pub mod perception;
pub mod planning;
pub mod recording;
mod robot;

pub use arm_reach::{
    APPROACH_DISTANCE, ApproachPlan, ArmReachability, OBSTACLE_ON_HAND, OBSTACLE_SIGMAS,
    approach_pose,
};
pub use robot::{ArmMotion, Robot};

use rosie_executive::Registry;

/// Registers every robot skill ([`nodes`]). Registration takes no robot: a skill's factory asks
/// the build for the [`Robot`] resource when a tree is instantiated.
pub fn register(registry: &mut Registry) -> Result<(), rosie_executive::DuplicateKind> {
    nodes::register(registry)
}
