//! The hardware interfaces of the robot, shared by the real backends and the simulator.
//!
//! Skills talk to the robot only through the traits here, so the same skill code runs against
//! the real KUKA LWR-4 / DLR-HIT hand / PW-070 / SR4000 and against `rosie-sim`:
//!
//! - [`Arm`]: one 2 ms FRI cycle at a time (`read` the measurement, `write` the joint command with
//!   stiffness and damping); synchronous, because on the robot it runs in a real-time thread paced
//!   by the controller's datagrams ([`arm_loop`]), not on tokio. [`Lwr4`] is the kinematic model (forward kinematics, 6x7 Jacobian) and
//!   [`ArmLimits`] the controller's limits; [`ik`] is the arm's one inverse kinematics, shared by
//!   the motion controller, the grasp planner's reach query and the simulator's scripts.
//! - [`Hand`], [`PanTilt`], [`RangeCamera`]: slow devices with async-friendly methods returning
//!   boxed `Send` futures ([`DriverFuture`]), so they are object-safe and a behaviour-tree leaf can
//!   await (and be cancelled while awaiting) a finger closing, a head moving or a frame arriving.
//! - [`frames`]: the named frames of the robot ([`FrameTree`](frames::FrameTree)), built from
//!   joint states by the [`RobotModel`](frames::RobotModel) with its calibration offsets.
//! - [`arm_loop`]: the thread (or the simulator's step) that runs the arm's 2 ms cycle.
//! - Time: every device stamps and waits on the run's one [`rosie_time::Clock`] (tokio's on the
//!   robot, the virtual clock in the simulator), so a simulated mission runs as fast as the CPU
//!   allows and every stamp is on the same epoch.
//!
//! Faults are [`DriverError`] values, never panics. Every value that may be put on a blackboard
//! or logged derives serde's `Serialize`/`Deserialize`.
//!
//! # Layout
//!
//! Every public item has one path. The devices, their values and the arm and hand kinematics are
//! at the root. Three areas are modules because a user takes them as a unit and their names
//! would crowd the root: [`ik`] (the solver, its weights, limits and the reach query),
//! [`arm_loop`] (pacing, the cycle trait, the loop handle and its jitter report) and [`frames`]
//! (frame ids, the frame tree, the robot model and its calibration).

#![warn(missing_docs)]

mod arm;
pub mod arm_loop;
pub mod body;
mod camera;
mod error;
pub mod frames;
mod hand;
mod hand_kinematics;
pub mod ik;
mod lwr4;
mod pan_tilt;

pub use arm::{Arm, ArmState, JointCommand, JointVector};
pub use camera::{CameraIntrinsics, RangeCamera, RangeFrame};
pub use error::{DriverError, DriverFuture};
pub use hand::{Finger, FingerJoints, Hand, HandCommand, HandJoints, HandLimits, HandState};
pub use hand_kinematics::{FingerChain, HandKinematics};
pub use lwr4::{ArmLimits, ChainFrames, JOINTS, Jacobian, Lwr4, pose_error};
pub use pan_tilt::{PanTilt, PanTiltLimits, PanTiltState};

/// The FRI cycle: the arm takes one joint command every 2 ms (500 Hz).
pub const ARM_CYCLE: std::time::Duration = std::time::Duration::from_millis(2);
