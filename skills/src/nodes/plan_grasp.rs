//! `PlanGrasp`: the grasp pose optimiser on the perceived Gaussians, with the contacts felt so far
//! as obstacles (eq. 13), keeping the best candidate whose approach the arm's own controller,
//! previewed from where the arm is, completes (`ArmReachability`). The seed's step 3.
//!
//! Planning and its previews run on the compute executor. The result carries the approach's two
//! legs as previewed; `Approach` previews them again from wherever the arm is when it starts.

use std::sync::Arc;

use rosie_executive::{
    ActionFuture, ActionHandle, AsyncAction, Category, Input, NodeError, NodeKind, Output,
    PortSpec, Status, TickCtx,
};

use crate::Robot;
use crate::compute::{WorkKind, compute};
use crate::grasp::{Contact, Relevance};
use crate::perception::ObjectGaussian;
use crate::planning::{PlanInputs, Planned, plan};

use super::arm_legs::{hand_joints, measured_joints};
use super::ports::optional;
use super::values::{GraspChoice, TableView};

pub(crate) fn kind() -> NodeKind {
    NodeKind::new(
        "PlanGrasp",
        Category::Action,
        "Chooses the grasp (alpha, beta, delta) of the target among the obstacles and the contacts \
         felt so far whose approach the arm completes from where it is. Fails when none does.",
    )
    .port(PortSpec::input::<TableView>(
        "view",
        "The table the objects stand on",
    ))
    .port(PortSpec::input::<ObjectGaussian>(
        "target",
        "The object to grasp",
    ))
    .port(
        PortSpec::input::<Vec<ObjectGaussian>>("obstacles", "The other objects")
            .default(serde_json::json!([])),
    )
    .port(
        PortSpec::input::<Vec<Contact>>("contacts", "Contacts felt on earlier approaches")
            .optional(),
    )
    .port(
        PortSpec::input::<String>(
            "relevance",
            "Which neighbours count: can_touch (those a finger can reach) or printed (eq. 11 as printed)",
        )
        .default("can_touch".into()),
    )
    .port(PortSpec::output::<GraspChoice>("grasp", "The chosen grasp and its approach").required())
    .async_action(|cfg| {
        Ok(PlanGrasp {
            robot: cfg.resource::<Robot>()?,
            view: cfg.input("view")?,
            target: cfg.input("target")?,
            obstacles: cfg.input("obstacles")?,
            contacts: cfg.input("contacts")?,
            relevance: cfg.input("relevance")?,
            grasp: cfg.output("grasp")?,
        })
    })
}

struct PlanGrasp {
    robot: Arc<Robot>,
    view: Input<TableView>,
    target: Input<ObjectGaussian>,
    obstacles: Input<Vec<ObjectGaussian>>,
    contacts: Input<Vec<Contact>>,
    relevance: Input<String>,
    grasp: Output<GraspChoice>,
}

impl AsyncAction for PlanGrasp {
    fn start(
        &mut self,
        ctx: &mut TickCtx<'_>,
        halt: ActionHandle,
    ) -> Result<ActionFuture, NodeError> {
        let view = ctx.get(&self.view)?;
        // Every object stands on the table: its extent reaches down to it
        // (`ObjectGaussian::resting_on`), so a grasp closes around its middle, not its top.
        let resting = |g: &ObjectGaussian| g.resting_on(view.table_z_under(&g.mean));
        let target = resting(&ctx.get(&self.target)?);
        let obstacles: Vec<ObjectGaussian> =
            ctx.get(&self.obstacles)?.iter().map(resting).collect();
        let contacts = optional(ctx, &self.contacts)?.unwrap_or_default();
        let relevance = match optional(ctx, &self.relevance)?.as_deref() {
            None | Some("can_touch") => Relevance::CanTouch,
            Some("printed") => Relevance::Printed,
            Some(other) => {
                return Err(NodeError::failed(format!(
                    "PlanGrasp: relevance `{other}`: expected can_touch or printed"
                )));
            }
        };
        let robot = self.robot.clone();
        let out = self.grasp;
        Ok(Box::pin(async move {
            let q = measured_joints(&robot).await?;
            let hand = hand_joints(&robot)?;
            let model = robot.model.clone();
            let table_z = view.table_z_under(&target.mean);
            let inputs = PlanInputs {
                q,
                hand,
                table_z,
                target,
                obstacles,
                contacts,
                relevance,
            };
            let recorded = robot.log.as_ref().map(|_| inputs.clone());
            let planned = compute(&*robot.compute, WorkKind::GraspPlanning, move || {
                plan(&model, &inputs)
            })
            .await
            .map_err(|e| NodeError::failed(e.to_string()))?;
            if let (Some(log), Some(inputs)) = (&robot.log, recorded) {
                log.planning(robot.clock.now(), inputs, planned.as_ref());
            }
            let Planned {
                choice: planned, ..
            } = planned.map_err(|e| NodeError::failed(format!("PlanGrasp: {e}")))?;
            let c = &planned.chosen;
            tracing::info!(
                "PlanGrasp: {} grasp, alpha {:.2} beta {:.2} delta {:.3} m, cost {:.3} ({} candidates, {} contact(s)); palm at ({:.3}, {:.3}, {:.3}) m, approach previewed {:.1} s",
                if c.params.is_top() { "top" } else { "side" },
                c.params.alpha,
                c.params.beta,
                c.params.delta,
                c.terms.total,
                planned.ranked,
                planned.contacts.len(),
                c.palm_in_robot_base.translation.vector.x,
                c.palm_in_robot_base.translation.vector.y,
                c.palm_in_robot_base.translation.vector.z,
                planned.approach.seconds
            );
            // Planning is one computation: a halt drops the future, nothing moves meanwhile.
            halt.set(out, planned);
            Ok(Status::Success)
        }))
    }
}
