//! The reach query that agrees with the controller: run the controller itself, ahead of time,
//! on the arm's kinematics, and answer with what it did.
//!
//! Why a rollout and not an IK answer: the arm gets to a goal by following the vector field,
//! not by jumping to an IK solution, so "an IK solution exists" was followed by an arrival in
//! only a third to a half of the goals (issue 13: the field respects the table and the
//! obstacles, the IK did not; the field can stall in a local minimum the IK never sees). Here
//! the very [`MotionController`] that will drive the arm runs from the arm's measured joints
//! with the same field, body model and limits, cycle by cycle on a virtual clock, the arm
//! following its commands as a first-order lag ([`PreviewConfig::tracking_lag`], 40 ms).
//! "Arrives" means it arrived there, within the progress monitor's tolerance, no part of the
//! body entered a repeller on the way, and none came inside a repeller's safety distance (that
//! is checked every 10 ms while the body is within 2 cm of something: the safety distance is the
//! real arm's margin for swinging further than the rollout's does).
//!
//! When the plain field does not arrive (a stall near a joint limit, a local minimum in front
//! of an obstacle, the horizon passed), the preview looks for a way out: configurations that put
//! the hand on the goal from the arm's IK ([`ReachQuery`], several seeds), each clear of every
//! repeller, are tried as a joint-space way in ([`MotionTarget::via`]: the controller moves there
//! in joint space, keeping clear of the repellers, then follows the field the last centimetres).
//! The first that arrives is the answer, and the skill hands exactly that target to the
//! controller ([`MotionHandle::follow`](crate::motion::MotionHandle::follow)). A goal no way
//! reaches is reported unreachable before the arm moves.
//!
//! The one difference from the real run is the arm's tracking: the compliant arm's dynamics are
//! not a first-order lag, and it swings a little further. The goal benchmark
//! (`examples/reach_benchmark.rs`, BENCHMARKS.md) measures how often the two agree.
//!
//! Cost: a rollout is one controller cycle per 2 ms of arm time (a few microseconds each), so a
//! 4 s approach costs a few milliseconds; it runs on the skill's side (a compute task), never
//! on the arm's real-time thread.

use std::time::Duration;

use nalgebra::Isometry3;
use rosie_drivers::ik::{Reach, ReachQuery, TaskWeights};
use rosie_drivers::{ArmState, HandJoints, JointVector, Lwr4};
use serde::{Deserialize, Serialize};

use super::control_loop::{MotionConfig, MotionController, MotionTarget};
use super::error::MotionError;
use super::field::VectorField;
use super::joint_move::JointGoal;
use super::progress::MotionStatus;

/// How a preview ended when the controller did not arrive.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Shortfall {
    /// The arm's IK found no configuration that puts the hand on the goal within the joint
    /// limits: out of reach.
    NoConfiguration,
    /// Configurations exist, but each puts some part of the body inside a repeller.
    EveryConfigurationCollides,
    /// The field (and every way in tried) stalled or ran out of time before arriving.
    Stalled,
    /// The field would take some part of the body inside a repeller, or inside its safety
    /// distance, on the way.
    Enters,
}

/// What the preview found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Preview {
    /// The controller arrives following `target`.
    Arrives {
        /// The target to hand the controller (its `id` is set when it is sent); boxed, being
        /// the size of a whole field.
        target: Box<MotionTarget>,
        /// Arm time the rollout took to arrive.
        time: Duration,
        /// The joints it arrived with (rad).
        q: JointVector,
        /// Smallest clearance of the body to the repellers on the way (m).
        clearance: f64,
        /// Rollouts run to find it (1: the plain field arrived).
        rollouts: usize,
    },
    /// It does not arrive.
    Unreachable {
        /// Why not.
        why: Shortfall,
        /// How close the best rollout came: distance (m) and angle (rad) to the goal.
        closest: (f64, f64),
        /// Rollouts run.
        rollouts: usize,
    },
}

impl Preview {
    /// True for [`Preview::Arrives`].
    pub fn arrives(&self) -> bool {
        matches!(self, Preview::Arrives { .. })
    }
}

/// Settings of the preview.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PreviewConfig {
    /// Longest arm time one rollout may take to arrive (the time a skill would wait).
    pub horizon: Duration,
    /// Seeds of the IK for the ways in, besides the start: the upper-arm rolls (joint 3, rad)
    /// of the controller's preferred posture to start from.
    pub rolls: [f64; 4],
    /// Time constant of the arm's tracking of its commands in the rollout: each joint closes
    /// the gap to its command as a first-order lag (zero: exactly).
    pub tracking_lag: Duration,
}

impl Default for PreviewConfig {
    fn default() -> Self {
        Self {
            horizon: Duration::from_secs(12),
            rolls: [0.0, 0.8, -0.8, 1.6],
            tracking_lag: Duration::from_millis(TRACKING_LAG_MS),
        }
    }
}

/// An arrival within this share of the horizon is taken at once; a slower one only when no
/// way in arrives sooner.
const COMFORTABLE: f64 = 0.6;

/// The body's clearance below which a rollout checks every part against its repellers'
/// safety distances (m): the largest safety distance of the default repellers (2 cm).
const SAFETY_CHECK_BELOW: f64 = 0.02;

/// How far the hand is lifted (m, straight up from where it starts) for the ways round that
/// [`MotionPreview::preview_joints`] tries: over an obstacle of the table's size (the seed's
/// objects are up to 27 cm tall) in two steps.
pub const JOINT_MOVE_LIFTS: [f64; 2] = [0.15, 0.3];

/// The default [`PreviewConfig::tracking_lag`] (ms).
pub const TRACKING_LAG_MS: u64 = 40;

/// Runs the controller ahead of time: see the module docs.
#[derive(Debug, Clone)]
pub struct MotionPreview {
    controller: MotionController,
    reach: ReachQuery,
    /// Horizon and seeds.
    pub config: PreviewConfig,
}

impl MotionPreview {
    /// A preview of the controller for `model` with `config` (the very configuration the arm's
    /// controller runs).
    pub fn new(model: Lwr4, config: MotionConfig) -> Result<Self, MotionError> {
        let reach = ReachQuery::new(model.clone(), config.mount)?;
        Ok(Self {
            controller: MotionController::new(model, config)?,
            reach,
            config: PreviewConfig::default(),
        })
    }

    /// Would the controller, from joints `start` with the hand at `hand`, follow `field` (with
    /// `task`) to its goal? A [`MotionError`] for an invalid field or a start that is not
    /// finite (a start outside the joint limits is the controller's to bring back, as on the
    /// arm); a field without a goal is an error too (there is nothing to arrive at).
    pub fn preview(
        &self,
        start: &JointVector,
        hand: &HandJoints,
        field: &VectorField,
        task: &TaskWeights,
    ) -> Result<Preview, MotionError> {
        let limits = self.controller.limits();
        let plain = MotionTarget {
            id: 1,
            field: field.clone(),
            task: *task,
            joints: None,
            via: None,
            guard: None,
        };
        plain.validate(limits)?;
        let Some(attractor) = field.attractor else {
            return Err(MotionError::InvalidParameter {
                what: "preview",
                reason: "the field has no goal".into(),
            });
        };
        super::error::finite("start joints", start.iter())?;
        let first = self.rollout(start, hand, &plain);
        // Ways in: IK configurations for the goal from the start and from the preferred
        // posture with the upper arm rolled.
        let posture = self.controller.config().posture.q;
        let seeds = std::iter::once(*start).chain(self.config.rolls.iter().map(|&r| {
            let mut q = posture;
            q[2] = r;
            q
        }));
        let (ways, collided) =
            self.clear_configurations(hand, field, seeds.map(|seed| (attractor.goal, seed)));
        // An arrival that took most of the horizon is kept only if no way in does better: the
        // real arm, lagging a little differently, may not make it in time.
        Ok(self.try_ways(
            start,
            hand,
            &plain,
            first,
            ways,
            collided,
            self.config.horizon.mul_f64(COMFORTABLE),
        ))
    }

    /// The IK configurations that put the palm on each pose of `goals` (the IK seeded as each
    /// says), one of any two within 0.05 rad of each other, with no part of the body (the
    /// fingers at `hand`) inside a safety distance of `field`'s repellers; and whether some
    /// configuration was dropped for that.
    fn clear_configurations(
        &self,
        hand: &HandJoints,
        field: &VectorField,
        goals: impl Iterator<Item = (Isometry3<f64>, JointVector)>,
    ) -> (Vec<JointVector>, bool) {
        let mut fingers = self.controller.clone();
        fingers.set_hand(hand);
        let mut configurations: Vec<JointVector> = Vec::new();
        let mut collided = false;
        for (palm, seed) in goals {
            let Ok(Reach::Reachable { q, .. }) = self.reach.reach(&palm, Some(&seed)) else {
                continue;
            };
            if configurations.iter().any(|c| (c - q).amax() < 0.05) {
                continue;
            }
            if field.intrudes(&fingers.body_at(&q)) {
                collided = true;
                continue;
            }
            configurations.push(q);
        }
        (configurations, collided)
    }

    /// The answer after `first`, the rollout of `plain`: it, if it arrived within
    /// `comfortable`; else each of `ways` tried as [`MotionTarget::via`], the first that arrives
    /// within `comfortable` taken at once, the fastest arrival otherwise; and if none arrives,
    /// why not: no way in to try (no IK answer, or every one inside a safety distance,
    /// `collided`), or every run entered something, or some stalled.
    #[allow(clippy::too_many_arguments)]
    fn try_ways(
        &self,
        start: &JointVector,
        hand: &HandJoints,
        plain: &MotionTarget,
        first: Rollout,
        ways: Vec<JointVector>,
        collided: bool,
        comfortable: Duration,
    ) -> Preview {
        let mut rollouts = 1;
        let mut best: Option<(Duration, Preview)> = None;
        if let Some(arrived) = first.arrived(plain, rollouts) {
            if first.time <= comfortable {
                return arrived;
            }
            best = Some((first.time, arrived));
        }
        let mut closest = first.closer((f64::INFINITY, f64::INFINITY));
        let mut every_run_entered = first.entered;
        let tried = !ways.is_empty();
        for q in ways {
            let target = MotionTarget {
                via: Some(JointGoal::new(q)),
                ..plain.clone()
            };
            let run = self.rollout(start, hand, &target);
            rollouts += 1;
            if let Some(arrived) = run.arrived(&target, rollouts)
                && best.as_ref().is_none_or(|(time, _)| run.time < *time)
            {
                if run.time <= comfortable {
                    return arrived;
                }
                best = Some((run.time, arrived));
            }
            every_run_entered &= run.entered;
            closest = run.closer(closest);
        }
        if let Some((_, mut arrived)) = best {
            if let Preview::Arrives { rollouts: r, .. } = &mut arrived {
                *r = rollouts;
            }
            return arrived;
        }
        let why = match (tried, collided, every_run_entered) {
            (false, true, _) => Shortfall::EveryConfigurationCollides,
            (false, false, _) => Shortfall::NoConfiguration,
            (true, _, true) => Shortfall::Enters,
            (true, _, false) => Shortfall::Stalled,
        };
        Preview::Unreachable {
            why,
            closest,
            rollouts,
        }
    }

    /// Would the controller, from joints `start` with the hand at `hand`, make the joint move to
    /// `goal` keeping clear of `field`'s repellers (its attractor, if any, is not followed)? A
    /// joint move stops in front of an obstacle on its straight way (its clearance only removes
    /// the velocity toward it); where the plain move does, the ways tried are by the hand
    /// lifted straight up from where it starts ([`JOINT_MOVE_LIFTS`]), each an IK configuration
    /// clear of every safety distance, as [`MotionTarget::via`]. The answer's target goes to
    /// [`MotionHandle::follow`](crate::motion::MotionHandle::follow) as for a field.
    pub fn preview_joints(
        &self,
        start: &JointVector,
        hand: &HandJoints,
        goal: JointGoal,
        field: &VectorField,
    ) -> Result<Preview, MotionError> {
        let limits = self.controller.limits();
        let plain = MotionTarget {
            id: 1,
            field: field.clone(),
            task: TaskWeights::default(),
            joints: Some(goal),
            via: None,
            guard: None,
        };
        plain.validate(limits)?;
        super::error::finite("start joints", start.iter())?;
        let first = self.rollout(start, hand, &plain);
        let mount = &self.controller.config().mount;
        let palm = mount.hand(&self.controller.model().chain(start));
        let lifted = JOINT_MOVE_LIFTS.iter().map(|&lift| {
            let mut up = palm;
            up.translation.vector.z += lift;
            (up, *start)
        });
        let (ways, collided) = self.clear_configurations(hand, field, lifted);
        // Any arrival is taken as it comes (a joint move has no faster way to look for).
        Ok(self.try_ways(
            start,
            hand,
            &plain,
            first,
            ways,
            collided,
            self.config.horizon,
        ))
    }

    /// One rollout of `target` from `start`.
    fn rollout(&self, start: &JointVector, hand: &HandJoints, target: &MotionTarget) -> Rollout {
        let mut c = self.controller.clone();
        c.set_hand(hand);
        let cycle = c.config().cycle;
        let steps = (self.config.horizon.as_nanos() / cycle.as_nanos().max(1)) as usize;
        // The share of the gap to the command closed in one cycle.
        let lag = self.config.tracking_lag.as_secs_f64();
        let follow = if lag > 0.0 {
            1.0 - (-cycle.as_secs_f64() / lag).exp()
        } else {
            1.0
        };
        let mut state = ArmState {
            stamp: Duration::ZERO,
            q: *start,
            q_commanded: *start,
            torque_measured: JointVector::zeros(),
            torque_external: JointVector::zeros(),
            commanding: true,
        };
        let mut out = Rollout {
            time: Duration::ZERO,
            q: *start,
            clearance: f64::INFINITY,
            entered: false,
            arrived: false,
            error: (f64::INFINITY, f64::INFINITY),
        };
        for step in 0..steps {
            let Ok(command) = c.cycle(&state, target) else {
                break;
            };
            let p = c.progress();
            if p.target == target.id {
                out.clearance = out.clearance.min(p.clearance);
                // Entering a repeller, or coming inside its safety distance (checked every
                // 10 ms, where the reported clearance is small enough for it to matter): the
                // safety distance is the real arm's margin for swinging a little further than
                // the rollout's does (a fingertip the rollout took 3.5 mm over the table went
                // 2.3 mm into it on the simulated arm).
                let intruded = p.clearance < 0.0
                    || (step % 5 == 0
                        && p.clearance < SAFETY_CHECK_BELOW
                        && target.field.intrudes(&c.body_at(&state.q)));
                if intruded {
                    out.entered = true;
                    break;
                }
                out.error = (p.distance, p.angle);
                match p.status {
                    MotionStatus::Arrived => {
                        out.arrived = true;
                        break;
                    }
                    MotionStatus::Stalled | MotionStatus::Faulted => break,
                    _ => {}
                }
            }
            state.stamp += cycle;
            state.q += (command.q - state.q) * follow;
            state.q_commanded = command.q;
        }
        out.time = state.stamp;
        out.q = state.q;
        out
    }
}

/// What one rollout did.
struct Rollout {
    time: Duration,
    q: JointVector,
    clearance: f64,
    entered: bool,
    arrived: bool,
    error: (f64, f64),
}

impl Rollout {
    fn arrived(&self, target: &MotionTarget, rollouts: usize) -> Option<Preview> {
        (self.arrived && !self.entered).then(|| Preview::Arrives {
            target: Box::new(target.clone()),
            time: self.time,
            q: self.q,
            clearance: self.clearance,
            rollouts,
        })
    }

    /// The nearer of `other` and this rollout's last error (distance plus a tenth of the angle).
    fn closer(&self, other: (f64, f64)) -> (f64, f64) {
        let score = |e: (f64, f64)| e.0 + 0.1 * e.1;
        if score(self.error) < score(other) {
            self.error
        } else {
            other
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::{Attractor, PlaneRepeller};
    use nalgebra::{Translation3, UnitQuaternion, Vector3};
    use rosie_drivers::frames::RobotModel;

    const TABLE: f64 = 0.75;

    fn preview() -> (MotionPreview, JointVector, HandJoints) {
        let robot = RobotModel::default();
        let config = MotionConfig::for_robot(&robot);
        let ready = config.ready.q;
        (
            MotionPreview::new(robot.arm.clone(), config).unwrap(),
            ready,
            HandJoints::pinch_open(),
        )
    }

    fn palm_down(x: f64, y: f64, z: f64) -> VectorField {
        let down = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::PI);
        VectorField {
            attractor: Some(Attractor::new(Isometry3::from_parts(
                Translation3::new(x, y, z),
                down,
            ))),
            planes: vec![PlaneRepeller::table(TABLE)],
            spheres: vec![],
        }
    }

    #[test]
    fn a_goal_over_the_table_arrives_and_the_answer_is_the_same_every_time() {
        let (p, ready, hand) = preview();
        let field = palm_down(0.6, -0.1, TABLE + 0.2);
        let a = p
            .preview(&ready, &hand, &field, &TaskWeights::default())
            .unwrap();
        let Preview::Arrives {
            ref target,
            time,
            q,
            clearance,
            rollouts,
        } = a
        else {
            panic!("{a:?}")
        };
        assert_eq!(rollouts, 1, "the plain field gets there");
        assert!(target.via.is_none());
        assert!(time > Duration::from_millis(100) && time < Duration::from_secs(8));
        assert!(clearance > 0.0);
        // The joints it arrived with put the palm on the goal.
        let robot = RobotModel::default();
        let mount = rosie_drivers::ik::HandMount::from_robot(&robot);
        let palm = mount.hand(&robot.arm.chain(&q));
        let goal = field.attractor.unwrap().goal;
        assert!((palm.translation.vector - goal.translation.vector).norm() < 0.003);
        // Deterministic: a skill previews, then hands exactly this target over.
        let b = p
            .preview(&ready, &hand, &field, &TaskWeights::default())
            .unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn a_goal_with_the_fingers_in_the_table_is_unreachable_before_the_arm_moves() {
        let (p, ready, hand) = preview();
        // Palm down 5 cm over the table: the open fingers reach 13 cm past the palm.
        let r = p
            .preview(
                &ready,
                &hand,
                &palm_down(0.6, -0.1, TABLE + 0.05),
                &TaskWeights::default(),
            )
            .unwrap();
        assert!(
            matches!(
                r,
                Preview::Unreachable {
                    why: Shortfall::EveryConfigurationCollides,
                    ..
                }
            ),
            "{r:?}"
        );
    }

    #[test]
    fn a_goal_out_of_reach_has_no_configuration() {
        let (p, ready, hand) = preview();
        let r = p
            .preview(
                &ready,
                &hand,
                &palm_down(1.6, 0.0, TABLE + 0.2),
                &TaskWeights::default(),
            )
            .unwrap();
        assert!(
            matches!(
                r,
                Preview::Unreachable {
                    why: Shortfall::NoConfiguration,
                    ..
                }
            ),
            "{r:?}"
        );
    }

    /// From the folded start the plain field goes by the ready posture (the controller's own
    /// elbow flip) and takes most of the horizon; the preview then tries the joint-space ways
    /// in and hands over the faster one.
    #[test]
    fn from_the_folded_start_the_faster_way_in_is_chosen() {
        let (p, _, hand) = preview();
        let folded = JointVector::from_column_slice(&[-0.9, 0.35, 0.0, -1.75, 0.0, 0.9, 0.0]);
        let r = p
            .preview(
                &folded,
                &hand,
                &palm_down(0.6, -0.1, TABLE + 0.2),
                &TaskWeights::default(),
            )
            .unwrap();
        let Preview::Arrives {
            target,
            time,
            rollouts,
            ..
        } = r
        else {
            panic!("{r:?}")
        };
        assert!(rollouts > 1, "only the plain field was run");
        assert!(target.via.is_some(), "{target:?}");
        assert!(
            time < p.config.horizon.mul_f64(COMFORTABLE),
            "{time:?}: not faster than going by the ready posture"
        );
    }

    #[test]
    fn a_field_without_a_goal_or_a_bad_start_is_an_error() {
        let (p, ready, hand) = preview();
        let mut field = palm_down(0.6, -0.1, TABLE + 0.2);
        let mut bad = ready;
        bad[2] = f64::NAN;
        assert!(
            p.preview(&bad, &hand, &field, &TaskWeights::default())
                .is_err()
        );
        field.attractor = None;
        assert!(
            p.preview(&ready, &hand, &field, &TaskWeights::default())
                .is_err()
        );
    }
}
