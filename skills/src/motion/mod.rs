//! Arm motion: the seed robot's vector-field controller and weighted damped-least-squares IK.
//!
//! The robot never plans a trajectory. A [`VectorField`](field::VectorField) says, at every
//! instant, which way the hand should move — drawn to the goal, pushed away from the table and
//! from every obstacle — and a weighted damped-least-squares IK ([`dls`]) turns that into joint
//! velocities, at 240 Hz, which are shaped to the controller's limits ([`limits`]) and integrated
//! into joint positions for the compliant arm every 2 ms ([`control_loop`]). Because the arm may
//! be pushed by a person or a contact at any moment, the controller simply keeps heading for the
//! goal from wherever the arm is.
//!
//! Skills do not compute joint commands: they hand a goal and repellers to the loop and read its
//! progress back ([`MotionHandle`](control_loop::MotionHandle)), through lock-free buffers
//! ([`channel`]). On the robot the loop runs on its own periodic thread with absolute deadlines
//! ([`realtime`]); in the simulator the same [`MotionDriver`](control_loop::MotionDriver) runs on
//! the virtual clock through `Simulation::set_arm_controller`. Where the field cannot go (the
//! elbow on the other branch, as in the folded start), a joint-space move ([`joint_move`]) takes
//! the arm to the ready posture first. [`reach`] answers the grasp
//! planner's question "can the hand get to this pose, and with which joints?".
//!
//! Frames: goals, repellers and progress are in the world frame; the arm's kinematics are in its
//! base frame, placed by [`HandMount`](body::HandMount).

pub mod body;
pub mod channel;
pub mod control_loop;
pub mod dls;
pub mod error;
pub mod field;
pub mod joint_move;
pub mod limits;
pub mod progress;
pub mod reach;
pub mod realtime;
pub mod weights;

pub use body::{ArmBody, HandMount};
pub use control_loop::{
    MotionConfig, MotionController, MotionDriver, MotionHandle, MotionTarget, motion_loop,
};
pub use dls::{DlsConfig, DlsSolution, JointRow, WeightedDls};
pub use error::MotionError;
pub use field::{Attractor, Influence, PlaneRepeller, SphereRepeller, VectorField};
pub use joint_move::JointGoal;
pub use limits::{JointMotionLimits, LimitFractions};
pub use progress::{MotionPhase, MotionProgress, MotionStatus, ProgressConfig};
pub use reach::{Reach, ReachConfig, ReachQuery};
pub use realtime::{JitterStats, PeriodicConfig, PeriodicThread, spawn_arm_loop};
pub use weights::{JointLimitWeighting, PreferredPosture, TaskWeights};
