//! The robot skills as behaviour-tree nodes, and the algorithms they use.
//!
//! Skills reach the robot only through the driver traits (`rosie-drivers`), so the same skill
//! runs on the real robot and in the simulator; the `rosie` binary wires the backend.

mod arm_reach;
pub mod grasp;
pub mod motion;
pub mod perception;

pub use arm_reach::ArmReachability;

use rosie_executive::Registry;

/// Registers every robot skill. Skills that need a robot take it from the backend the binary
/// wires; with none wired yet, only robot-independent nodes are added.
pub fn register(_registry: &mut Registry) {}
