//! `Retreat`: the hand backs off along its approach axis, the first half of the seed's reaction
//! to a touch ("the hand is moved back, the position where the crash was detected is put back into
//! the grasp planner as a possible obstacle, and a new grasp pose can be calculated").

use std::sync::Arc;
use std::time::Duration;

use nalgebra::{Translation3, Vector3};
use rosie_executive::{
    ActionFuture, ActionHandle, AsyncAction, BuildError, Category, Input, NodeError, NodeKind,
    PortSpec, Status, TickCtx,
};

use crate::Robot;
use crate::motion::MotionPreview;

use super::arm_legs::{field_to, follow_leg, hand_in_world, measured_joints, preview_for};
use super::ports::optional;
use super::values::TableView;

/// Longest the back-off may take (robot time).
const LIMIT: Duration = Duration::from_secs(8);

pub(crate) fn kind() -> NodeKind {
    NodeKind::new(
        "Retreat",
        Category::Action,
        "Backs the hand off along its approach axis by `distance` (m), keeping off the table.",
    )
    .port(PortSpec::input::<f64>("distance", "How far back (m)").default(0.10.into()))
    .port(PortSpec::input::<TableView>("view", "The table to keep off").optional())
    .async_action(|cfg| {
        let robot = cfg.resource::<Robot>()?;
        Ok(Retreat {
            preview: Arc::new(
                preview_for(&robot.model).map_err(|e| BuildError::Invalid(e.to_string()))?,
            ),
            robot,
            distance: cfg.input("distance")?,
            view: cfg.input("view")?,
        })
    })
}

struct Retreat {
    robot: Arc<Robot>,
    preview: Arc<MotionPreview>,
    distance: Input<f64>,
    view: Input<TableView>,
}

impl AsyncAction for Retreat {
    fn start(
        &mut self,
        ctx: &mut TickCtx<'_>,
        halt: ActionHandle,
    ) -> Result<ActionFuture, NodeError> {
        let distance = ctx.get(&self.distance)?;
        if !(distance.is_finite() && (0.0..=0.5).contains(&distance)) {
            return Err(NodeError::failed(format!(
                "Retreat: distance {distance} m outside 0-0.5 m"
            )));
        }
        let view = optional(ctx, &self.view)?;
        let (robot, preview) = (self.robot.clone(), self.preview.clone());
        Ok(Box::pin(async move {
            let q = measured_joints(&robot).await?;
            let hand = hand_in_world(&robot.model, &q);
            let back = hand.rotation * Vector3::z() * -distance;
            let goal = Translation3::from(back) * hand;
            let field = field_to(&robot.model, goal, view.as_ref(), &[])?;
            follow_leg(&robot, &preview, field, None, LIMIT, &halt, "Retreat").await?;
            tracing::info!("Retreat: backed off {:.0} mm", distance * 1e3);
            Ok(Status::Success)
        }))
    }

    fn halt_bound(&self) -> Duration {
        Duration::from_secs(1)
    }
}
