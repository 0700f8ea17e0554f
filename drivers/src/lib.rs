//! The hardware interfaces of the robot, shared by the real backends and the simulator.
//!
//! Skills talk to the robot only through the traits here, so the same skill code runs against
//! the real KUKA LWR-4 / DLR-HIT hand / PW-070 / SR4000 and against `rosie-sim`:
//!
//! - [`Arm`]: one 2 ms FRI cycle at a time (`read` the measurement, `write` the joint command with
//!   stiffness and damping); synchronous, because on the robot it runs in a periodic real-time
//!   thread, not on tokio. [`Lwr4`] is the kinematic model (forward kinematics, 6x7 Jacobian) and
//!   [`ArmLimits`] the controller's limits; [`ik`] is the arm's one inverse kinematics, shared by
//!   the motion controller, the grasp planner's reach query and the simulator's scripts.
//! - [`Hand`], [`PanTilt`], [`RangeCamera`]: slow devices with async-friendly methods returning
//!   boxed `Send` futures ([`DriverFuture`]), so they are object-safe and a behaviour-tree leaf can
//!   await (and be cancelled while awaiting) a finger closing, a head moving or a frame arriving.
//! - [`FrameTree`] with [`RobotModel`]: the named frames of the robot, with calibration offsets.
//! - Time: every device stamps and waits on the run's one [`rosie_time::Clock`] (tokio's on the
//!   robot, the virtual clock in the simulator), so a simulated mission runs as fast as the CPU
//!   allows and every stamp is on the same epoch.
//!
//! Faults are [`DriverError`] values, never panics. Every value that may be put on a blackboard
//! or logged derives serde's `Serialize`/`Deserialize`.

pub mod arm;
pub mod arm_loop;
pub mod camera;
pub mod error;
pub mod frames;
pub mod hand;
pub mod hand_kinematics;
pub mod ik;
pub mod lwr4;
pub mod pan_tilt;

pub use arm::{Arm, ArmState, JointCommand, JointVector};
pub use camera::{CameraIntrinsics, RangeCamera, RangeFrame};
pub use error::{DriverError, DriverFuture};
pub use frames::{FrameError, FrameId, FrameTree, RobotModel};
pub use hand::{Finger, FingerJoints, Hand, HandCommand, HandJoints, HandLimits, HandState};
pub use hand_kinematics::{FingerChain, HandKinematics};
pub use lwr4::{ArmLimits, Lwr4};
pub use pan_tilt::{PanTilt, PanTiltLimits, PanTiltState};

/// The FRI cycle: the arm takes one joint command every 2 ms (500 Hz).
pub const ARM_CYCLE: std::time::Duration = std::time::Duration::from_millis(2);
