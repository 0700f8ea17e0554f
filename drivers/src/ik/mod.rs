//! The arm's one inverse kinematics: weighted damped least squares on the LWR-4 model.
//!
//! Two users solve the same problem and share this code. The motion controller (skills) takes
//! one [`WeightedDls`] step per 240 Hz tick toward the hand velocity its vector field asks for;
//! the grasp planner's reachability filter and the simulator's scripted moves ask a
//! [`ReachQuery`], which iterates the same step to convergence from a few seeds. Both use the
//! same joint-limit weighting, preferred posture and limits less the driver's margin, so a pose
//! the query calls reachable is one the controller's IK can hold, and there is one solver to
//! tune and test. It lives beside the arm model ([`crate::Lwr4`]) because the simulator, which
//! cannot depend on the skills, needs it too.
//!
//! - [`WeightedDls`]: the weighted DLS step (a 7x7 Cholesky solve, no allocation), configured by
//!   [`DlsConfig`], with extra one-dimensional tasks as [`JointRow`]s.
//! - [`TaskWeights`], [`JointLimitWeighting`], [`PreferredPosture`]: task weights, joint-limit
//!   weighting, the preferred posture.
//! - [`JointMotionLimits`] (from [`LimitFractions`] of the hardware limits): the controller's
//!   velocity / acceleration shaping and the position band every answer stays inside.
//! - [`ReachQuery`]: "can the hand get to this pose, and with which joints?" ([`Reach`]).
//! - [`HandMount`]: the arm base in the world and the palm on the flange.
//!
//! Everything here works on fixed-size nalgebra types and never allocates, so it can run inside
//! the 2 ms control cycle.

mod dls;
mod error;
mod hand_mount;
mod motion_limits;
mod reach;
mod weights;

pub use dls::{DlsConfig, DlsSolution, JointRow, WeightedDls};
pub use error::IkError;
pub use hand_mount::HandMount;
pub use motion_limits::{JointMotionLimits, LimitFractions};
pub use reach::{Reach, ReachConfig, ReachQuery};
pub use weights::{JointLimitWeighting, PreferredPosture, TaskWeights};
