//! `ClearView`: the arm and hand out of the camera's view, so the next look sees the table and
//! not the robot (the seed's step 1: "moves the hand and the arm out of the view of the sensors
//! in the head").
//!
//! The hand opens to the pinch's pre-shape, then the arm goes to the posture beside the table in
//! joint space, by the ready posture when its elbow is on the ready side (a direct joint move
//! from over the table to the folded posture swings the stretched arm through the view and
//! near the table). Known obstacles and the table, when a view is given, are kept clear.

use std::sync::Arc;
use std::time::Duration;

use rosie_drivers::{HandCommand, HandJoints, JointVector};
use rosie_executive::{
    ActionFuture, ActionHandle, AsyncAction, Category, Input, NodeError, NodeKind, PortSpec,
    Status, TickCtx,
};

use crate::Robot;
use crate::motion::{JointGoal, MotionStatus, VectorField};
use crate::perception::ObjectGaussian;

use super::arm_legs::{POLL, hand_in_world, measured_joints, repellers};
use super::ports::optional;
use super::values::TableView;

/// The posture beside the table, out of the camera's view: the simulated robot's start posture
/// (`rosie-sim`'s `RobotSetup::arm_q`), the upper arm turned away from the table and the elbow
/// folded back.
pub const VIEW_CLEAR_POSTURE: [f64; 7] = [-0.9, 0.35, 0.0, -1.75, 0.0, 0.9, 0.0];

/// The grasp force of an opening hand (N): only the hand's own friction to overcome.
pub(crate) const OPENING_FORCE: f64 = 5.0;

/// How far (rad, the largest joint's) from a posture a stalled move may stop and still count:
/// 0.1 rad moves the hand a few centimetres, well outside the camera's view either way.
const NEAR_ENOUGH: f64 = 0.1;

/// Longest a joint move of this skill may take (robot time).
const MOVE_LIMIT: Duration = Duration::from_secs(20);

pub(crate) fn kind() -> NodeKind {
    NodeKind::new(
        "ClearView",
        Category::Action,
        "Opens the hand to the pinch pre-shape and moves the arm out of the camera's view (by the \
         ready posture), keeping clear of the table and obstacles when given.",
    )
    .port(
        PortSpec::input::<Vec<f64>>("posture", "Arm joints out of the view (rad, 7 values)")
            .default(serde_json::json!(VIEW_CLEAR_POSTURE)),
    )
    .port(
        PortSpec::input::<TableView>("view", "The last view of the table, to keep clear of")
            .optional(),
    )
    .port(
        PortSpec::input::<Vec<ObjectGaussian>>(
            "obstacles",
            "Objects to keep clear of (robot base)",
        )
        .optional(),
    )
    .async_action(|cfg| {
        Ok(ClearView {
            robot: cfg.resource::<Robot>()?,
            posture: cfg.input("posture")?,
            view: cfg.input("view")?,
            obstacles: cfg.input("obstacles")?,
        })
    })
}

struct ClearView {
    robot: Arc<Robot>,
    posture: Input<Vec<f64>>,
    view: Input<TableView>,
    obstacles: Input<Vec<ObjectGaussian>>,
}

impl AsyncAction for ClearView {
    fn start(
        &mut self,
        ctx: &mut TickCtx<'_>,
        halt: ActionHandle,
    ) -> Result<ActionFuture, NodeError> {
        let posture = ctx.get(&self.posture)?;
        if posture.len() != 7 || posture.iter().any(|v| !v.is_finite()) {
            return Err(NodeError::failed(format!(
                "posture: 7 finite joint angles expected, got {posture:?}"
            )));
        }
        let view = optional(ctx, &self.view)?;
        let obstacles = optional(ctx, &self.obstacles)?.unwrap_or_default();
        let robot = self.robot.clone();
        Ok(Box::pin(async move {
            let hand = robot.hand.move_to(
                HandCommand {
                    target: HandJoints::pinch_open(),
                    force_limit: OPENING_FORCE,
                },
                Duration::from_secs(3),
            );
            tokio::select! {
                biased;
                _ = halt.halted() => return Err(NodeError::failed("halted while opening the hand")),
                r = hand => {
                    // Fingers held by something (an object caught between them, the table) stop
                    // where they are: the arm still leaves the view, and the next look says
                    // what is on the table.
                    if let Err(e) = r {
                        tracing::warn!("ClearView: the hand did not open fully: {e}");
                    }
                }
            }
            let q = measured_joints(&robot).await?;
            let goal = JointVector::from_column_slice(&posture);
            let field = match &view {
                Some(_) => {
                    let hand = hand_in_world(&robot.model, &q);
                    repellers(
                        &robot.model,
                        &hand.translation.vector,
                        view.as_ref(),
                        &obstacles,
                        false,
                    )?
                }
                None => VectorField::default(),
            };
            let ready = crate::motion::MotionConfig::for_robot(&robot.model).ready;
            let mut stops = Vec::new();
            if q[3] * ready.q[3] > 0.0 && goal[3] * ready.q[3] < 0.0 {
                stops.push(ready);
            }
            stops.push(JointGoal::new(goal));
            for stop in stops {
                let id = robot
                    .arm
                    .handle()
                    .move_joints_avoiding(stop, field.clone())
                    .map_err(|e| NodeError::failed(format!("clearing the view: {e}")))?;
                let done = robot
                    .arm
                    .wait_for(&*robot.clock, id, POLL, MOVE_LIMIT, |p| {
                        matches!(
                            p.status,
                            MotionStatus::Arrived | MotionStatus::Stalled | MotionStatus::Faulted
                        )
                    });
                let p = tokio::select! {
                    biased;
                    _ = halt.halted() => {
                        robot.arm.handle().hold();
                        return Err(NodeError::failed("halted while clearing the view"));
                    }
                    p = done => p,
                };
                match p {
                    Some(p) if p.status == MotionStatus::Arrived => {}
                    // Held off the last few hundredths of a radian by an obstacle's repeller:
                    // the arm is out of the view all the same.
                    Some(p) if p.status == MotionStatus::Stalled && p.joint_error < NEAR_ENOUGH => {
                        robot.arm.handle().hold();
                    }
                    Some(p) => {
                        robot.arm.handle().hold();
                        return Err(NodeError::failed(format!(
                            "clearing the view: the arm {:?} {:.2} rad from the posture",
                            p.status, p.joint_error
                        )));
                    }
                    None => {
                        robot.arm.handle().hold();
                        return Err(NodeError::failed("clearing the view: not there after 20 s"));
                    }
                }
            }
            tracing::info!("ClearView: arm and hand out of the camera's view");
            Ok(Status::Success)
        }))
    }
}
