//! `LiftCheck`: lift the pinched object, hold it, and decide from the fingers alone whether it is
//! still in the hand (the seed's step 6: "lifts the object, and evaluates the grasp").
//!
//! The verdict uses only the hand's own sensors, compared with the moment the pinch settled
//! ([`PinchRecord`]):
//! - **torques**: a held object loads the thumb's base joint by about the grasp force times its
//!   lever (about 1 Nm at 10 N); its change from before the pinch (which cancels the sensor's zero
//!   offset) must stay above [`LOADED`] of that;
//! - **positions**: an object that slips out lets the fingers close on to the pinch's target;
//!   the thumb and a finger both within [`AT_TARGET`] of it have nothing between them, whatever
//!   the torques say (on the hand, fingers that close onto each other load each other).
//!
//! A held object turns in the pinch as it is lifted (a cup tips about the line between the pads),
//! and the fingers follow it by a few tenths of a radian while the thumb stays loaded: how far
//! they closed since the pinch settled is reported, not judged.
//!
//! [`CONFIRM`] readings in a row that say "gone" change the verdict, so one noisy reading does
//! not.

use std::sync::Arc;
use std::time::Duration;

use nalgebra::{Translation3, Vector3};
use rosie_drivers::{Finger, HandState};
use rosie_executive::{
    ActionFuture, ActionHandle, AsyncAction, BuildError, Category, Input, NodeError, NodeKind,
    Output, PortSpec, Status, TickCtx,
};

use crate::Robot;
use crate::motion::MotionPreview;

use super::arm_legs::{field_to, follow_leg, hand_in_world, measured_joints, preview_for};
use super::pinch::PINCHING;
use super::ports::optional;
use super::values::{PinchRecord, TableView};

/// How near (rad) a pinching finger's base joint must be to the pinch's target to count as closed
/// on nothing: 0.1 rad, a centimetre at the fingertip, less than any object the hand can hold.
pub const AT_TARGET: f64 = 0.1;

/// Fraction of the expected thumb load (grasp force times the thumb's 0.1 m lever) below which
/// the thumb counts as unloaded: 0.3. A holding thumb reads 1.2-1.3 of the expected load (at
/// 10 N and at 20 N: `LiftCheck: held ... thumb load` in the log of `rosie run
/// trees/pick_and_place.yaml --scene sim/scenes/heavy_block.yaml --seed 2`), an empty one its zero
/// offset (cancelled) plus noise, drift and the finger's own weight: 0.01-0.1 of it in the slips
/// of `rosie experiment table1 --repeats 2` and `--seed 1001` (the `thumb load` in each
/// `LiftCheck: the object left the hand` reason of the JSON Lines; one more was judged by the
/// fingers reaching their target with the thumb still loaded).
pub const LOADED: f64 = 0.3;

/// Readings in a row that change the verdict.
pub const CONFIRM: usize = 3;

/// Longest the lift may take (robot time).
const LIFT_LIMIT: Duration = Duration::from_secs(10);

/// How often the hand is read during the hold (robot time).
const SAMPLE: Duration = Duration::from_millis(50);

/// The thumb's lever for the expected load (m): about a finger's length from its base joint.
const THUMB_LEVER: f64 = 0.1;

/// Is the object in the hand, by this reading? With the numbers it was decided on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InHand {
    /// The verdict of this reading alone.
    pub held: bool,
    /// Largest further closing of a pinching finger since the pinch settled (rad).
    pub closed_further: f64,
    /// Change of the thumb's base torque since before the pinch (Nm).
    pub thumb_load: f64,
}

/// The verdict of one hand reading `now` on the pinch `pinch`.
pub fn in_hand(pinch: &PinchRecord, now: &HandState) -> InHand {
    let closed_further = PINCHING
        .iter()
        .map(|&f| now.joints.finger(f).proximal - pinch.after.joints.finger(f).proximal)
        .fold(f64::NEG_INFINITY, f64::max);
    let at_target = |f: Finger| {
        (now.joints.finger(f).proximal - pinch.target.finger(f).proximal).abs() < AT_TARGET
    };
    let closed_on_nothing =
        at_target(Finger::Thumb) && (at_target(Finger::Fore) || at_target(Finger::Middle));
    let t = Finger::Thumb.index();
    let thumb_load = (now.torques[t][1] - pinch.before.torques[t][1]).abs();
    let held = !closed_on_nothing && thumb_load >= LOADED * pinch.force * THUMB_LEVER;
    InHand {
        held,
        closed_further,
        thumb_load,
    }
}

pub(crate) fn kind() -> NodeKind {
    NodeKind::new(
        "LiftCheck",
        Category::Action,
        "Lifts the hand by `height` (m), holds for `hold_s` (s) and checks from the finger \
         positions and torques that the object stays in the hand; fails as soon as it is not.",
    )
    .port(PortSpec::input::<PinchRecord>(
        "pinch",
        "What Pinch recorded",
    ))
    .port(PortSpec::input::<f64>("height", "How high to lift (m)").default(0.15.into()))
    .port(PortSpec::input::<f64>("hold_s", "How long to hold (s)").default(10.0.into()))
    .port(PortSpec::input::<TableView>("view", "The table to keep off").optional())
    .port(PortSpec::output::<bool>(
        "held",
        "Whether the object stayed in the hand",
    ))
    .async_action(|cfg| {
        let robot = cfg.resource::<Robot>()?;
        Ok(LiftCheck {
            preview: Arc::new(
                preview_for(&robot.model).map_err(|e| BuildError::Invalid(e.to_string()))?,
            ),
            robot,
            pinch: cfg.input("pinch")?,
            height: cfg.input("height")?,
            hold: cfg.input("hold_s")?,
            view: cfg.input("view")?,
            held: cfg.output("held")?,
        })
    })
}

struct LiftCheck {
    robot: Arc<Robot>,
    preview: Arc<MotionPreview>,
    pinch: Input<PinchRecord>,
    height: Input<f64>,
    hold: Input<f64>,
    view: Input<TableView>,
    held: Output<bool>,
}

/// Samples the hand until `until` (robot time) or until [`CONFIRM`] readings in a row say the
/// object is gone; the last verdict and whether it was a drop.
async fn watch_hand(
    robot: &Robot,
    pinch: &PinchRecord,
    until: Duration,
    halt: &ActionHandle,
) -> Result<Option<InHand>, NodeError> {
    let mut empty = 0;
    loop {
        let now = robot.clock.now();
        if now >= until {
            return Ok(None);
        }
        tokio::select! {
            biased;
            _ = halt.halted() => return Err(NodeError::failed("LiftCheck: halted")),
            _ = robot.clock.sleep_until(now.saturating_add(SAMPLE).min(until)) => {}
        }
        let state = robot
            .hand
            .state()
            .map_err(|e| NodeError::failed(format!("hand: {e}")))?;
        let v = in_hand(pinch, &state);
        empty = if v.held { 0 } else { empty + 1 };
        if empty >= CONFIRM {
            return Ok(Some(v));
        }
    }
}

impl AsyncAction for LiftCheck {
    fn start(
        &mut self,
        ctx: &mut TickCtx<'_>,
        halt: ActionHandle,
    ) -> Result<ActionFuture, NodeError> {
        let pinch = ctx.get(&self.pinch)?;
        let height = ctx.get(&self.height)?;
        let hold = ctx.get(&self.hold)?;
        if !(height.is_finite() && (0.0..=0.4).contains(&height)) {
            return Err(NodeError::failed(format!(
                "LiftCheck: height {height} m outside 0-0.4 m"
            )));
        }
        if !(hold.is_finite() && (0.0..=600.0).contains(&hold)) {
            return Err(NodeError::failed(format!(
                "LiftCheck: hold_s {hold} outside 0-600 s"
            )));
        }
        let view = optional(ctx, &self.view)?;
        let (robot, preview, out) = (self.robot.clone(), self.preview.clone(), self.held);
        Ok(Box::pin(async move {
            let q = measured_joints(&robot).await?;
            let hand = hand_in_world(&robot.model, &q);
            let up = robot.model.robot_base_in_world.rotation * Vector3::z() * height;
            let goal = Translation3::from(up) * hand;
            // Straight up, away from everything on the table: only the table is kept off. The
            // neighbours' repellers would hold back a hand that closed beside one of them, inside
            // its range, from the one direction that leaves it.
            let field = field_to(&robot.model, goal, view.as_ref(), &[])?;
            // The lift and the watch together: a slip during the lift already counts.
            let t0 = robot.clock.now();
            let lift = follow_leg(
                &robot,
                &preview,
                field,
                None,
                LIFT_LIMIT,
                &halt,
                "LiftCheck lift",
            );
            let watch = watch_hand(&robot, &pinch, Duration::MAX, &halt);
            tokio::pin!(lift, watch);
            let slipped = tokio::select! {
                r = &mut lift => { r?; None }
                w = &mut watch => w?,
            };
            let slipped = match slipped {
                Some(v) => Some(v),
                None => {
                    let until = robot
                        .clock
                        .now()
                        .saturating_add(Duration::from_secs_f64(hold));
                    watch_hand(&robot, &pinch, until, &halt).await?
                }
            };
            let after = robot.clock.now().saturating_sub(t0).as_secs_f64();
            if let Some(v) = slipped {
                robot.arm.handle().hold();
                halt.set(out, false);
                return Err(NodeError::failed(format!(
                    "LiftCheck: the object left the hand {after:.1} s into the lift and hold (fingers closed {:.2} rad further, thumb load {:.2} Nm)",
                    v.closed_further, v.thumb_load
                )));
            }
            let last = robot
                .hand
                .state()
                .map_err(|e| NodeError::failed(format!("hand: {e}")))?;
            let v = in_hand(&pinch, &last);
            tracing::info!(
                "LiftCheck: held for {hold:.1} s after a {:.0} mm lift (thumb load {:.2} Nm, fingers {:+.3} rad from the settled pinch)",
                height * 1e3,
                v.thumb_load,
                v.closed_further
            );
            halt.set(out, true);
            Ok(Status::Success)
        }))
    }
}
