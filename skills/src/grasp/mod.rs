//! Grasp pose optimisation (seed paper, section V): find the hand pose that encloses the target
//! Gaussian while keeping every point of the hand model away from every object.
//!
//! A grasp is three numbers ([`GraspParams`]): alpha (top or side), beta (rotation about the
//! table normal) and delta (distance from the hand centre to the object centre). [`cost`] is
//! eq. (1)-(3), (12)-(13) (density of each hand point under each relevant object, minus the
//! enclosure reward, plus the charge on delta); [`top_only`], [`top_delta_min`] and
//! [`obstacle_relevant`] are the table rule (9) and the obstacle test (10)-(11); the
//! [`GraspPlanner`] starts where the paper says and takes the first local minimum, or searches a
//! finer grid for comparison ([`SearchMode`]), and returns ranked candidates filtered by a
//! [`Reachability`] check that the motion code implements.
//!
//! Where the printed equations cannot be taken literally, the code says so at the spot: eq. (3)
//! has a sign slip (it is not a rotation for a side grasp at beta not a multiple of pi/2), and the
//! minimum over alpha in (7)/(12) is taken over the whole hand, not point by point.

mod cost;
mod error;
mod feasibility;
mod hand_model;
mod params;
mod relevance;
mod search;

pub use cost::{CostTerms, CostWeights, Density, MIN_VARIANCE, cost, hand_axes, hand_point};
pub use error::GraspError;
pub use hand_model::{HandModel, POINT_NAMES};
pub use params::{GraspParams, wrap_beta};
pub use relevance::{Relevance, obstacle_can_touch, obstacle_relevant, top_delta_min, top_only};
pub use search::{
    AnyPose, Candidate, Contact, GraspConfig, GraspPlan, GraspPlanner, Reachability, SearchMode,
};
