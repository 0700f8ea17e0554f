//! `Pinch`: the three-finger pinch (thumb against fore and middle finger, ring finger open) with a
//! force limit, the seed's step 5. The fingers close until each meets the force limit on the
//! object: the hand needs no model of what it holds.
//!
//! It fails when the fingers closed on nothing (none of the pinching fingers was stopped short of
//! its target), so the tree retries before lifting an empty hand.

use std::sync::Arc;
use std::time::Duration;

use rosie_drivers::{Finger, HandCommand, HandJoints};
use rosie_executive::{
    ActionFuture, ActionHandle, AsyncAction, Category, Input, NodeError, NodeKind, Output,
    PortSpec, Status, TickCtx,
};

use crate::Robot;

use super::clear_view::OPENING_FORCE;
use super::values::PinchRecord;

/// The fingers that pinch.
pub(crate) const PINCHING: [Finger; 3] = [Finger::Thumb, Finger::Fore, Finger::Middle];

pub(crate) fn kind() -> NodeKind {
    NodeKind::new(
        "Pinch",
        Category::Action,
        "Closes a three-finger pinch with the grasp force `force` (N) and waits until the fingers \
         settle on the object; fails when they closed on nothing. Halted, the fingers stop.",
    )
    .port(PortSpec::input::<f64>("force", "Grasp force (N)").default(10.0.into()))
    .port(PortSpec::input::<u64>("timeout_ms", "Longest the fingers may take").default(4000.into()))
    .port(
        PortSpec::output::<PinchRecord>("pinch", "The hand before and after, for LiftCheck")
            .required(),
    )
    .async_action(|cfg| {
        Ok(Pinch {
            robot: cfg.resource::<Robot>()?,
            force: cfg.input("force")?,
            timeout: cfg.input("timeout_ms")?,
            pinch: cfg.output("pinch")?,
        })
    })
}

struct Pinch {
    robot: Arc<Robot>,
    force: Input<f64>,
    timeout: Input<u64>,
    pinch: Output<PinchRecord>,
}

impl AsyncAction for Pinch {
    fn start(
        &mut self,
        ctx: &mut TickCtx<'_>,
        halt: ActionHandle,
    ) -> Result<ActionFuture, NodeError> {
        let force = ctx.get(&self.force)?;
        let timeout = Duration::from_millis(ctx.get(&self.timeout)?);
        let command = HandCommand {
            target: HandJoints::pinch_closed(),
            force_limit: force,
        };
        command
            .validate(self.robot.hand.limits())
            .map_err(|e| NodeError::failed(format!("Pinch: {e}")))?;
        let (robot, out, target) = (self.robot.clone(), self.pinch, command.target);
        Ok(Box::pin(async move {
            let before = robot
                .hand
                .state()
                .map_err(|e| NodeError::failed(format!("hand: {e}")))?;
            // Dropping the move (a halt) stops the fingers where they are (`Hand::move_to`).
            let after = tokio::select! {
                biased;
                _ = halt.halted() => return Err(NodeError::failed("halted while pinching")),
                r = robot.hand.move_to(command, timeout) => {
                    r.map_err(|e| NodeError::failed(format!("Pinch: {e}")))?
                }
            };
            let stopped: Vec<&str> = PINCHING
                .iter()
                .filter(|f| after.blocked[f.index()])
                .map(|f| f.name())
                .collect();
            if !after.blocked[Finger::Thumb.index()] || stopped.len() < 2 {
                // Open again, so the next approach starts from the pre-shape.
                let _ = robot
                    .hand
                    .move_to(
                        HandCommand {
                            target: HandJoints::pinch_open(),
                            force_limit: OPENING_FORCE,
                        },
                        Duration::from_secs(3),
                    )
                    .await;
                return Err(NodeError::failed(format!(
                    "Pinch: the fingers closed on nothing (stopped on something: {})",
                    if stopped.is_empty() {
                        "none".to_string()
                    } else {
                        stopped.join(", ")
                    }
                )));
            }
            tracing::info!(
                "Pinch: {force:.0} N pinch settled ({} stopped on the object)",
                stopped.join(", ")
            );
            halt.set(
                out,
                PinchRecord {
                    before,
                    after,
                    force,
                    target,
                },
            );
            Ok(Status::Success)
        }))
    }
}
