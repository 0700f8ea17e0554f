//! A grasp plan as `PlanGrasp` makes it — the optimiser with the arm's reach check — from inputs
//! that a mission log records, so `rosie replay` can plan again on a recorded run with the
//! current code and say where the result differs.

use rosie_drivers::frames::RobotModel;
use rosie_drivers::{HandJoints, JointVector};
use serde::{Deserialize, Serialize};

use crate::arm_reach::ArmReachability;
use crate::grasp::{Contact, GraspPlan, GraspPlanner, HandModel, Relevance, SearchMode};
use crate::nodes::GraspChoice;
use crate::perception::ObjectGaussian;

/// Everything a plan depends on besides the robot's model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanInputs {
    /// The arm's measured joints when planning began (the reach check's seed).
    pub q: JointVector,
    /// The hand's measured joints.
    pub hand: HandJoints,
    /// Table height under the target (m).
    pub table_z: f64,
    /// The target, completed down to the table.
    pub target: ObjectGaussian,
    /// The other objects, completed down to the table.
    pub obstacles: Vec<ObjectGaussian>,
    /// Contacts felt on earlier approaches.
    pub contacts: Vec<Contact>,
    /// Which neighbours count.
    pub relevance: Relevance,
}

/// A plan and what it was made with.
#[derive(Debug, Clone)]
pub struct Planned {
    /// The choice `PlanGrasp` outputs.
    pub choice: GraspChoice,
    /// The whole plan: every ranked candidate.
    pub plan: GraspPlan,
    /// The hand model it used.
    pub hand: HandModel,
}

/// Plan a grasp as `PlanGrasp` does: the seed's first-minimum search, or the whole grid once a
/// touch has shown the perceived objects wrong; the first candidate whose approach the arm's
/// controller completes in preview.
pub fn plan(model: &RobotModel, inputs: &PlanInputs) -> Result<Planned, String> {
    let reach = ArmReachability::new(model)
        .map_err(|e| e.to_string())?
        .with_seed(inputs.q)
        .with_hand(inputs.hand)
        .with_scene(inputs.table_z, &inputs.target, &inputs.obstacles)
        .map_err(|e| e.to_string())?;
    // The seed's search takes the first local minimum. Once a touch has shown the perceived
    // objects to be wrong near it, every minimum of the grid is ranked, so a replan can turn to
    // another grasp rather than the same one at a higher cost.
    let mut planner = GraspPlanner::default();
    planner.config.relevance = inputs.relevance;
    if !inputs.contacts.is_empty() {
        planner.config.mode = SearchMode::Global;
    }
    let plan = planner
        .plan(
            &inputs.target,
            &inputs.obstacles,
            &inputs.contacts,
            inputs.table_z,
            &reach,
        )
        .map_err(|e| e.to_string())?;
    // The approach the reach check accepted for the chosen grasp, as it previewed it.
    let approach = reach
        .approach(&plan.chosen.palm_in_robot_base)
        .ok_or("the chosen grasp's approach is no longer reachable")?;
    let choice = GraspChoice {
        ranked: plan.candidates.len(),
        chosen: plan.chosen.clone(),
        approach,
        contacts: inputs.contacts.clone(),
    };
    Ok(Planned {
        choice,
        plan,
        hand: planner.config.hand,
    })
}
