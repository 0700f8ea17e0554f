//! `Drop`: carry the held object to where the mission wants it, avoiding the perceived obstacles,
//! open the hand and back away upward (the seed's step 7, and its transport experiment: "ordering
//! the robot to drop it in a position where it would likely collide with obstacles on the way").
//!
//! The hand keeps its orientation on the way (a turn of the wrist swings the object through a
//! wide arc); the obstacles repel the arm and the hand as they did on the approach. The object in
//! the hand is not part of the arm's body model: it is kept clear only as far as the hand is.

use std::sync::Arc;
use std::time::Duration;

use nalgebra::{Point3, Translation3, UnitQuaternion, Vector3};
use rosie_drivers::{HandCommand, HandJoints};
use rosie_executive::{
    ActionFuture, ActionHandle, AsyncAction, BuildError, Category, Input, NodeError, NodeKind,
    PortSpec, Status, TickCtx,
};

use crate::Robot;
use crate::motion::MotionPreview;
use crate::perception::ObjectGaussian;

use super::arm_legs::{
    LegError, field_carrying, field_to, follow_leg, hand_in_world, measured_joints, preview_for,
};
use super::clear_view::OPENING_FORCE;
use super::ports::optional;
use super::values::TableView;

/// Longest the carry may take (robot time).
const CARRY_LIMIT: Duration = Duration::from_secs(20);

/// Turns of the hand about the vertical tried for the carry (rad), smallest first.
const TURNS: [f64; 7] = [
    0.0,
    std::f64::consts::FRAC_PI_4,
    -std::f64::consts::FRAC_PI_4,
    std::f64::consts::FRAC_PI_2,
    -std::f64::consts::FRAC_PI_2,
    3.0 * std::f64::consts::FRAC_PI_4,
    -3.0 * std::f64::consts::FRAC_PI_4,
];

/// How far the hand backs away upward after letting go (m).
const AWAY: f64 = 0.10;

pub(crate) fn kind() -> NodeKind {
    NodeKind::new(
        "Drop",
        Category::Action,
        "Carries the held object to `place` (the palm's position, robot base frame, m) avoiding \
         the obstacles, opens the hand and moves up and away.",
    )
    .port(PortSpec::input::<[f64; 3]>(
        "place",
        "Where the palm lets go (robot base, m)",
    ))
    .port(PortSpec::input::<TableView>("view", "The table to keep off").optional())
    .port(PortSpec::input::<Vec<ObjectGaussian>>("obstacles", "Objects to keep off").optional())
    .port(
        PortSpec::input::<ObjectGaussian>(
            "carried",
            "The object in the hand, as perceived: the obstacles are kept off it too",
        )
        .optional(),
    )
    .async_action(|cfg| {
        let robot = cfg.resource::<Robot>()?;
        Ok(Drop {
            preview: Arc::new(
                preview_for(&robot.model).map_err(|e| BuildError::Invalid(e.to_string()))?,
            ),
            robot,
            place: cfg.input("place")?,
            view: cfg.input("view")?,
            obstacles: cfg.input("obstacles")?,
            carried: cfg.input("carried")?,
        })
    })
}

struct Drop {
    robot: Arc<Robot>,
    preview: Arc<MotionPreview>,
    place: Input<[f64; 3]>,
    view: Input<TableView>,
    obstacles: Input<Vec<ObjectGaussian>>,
    carried: Input<ObjectGaussian>,
}

impl AsyncAction for Drop {
    fn start(
        &mut self,
        ctx: &mut TickCtx<'_>,
        halt: ActionHandle,
    ) -> Result<ActionFuture, NodeError> {
        let place = ctx.get(&self.place)?;
        if place.iter().any(|v| !v.is_finite()) {
            return Err(NodeError::failed(format!(
                "Drop: place {place:?} is not finite"
            )));
        }
        let view = optional(ctx, &self.view)?;
        let obstacles = optional(ctx, &self.obstacles)?.unwrap_or_default();
        let carried = optional(ctx, &self.carried)?;
        let (robot, preview) = (self.robot.clone(), self.preview.clone());
        Ok(Box::pin(async move {
            let q = measured_joints(&robot).await?;
            let hand = hand_in_world(&robot.model, &q);
            let at = robot.model.robot_base_in_world * Point3::from(place);
            let up = robot.model.robot_base_in_world.rotation * Vector3::z_axis();
            // The hand as it holds the object, moved to the place; where the arm cannot take it
            // so, the hand turned about the vertical (the object stays upright), the smallest turn
            // first.
            let mut arrived = None;
            for turn in TURNS {
                let mut goal = hand;
                goal.translation = Translation3::from(at.coords);
                goal.rotation = UnitQuaternion::from_axis_angle(&up, turn) * hand.rotation;
                let field = field_carrying(
                    &robot.model,
                    goal,
                    view.as_ref(),
                    &obstacles,
                    carried.as_ref(),
                )?;
                let leg = follow_leg(
                    &robot,
                    &preview,
                    field,
                    None,
                    CARRY_LIMIT,
                    &halt,
                    "Drop carry",
                );
                match leg.await {
                    Ok(_) => {
                        arrived = Some(goal);
                        break;
                    }
                    Err(LegError::NoWay(why)) => tracing::debug!("Drop: {why}; turning the hand"),
                    Err(LegError::Failed(e)) => return Err(e),
                }
            }
            let Some(goal) = arrived else {
                return Err(NodeError::failed(format!(
                    "Drop carry: the arm cannot take the hand to ({:.2}, {:.2}, {:.2}) m, however it is turned about the vertical",
                    place[0], place[1], place[2]
                )));
            };
            let open = HandCommand {
                target: HandJoints::pinch_open(),
                force_limit: OPENING_FORCE,
            };
            tokio::select! {
                biased;
                _ = halt.halted() => return Err(NodeError::failed("Drop: halted while letting go")),
                r = robot.hand.move_to(open, Duration::from_secs(3)) => {
                    r.map_err(|e| NodeError::failed(format!("Drop: opening the hand: {e}")))?;
                }
            }
            let up = robot.model.robot_base_in_world.rotation * Vector3::z() * AWAY;
            let away = field_to(
                &robot.model,
                Translation3::from(up) * goal,
                view.as_ref(),
                &obstacles,
            )?;
            follow_leg(
                &robot,
                &preview,
                away,
                None,
                CARRY_LIMIT,
                &halt,
                "Drop away",
            )
            .await?;
            tracing::info!(
                "Drop: let go at ({:.2}, {:.2}, {:.2}) m",
                place[0],
                place[1],
                place[2]
            );
            Ok(Status::Success)
        }))
    }

    fn halt_bound(&self) -> Duration {
        Duration::from_secs(1)
    }
}
