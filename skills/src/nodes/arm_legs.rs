//! One leg of arm motion as a skill runs it: previewed from the measured joints, followed to the
//! end, re-previewed where it stalls ([`Pursuit`]), the arm told to hold when the skill is halted,
//! gives up or runs out of time. Every arm skill (approach, retreat, lift, carry) moves this way.
//!
//! The fields a skill builds here keep the arm off the table and the perceived obstacles with the
//! very repellers the grasp planner's reachability previews used (`arm_reach.rs`), so what the
//! planner called reachable is what the skill then follows.

use std::time::Duration;

use nalgebra::{Isometry3, Vector3};
use rosie_drivers::frames::{FrameId, RobotModel};
use rosie_drivers::ik::{HandMount, TaskWeights};
use rosie_drivers::{Finger, JointVector};
use rosie_executive::{ActionHandle, NodeError};

use crate::Robot;
use crate::arm_reach::{obstacle_spheres, table_repeller};
use crate::motion::{
    Attractor, FingerTouch, MotionConfig, MotionPreview, Pursuit, PursuitState, SphereRepeller,
    TouchGuard, VectorField,
};
use crate::perception::ObjectGaussian;

use super::values::TableView;

/// How often a following skill looks at the arm's progress (robot time): 10 ms, a few of the
/// controller's 240 Hz ticks; the finger watch itself runs every 2 ms in the arm's cycle.
pub(crate) const POLL: Duration = Duration::from_millis(10);

/// Re-previews a leg may make after stalls.
const RETRIES: usize = 2;

/// How a leg ended, when it did not fail.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum LegEnd {
    /// The hand is at the goal.
    Arrived,
    /// The finger watch felt a touch and the arm holds.
    Touched(FingerTouch),
}

/// Why a leg did not end.
#[derive(Debug)]
pub(crate) enum LegError {
    /// The preview found no way to the goal from where the arm is: the arm has not moved, and
    /// another goal may do.
    NoWay(String),
    /// It started and failed (or the skill was halted); the arm holds.
    Failed(NodeError),
}

impl From<LegError> for NodeError {
    fn from(e: LegError) -> NodeError {
        match e {
            LegError::NoWay(why) => NodeError::failed(why),
            LegError::Failed(e) => e,
        }
    }
}

impl From<NodeError> for LegError {
    fn from(e: NodeError) -> LegError {
        LegError::Failed(e)
    }
}

/// The preview every arm skill runs: the controller the backend runs, for the robot as believed.
pub(crate) fn preview_for(model: &RobotModel) -> Result<MotionPreview, NodeError> {
    MotionPreview::new(model.arm.clone(), MotionConfig::for_robot(model))
        .map_err(|e| NodeError::failed(format!("motion preview: {e}")))
}

/// The arm's measured joints, or a failure that says the arm's loop is silent.
pub(crate) async fn measured_joints(robot: &Robot) -> Result<JointVector, NodeError> {
    robot
        .arm_joints()
        .await
        .ok_or_else(|| NodeError::failed("the arm's loop has not reported for 1 s"))
}

/// The hand's measured joints, or a failure that says why the hand gave none.
pub(crate) fn hand_joints(robot: &Robot) -> Result<rosie_drivers::HandJoints, NodeError> {
    robot
        .hand
        .state()
        .map(|s| s.joints)
        .map_err(|e| NodeError::failed(format!("hand: {e}")))
}

/// The hand's pose in the world at arm joints `q` (the pose the field's attractor pulls).
pub(crate) fn hand_in_world(model: &RobotModel, q: &JointVector) -> Isometry3<f64> {
    HandMount::from_robot(model).hand(&model.arm.chain(q))
}

/// Where `finger`'s tip is in the robot base, at arm joints `q` and the hand's measured joints.
pub(crate) fn fingertip_in_robot_base(
    model: &RobotModel,
    q: &JointVector,
    hand: &rosie_drivers::HandJoints,
    finger: Finger,
) -> Result<Vector3<f64>, NodeError> {
    model
        .frame_tree(q, hand, 0.0, 0.0)
        .frame_in(FrameId::Fingertip(finger), FrameId::RobotBase)
        .map(|p| p.translation.vector)
        .map_err(|e| NodeError::failed(format!("fingertip frame: {e:?}")))
}

/// A field to `goal` (world) that keeps the arm off the table `view` saw and off `obstacles`
/// (robot base).
pub(crate) fn field_to(
    model: &RobotModel,
    goal: Isometry3<f64>,
    view: Option<&TableView>,
    obstacles: &[ObjectGaussian],
) -> Result<VectorField, NodeError> {
    field_carrying(model, goal, view, obstacles, None)
}

/// [`field_to`] for a hand that carries `carried` (robot base, as perceived before the grasp):
/// the object hangs from the fingers, where the hand's own repellers do not reach, so every
/// obstacle keeps the whole hand off by the arm's distances (`SphereRepeller::new`'s 2 cm, felt
/// from 12 cm) rather than the 5 mm an empty hand keeps ([`OBSTACLE_ON_HAND`]).
///
/// The spheres are not grown by the carried object's half-extent as well: between the transport
/// experiment's two tall obstacles that closes the field's way to the place. What the carried
/// object still touches, `rosie experiment transport` counts (BENCHMARKS.md, "Missions").
///
/// [`OBSTACLE_ON_HAND`]: crate::OBSTACLE_ON_HAND
pub(crate) fn field_carrying(
    model: &RobotModel,
    goal: Isometry3<f64>,
    view: Option<&TableView>,
    obstacles: &[ObjectGaussian],
    carried: Option<&ObjectGaussian>,
) -> Result<VectorField, NodeError> {
    let mut field = repellers(
        model,
        &goal.translation.vector,
        view,
        obstacles,
        carried.is_some(),
    )?;
    field.attractor = Some(Attractor::new(goal));
    Ok(field)
}

/// The repellers alone: the table `view` saw, at its height under `at` (world), and `obstacles`
/// (robot base), as a carrying hand keeps off them when `carrying` ([`field_carrying`]). A joint
/// move keeps clear of them (`MotionHandle::move_joints_avoiding`).
pub(crate) fn repellers(
    model: &RobotModel,
    at: &Vector3<f64>,
    view: Option<&TableView>,
    obstacles: &[ObjectGaussian],
    carrying: bool,
) -> Result<VectorField, NodeError> {
    let mut field = VectorField::default();
    if let Some(v) = view {
        let under = model.robot_base_in_world.inverse() * at;
        let z = v.table_z_under(&under);
        field
            .planes
            .push(table_repeller(&model.robot_base_in_world, z));
    }
    for o in obstacles {
        let mut spheres = obstacle_spheres(&model.robot_base_in_world, o)
            .map_err(|e| NodeError::failed(format!("obstacle: {e}")))?;
        if carrying {
            for s in &mut spheres {
                *s = SphereRepeller::new(s.centre, s.radius);
            }
        }
        field.spheres.extend(spheres);
    }
    Ok(field)
}

/// Follows `field` to its goal, previewed first, for at most `limit` of robot time; with `guard`
/// the fingers are watched in the arm's cycle. A halt, a stall with no way round, a fault or the
/// limit leaves the arm holding and fails with what happened.
pub(crate) async fn follow_leg(
    robot: &Robot,
    preview: &MotionPreview,
    field: VectorField,
    guard: Option<TouchGuard>,
    limit: Duration,
    halt: &ActionHandle,
    what: &str,
) -> Result<LegEnd, LegError> {
    let q = measured_joints(robot).await?;
    let hand = hand_joints(robot)?;
    let start = {
        let mut h = robot.arm.handle();
        Pursuit::start_guarded(
            preview,
            &mut h,
            &q,
            &hand,
            field,
            TaskWeights::default(),
            RETRIES,
            guard,
        )
    };
    let mut pursuit = match start {
        Err(e) => return Err(NodeError::failed(format!("{what}: {e}")).into()),
        Ok(Err(why)) => {
            return Err(LegError::NoWay(format!(
                "{what}: the arm cannot get there from where it is ({why:?})"
            )));
        }
        Ok(Ok(p)) => p,
    };
    let t0 = robot.clock.now();
    let hold = |reason: String| {
        robot.arm.handle().hold();
        Err(LegError::Failed(NodeError::failed(reason)))
    };
    loop {
        let wake = robot.clock.now().saturating_add(POLL);
        tokio::select! {
            biased;
            _ = halt.halted() => {
                robot.arm.handle().hold();
                return Err(NodeError::failed(format!("{what}: halted")).into());
            }
            _ = robot.clock.sleep_until(wake) => {}
        }
        let state = {
            let mut h = robot.arm.handle();
            let q = h.progress().joints;
            pursuit.poll(preview, &mut h, &q)
        };
        match state {
            Err(e) => return hold(format!("{what}: {e}")),
            Ok(PursuitState::Arrived(_)) => return Ok(LegEnd::Arrived),
            Ok(PursuitState::Touched(p)) => match p.touch {
                Some(t) => return Ok(LegEnd::Touched(t)),
                None => return hold(format!("{what}: touched, with no touch reported")),
            },
            Ok(PursuitState::Unreachable(why)) => {
                return hold(format!(
                    "{what}: the arm stalled short of the goal ({why:?})"
                ));
            }
            Ok(PursuitState::Faulted(p)) => {
                let why = {
                    let mut h = robot.arm.handle();
                    let fault = h.last_fault();
                    h.recover();
                    fault.map_or_else(String::new, |f| format!(": {}", f.reason))
                };
                return hold(format!(
                    "{what}: the arm faulted {:.0} mm from the goal{why}",
                    p.distance * 1e3
                ));
            }
            // Held back (a heavy load reads as external torque too): the field keeps pulling
            // and the limit decides.
            Ok(PursuitState::Blocked(_) | PursuitState::Moving) => {}
        }
        if robot.clock.now().saturating_sub(t0) > limit {
            let p = robot.arm.handle().progress();
            return hold(format!(
                "{what}: not there after {:.1} s ({:.0} mm, {:.1} deg to go)",
                limit.as_secs_f64(),
                p.distance * 1e3,
                p.angle.to_degrees()
            ));
        }
    }
}
