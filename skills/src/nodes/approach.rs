//! `Approach`: the hand to the pre-grasp pose, then straight in to the grasp pose, through the
//! vector field, with the finger torques watched inside the arm's 500 Hz cycle (the seed's step
//! 4: "moves the arm, deals with collisions").
//!
//! Each leg is previewed again from where the arm is and followed with a [`TouchGuard`]: a
//! touch holds the arm in the cycle of the reading that shows it, and this skill outputs where
//! the finger was ([`Touch`]) and fails, so the tree can back off, add the contact as an
//! obstacle and replan (`Retreat`, `AddContactObstacle`, `PlanGrasp`).

use std::sync::Arc;
use std::time::Duration;

use rosie_executive::{
    ActionFuture, ActionHandle, AsyncAction, Category, Input, NodeError, NodeKind, Output,
    PortSpec, Status, TickCtx,
};

use crate::Robot;
use crate::motion::{MotionPreview, TouchGuard};

use super::arm_legs::{LegEnd, fingertip_in_robot_base, follow_leg, hand_joints, preview_for};
use super::values::{GraspChoice, Touch};

/// Longest either leg may take (robot time): the reach benchmark's 12 s leg limit and a margin
/// for a re-preview after a stall.
pub(crate) const LEG_LIMIT: Duration = Duration::from_secs(16);

pub(crate) fn kind() -> NodeKind {
    NodeKind::new(
        "Approach",
        Category::Action,
        "Moves the hand to the grasp's pre-grasp pose and then to the grasp pose while the finger \
         torques are watched; on a touch the arm stops, `touch` says where, and the node fails.",
    )
    .port(PortSpec::input::<GraspChoice>(
        "grasp",
        "The grasp PlanGrasp chose",
    ))
    .port(PortSpec::output::<Touch>(
        "touch",
        "Where a finger touched something, if one did",
    ))
    .port(PortSpec::output::<bool>(
        "touched",
        "Whether this run ended in a touch",
    ))
    .async_action(|cfg| {
        let robot = cfg.resource::<Robot>()?;
        Ok(Approach {
            preview: Arc::new(
                preview_for(&robot.model)
                    .map_err(|e| rosie_executive::BuildError::Invalid(e.to_string()))?,
            ),
            robot,
            grasp: cfg.input("grasp")?,
            touch: cfg.output("touch")?,
            touched: cfg.output("touched")?,
        })
    })
}

struct Approach {
    robot: Arc<Robot>,
    preview: Arc<MotionPreview>,
    grasp: Input<GraspChoice>,
    touch: Output<Touch>,
    touched: Output<bool>,
}

impl AsyncAction for Approach {
    fn start(
        &mut self,
        ctx: &mut TickCtx<'_>,
        halt: ActionHandle,
    ) -> Result<ActionFuture, NodeError> {
        let grasp = ctx.get(&self.grasp)?;
        let (robot, preview, touch_port) = (self.robot.clone(), self.preview.clone(), self.touch);
        // Written now, so a tree that asks after a failure of any other kind reads `false`.
        ctx.set(&self.touched, false);
        let touched_port = self.touched;
        Ok(Box::pin(async move {
            // The first leg is the long transit: the repellers keep it clear of what was seen,
            // and its accelerations and turns of the hand move the finger readings by their own
            // inertia and weight. The fingers are watched from the pre-grasp pose in, along the
            // straight 10 cm where they meet whatever perception got wrong.
            let legs = [
                (
                    "to the pre-grasp pose",
                    grasp.approach.to_approach.field,
                    None,
                ),
                (
                    "to the grasp pose",
                    grasp.approach.to_grasp.field,
                    Some(TouchGuard::approach()),
                ),
            ];
            for (what, field, guard) in legs {
                let what = format!("Approach {what}");
                let end =
                    follow_leg(&robot, &preview, field, guard, LEG_LIMIT, &halt, &what).await?;
                if let LegEnd::Touched(t) = end {
                    let hand = hand_joints(&robot)?;
                    let point = fingertip_in_robot_base(&robot.model, &t.arm_q, &hand, t.finger)?;
                    let touch = Touch {
                        finger: t.finger,
                        point,
                        torque: t.torque,
                        stamp: t.stamp.as_secs_f64(),
                    };
                    halt.set(touch_port, touch);
                    halt.set(touched_port, true);
                    return Err(NodeError::failed(format!(
                        "{what}: the {} finger touched something at ({:.3}, {:.3}, {:.3}) m ({:.2} Nm)",
                        t.finger.name(),
                        point.x,
                        point.y,
                        point.z,
                        t.torque
                    )));
                }
            }
            tracing::info!("Approach: the hand is at the grasp pose");
            Ok(Status::Success)
        }))
    }

    fn halt_bound(&self) -> Duration {
        Duration::from_secs(1)
    }
}
