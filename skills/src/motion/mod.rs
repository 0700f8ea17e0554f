//! Arm motion: the seed robot's vector-field controller on the arm's weighted damped-least-squares
//! IK.
//!
//! The robot never plans a trajectory. A [`VectorField`] says, at every instant, which way the
//! hand should move — drawn to the goal, pushed away from the table and from every obstacle — and
//! the arm's weighted damped-least-squares IK ([`rosie_drivers::ik`]) turns that into joint
//! velocities at 240 Hz, which are shaped to the controller's limits
//! ([`rosie_drivers::ik::JointMotionLimits`]) and integrated into joint positions for the
//! compliant arm every 2 ms (the [`MotionController`]). Because the arm may be pushed by a person
//! or a contact at any moment, the controller simply keeps heading for the goal from wherever the
//! arm is.
//!
//! Skills do not compute joint commands: they hand a goal and repellers to the loop and read its
//! progress back ([`MotionHandle`]), through lock-free buffers. The loop's half,
//! [`MotionDriver`], is an [`ArmCycle`](rosie_drivers::arm_loop::ArmCycle): the arm backend runs
//! it, paced by the device on the robot and by the physics step in the simulator
//! ([`rosie_drivers::arm_loop`]). Where the field cannot go (the elbow on the other branch, as in
//! the folded start), a joint-space move ([`JointGoal`]) takes the arm to the ready posture first.
//!
//! The repellers act on the robot's own collision shapes ([`ArmBody`], from
//! [`rosie_drivers::body`]: link capsules, the palm box, the finger capsules in the measured
//! pre-shape), the shapes the simulator collides, each repeller on the kinds of part it names
//! ([`Influences`]: the table keeps the links 1 cm off and the hand 5 mm, a grasp's target spares
//! the palm and fingers).
//!
//! "Can the hand get there?" is answered by the controller itself: [`MotionPreview`] runs it
//! ahead of time from the arm's joints, on the same field, body and limits, and answers with what
//! it did, trying joint-space ways in (configurations from the arm's IK,
//! [`rosie_drivers::ik::ReachQuery`]) where the field alone stalls; the skill hands the controller
//! exactly the target it previewed. [`Pursuit`] previews again from wherever the real arm stalls.
//!
//! Frames: goals, repellers and progress are in the world frame; the arm's kinematics are in its
//! base frame, placed by [`HandMount`](rosie_drivers::ik::HandMount).

mod arm_tap;
mod body;
mod control_loop;
mod error;
mod field;
mod joint_move;
mod preview;
mod progress;
mod pursuit;
mod touch_guard;

pub use arm_tap::{ArmSample, ArmTap, FingerSample};
pub use body::{ArmBody, Witness, witness_to_plane, witness_to_point};
pub use control_loop::{
    ArmFault, IkStep, MotionConfig, MotionController, MotionDriver, MotionHandle, MotionTarget,
    motion_loop,
};
pub use error::MotionError;
pub use field::{
    Attractor, Contact, HAND_TABLE_MARGIN, Influence, Influences, MAX_COVER_SPHERES, MAX_REPELLERS,
    PlaneRepeller, Repulsion, SphereRepeller, TABLE_ON_ARM, TABLE_ON_HAND, VectorField,
};
pub use joint_move::JointGoal;
pub use preview::{JOINT_MOVE_LIFTS, MotionPreview, Preview, PreviewConfig, Shortfall};
pub use progress::{MotionPhase, MotionProgress, MotionStatus, ProgressConfig};
pub use pursuit::{Pursuit, PursuitState, patience};
pub use touch_guard::{FingerTouch, TouchGuard};
