//! The arm's control loop: field and IK at 240 Hz, joint commands integrated every 2 ms.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use triple_buffer::{Input, Output, triple_buffer};

use nalgebra::{Vector3, Vector6};
use rosie_drivers::arm_loop::{ArmCycle, CycleFlow};
use rosie_drivers::body::{BODY_PARTS, BodyPart, HandShape, RobotBody};
use rosie_drivers::frames::RobotModel;
use rosie_drivers::{
    ARM_CYCLE, Arm, ArmState, ChainFrames, DriverError, HandJoints, HandState, Jacobian,
    JointCommand, JointVector, Lwr4,
};
use serde::{Deserialize, Serialize};

use rosie_drivers::ik::{
    DlsConfig, HandMount, JointLimitWeighting, JointMotionLimits, JointRow, LimitFractions,
    PreferredPosture, TaskWeights, WeightedDls,
};

use super::arm_tap::ArmTap;
use super::body::ArmBody;
use super::error::{MotionError, finite, positive};
use super::field::{Braking, Repulsion, VectorField};
use super::joint_move::JointGoal;
use super::progress::{MotionPhase, MotionProgress, MotionStatus, ProgressConfig, ProgressMonitor};
use super::touch_guard::{TouchGuard, TouchWatch};

/// Everything that tunes the controller. [`MotionConfig::for_robot`] gives the seed robot's
/// values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotionConfig {
    /// The arm base in the world and the palm on the flange: where goals (palm poses in the
    /// world) are solved from.
    pub mount: HandMount,
    /// The robot's collision shapes, which the repellers keep clear.
    pub body: ArmBody,
    /// Damping and regularisation of the IK step.
    pub dls: DlsConfig,
    /// How much of the hardware's velocity and acceleration limits the shaping uses.
    pub limits: LimitFractions,
    /// How joint weights rise near the position limits.
    pub joint_weighting: JointLimitWeighting,
    /// The null-space posture (used while a Cartesian goal is set).
    pub posture: PreferredPosture,
    /// Arrival, stall and contact thresholds of the progress reports.
    pub progress: ProgressConfig,
    /// Rate of the field and IK (Hz).
    pub ik_rate: f64,
    /// The arm's command cycle.
    pub cycle: Duration,
    /// Largest lead of the commanded over the measured position a joint may build up (rad).
    pub max_lead: f64,
    /// Largest change per second of the hand's commanded linear velocity (m/s²): a smooth start.
    pub linear_acceleration: f64,
    /// Largest change per second of the hand's commanded angular velocity (rad/s²).
    pub angular_acceleration: f64,
    /// Weight of a link's repulsion row at full strength (against 1 for the hand task).
    pub link_weight: f64,
    /// Joint stiffness (Nm/rad) of every command; low, so the arm yields to contacts.
    pub stiffness: JointVector,
    /// Normalised joint damping of every command (as in [`JointCommand::damping`]).
    pub damping: JointVector,
    /// The joint move to the ready posture (`MotionHandle::move_to_ready`, and the way there
    /// before a Cartesian goal when the elbow is on the other branch or after a stall).
    pub ready: JointGoal,
    /// Go to the ready posture first when a Cartesian goal is set with joint 4 bent the other
    /// way from the preferred posture's by more than this (rad): the field cannot flip the
    /// elbow. `None`: never.
    pub elbow_flip: Option<f64>,
    /// The Cartesian goal is taken up once every joint is within this of the ready posture, or
    /// of a previewed way in ([`MotionTarget::via`]) (rad).
    pub ready_handover: f64,
    /// How long after the field asks the hand to slow it starts to (the IK step, the arm's lag
    /// behind its commands): the repellers on the hand reach out by the distance it covers in
    /// this time, and by its braking distance at `braking_deceleration`
    /// ([`Influence::braking`](crate::motion::Influence::braking)).
    pub braking_delay: Duration,
    /// The deceleration (m/s²) the repellers on the hand count on to stop a part short of
    /// their safety distance ([`Influence::braking`](crate::motion::Influence::braking)).
    pub braking_deceleration: f64,
}

impl MotionConfig {
    /// The defaults for the robot as modelled (mount from its nominal calibration).
    pub fn for_robot(model: &RobotModel) -> Self {
        let soft = JointCommand::soft(JointVector::zeros());
        Self {
            mount: HandMount::from_robot(model),
            body: ArmBody::for_robot(model),
            dls: DlsConfig::default(),
            limits: LimitFractions::default(),
            joint_weighting: JointLimitWeighting::default(),
            posture: PreferredPosture::default(),
            progress: ProgressConfig::default(),
            ik_rate: 240.0,
            cycle: ARM_CYCLE,
            max_lead: 0.25,
            linear_acceleration: 1.5,
            angular_acceleration: 5.0,
            link_weight: 4.0,
            stiffness: soft.stiffness,
            damping: soft.damping,
            ready: JointGoal::new(PreferredPosture::default().q),
            elbow_flip: Some(0.15),
            ready_handover: 0.1,
            // The preview's tracking lag (40 ms, `preview::TRACKING_LAG_MS`) and a 240 Hz IK
            // step (4 ms), rounded up.
            braking_delay: Duration::from_millis(50),
            // The hand's own acceleration limit above (`linear_acceleration`).
            braking_deceleration: 1.5,
        }
    }

    /// A [`MotionError`] unless every part is valid, every rate, time, lead, acceleration and
    /// weight finite and positive, and stiffness and damping finite.
    pub fn validate(&self) -> Result<(), MotionError> {
        self.mount.validate()?;
        self.body.validate()?;
        self.dls.validate()?;
        self.joint_weighting.validate()?;
        self.posture.validate()?;
        self.progress.validate()?;
        positive("IK rate", self.ik_rate)?;
        positive("cycle", self.cycle.as_secs_f64())?;
        positive("max lead", self.max_lead)?;
        positive("linear acceleration", self.linear_acceleration)?;
        positive("angular acceleration", self.angular_acceleration)?;
        positive("link weight", self.link_weight)?;
        finite("stiffness", self.stiffness.iter())?;
        finite("damping", self.damping.iter())?;
        if let Some(t) = self.elbow_flip {
            positive("elbow flip threshold", t)?;
        }
        positive("ready handover", self.ready_handover)?;
        finite("braking delay", [self.braking_delay.as_secs_f64()].iter())?;
        positive("braking deceleration", self.braking_deceleration)
    }
}

/// A goal for the loop: the field to follow and how to weigh the hand's task, or a joint move.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotionTarget {
    /// Identifies the goal in progress reports (0: none set yet).
    pub id: u64,
    /// The field the hand follows (world frame); during a joint move it only gives the reported
    /// clearance.
    pub field: VectorField,
    /// How the IK weighs the hand's position against its orientation.
    pub task: TaskWeights,
    /// A joint-space move: when set, the loop follows it and the field's attractor is not used
    /// (its repellers still keep the arm clear).
    #[serde(default)]
    pub joints: Option<JointGoal>,
    /// A joint-space move to make first, then the field (or the joint move `joints`): the way
    /// out of a local minimum that [`MotionPreview`](crate::motion::MotionPreview) found (a
    /// configuration the reach query gives for the goal; for a joint move, one with the hand
    /// lifted clear).
    #[serde(default)]
    pub via: Option<JointGoal>,
    /// Watch the finger torques while following this goal, inside the arm's cycle: a crossing
    /// holds the arm from that cycle on and is reported as
    /// [`MotionStatus::Touched`](crate::motion::MotionStatus::Touched) ([`TouchGuard`]).
    #[serde(default)]
    pub guard: Option<TouchGuard>,
}

impl MotionTarget {
    /// No goal, no repellers: hold still.
    pub fn hold(id: u64) -> Self {
        Self {
            id,
            field: VectorField::default(),
            task: TaskWeights::default(),
            joints: None,
            via: None,
            guard: None,
        }
    }

    /// A joint move to `goal`.
    pub fn joints(id: u64, goal: JointGoal) -> Self {
        Self {
            joints: Some(goal),
            ..Self::hold(id)
        }
    }

    /// Everything finite and in range; a joint goal inside `limits`.
    pub fn validate(&self, limits: &JointMotionLimits) -> Result<(), MotionError> {
        self.field.validate()?;
        self.task.validate()?;
        if let Some(g) = &self.joints {
            g.validate(limits)?;
        }
        if let Some(g) = &self.via {
            g.validate(limits)?;
        }
        if let Some(g) = &self.guard {
            g.validate()?;
        }
        Ok(())
    }
}

/// The controller proper: one call per 2 ms cycle.
///
/// Each 2 ms FRI cycle the [`MotionController`] gets the arm's measurement and returns one joint
/// command. About every 4.2 ms (240 Hz, on the measurement's own clock, so the virtual clock of
/// the simulator and the real one behave alike) it re-evaluates the vector field at the
/// *measured* pose and solves the weighted DLS for a joint velocity; every cycle it shapes that
/// velocity to the joint limits and integrates it into the commanded positions. The arm is in
/// joint impedance, so the commanded positions pull it along a spring; when a person or a contact
/// holds it back, the commanded positions are kept within a leash of the measured ones (no
/// wind-up that would snap the arm forward on release), and the field simply starts again from
/// wherever the arm is.
///
/// The first command after engaging repeats the arm's `q_commanded`, as FRI requires; after a
/// fault the controller disengages, mirrors the arm, and waits for `recover`.
///
/// **Joint moves and the ready posture.** Besides the field, the loop follows joint-space goals
/// ([`JointGoal`]; `MotionHandle::move_joints`, `move_to_ready`), with the same
/// shaping, leash and progress reports. It also takes the way by the ready posture *on its own*
/// when a Cartesian goal is set while joint 4 is bent the other way from the ready posture's
/// (the folded start beside the table), reporting [`MotionPhase::ToReady`], and hands over to the
/// field once within `ready_handover` of it. This is the controller's decision, not the skill's,
/// because only the loop sees the measured joints (skills see distances and a status), the
/// branch can change under it (a push, a previous joint move), and every skill that sets a goal
/// would otherwise have to remember the same precondition; a skill that wants the arm out of
/// the way still calls `move_to_ready` itself.
///
/// **Local minima are reported, and resolved ahead of time.** For some goals (e.g. a side
/// approach turned by about ±2.75 rad, the palm facing back toward the robot) the field drives
/// the wrist against its limit and the hand stops a few centimetres short: `Stalled`. The loop
/// does not search for a way out on the real-time thread; the skill asks
/// [`MotionPreview`](crate::motion::MotionPreview) before it moves, which runs this controller
/// ahead of time and, where the plain field stalls, finds a joint-space way in
/// ([`MotionTarget::via`]: a configuration the reach query gives for the goal, the joint move
/// there kept clear of the repellers, then the field for the last centimetres), and
/// [`Pursuit`](crate::motion::Pursuit) asks again from wherever the arm stalls.
///
/// [`motion_loop`] splits the controller into the two halves that live on different threads: the
/// [`MotionHandle`] the async skill keeps (set a goal, read progress, recover) and the
/// [`MotionDriver`], an [`ArmCycle`] the arm backend runs once per measurement — the FRI
/// backend's device-paced thread, or the simulator's physics step (see
/// [`rosie_drivers::arm_loop`]). They talk through lock-free triple buffers only (the
/// `triple_buffer` crate): the loop never waits for a skill, never frees memory (a replaced goal
/// is dropped on the skill's side, when its slot is overwritten), and only the newest goal and
/// the newest progress report matter.
#[derive(Debug, Clone)]
pub struct MotionController {
    model: Lwr4,
    config: MotionConfig,
    limits: JointMotionLimits,
    dls: WeightedDls,
    monitor: ProgressMonitor,
    target_id: u64,
    engaged: bool,
    q_cmd: JointVector,
    v_cmd: JointVector,
    v_ik: JointVector,
    twist: Vector6<f64>,
    next_ik: Duration,
    rows: [JointRow; BODY_PARTS],
    phase: MotionPhase,
    hand: HandShape,
    hand_joints: HandJoints,
}

/// What one field + IK step found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkStep {
    /// Joint velocity wanted (rad/s), before the limits.
    pub qd: JointVector,
    /// Distance (m) and angle (rad) of the hand to the goal, if there is one.
    pub goal_error: Option<(f64, f64)>,
    /// Smallest clearance of the body's parts to the repellers that act on them (m; infinite
    /// with none; for a sphere too far to matter, a lower bound of it).
    pub clearance: f64,
    /// Smallest singular value of the weighted Jacobian (small: near a singularity).
    pub sigma_min: f64,
}

impl MotionController {
    /// A controller for the arm `model` with `config`; a [`MotionError`] if the configuration
    /// is invalid or its ready posture lies outside the joint limits.
    pub fn new(model: Lwr4, config: MotionConfig) -> Result<Self, MotionError> {
        config.validate()?;
        let limits = JointMotionLimits::new(&model.limits, &config.limits)?;
        config.ready.validate(&limits)?;
        let dls = WeightedDls::new(config.dls)?;
        Ok(Self {
            model,
            limits,
            dls,
            monitor: ProgressMonitor::new(config.progress),
            target_id: 0,
            engaged: false,
            q_cmd: JointVector::zeros(),
            v_cmd: JointVector::zeros(),
            v_ik: JointVector::zeros(),
            twist: Vector6::zeros(),
            next_ik: Duration::ZERO,
            rows: [JointRow {
                row: JointVector::zeros(),
                velocity: 0.0,
                weight: 0.0,
            }; BODY_PARTS],
            phase: MotionPhase::Cartesian,
            hand: config.body.hand_shape(&config.body.initial_hand),
            hand_joints: config.body.initial_hand,
            config,
        })
    }

    /// The hand's joints as last measured: the finger capsules the repellers act on follow the
    /// pre-shape. Re-posed only when a joint moved by more than a milliradian.
    pub fn set_hand(&mut self, joints: &HandJoints) {
        let moved = joints
            .to_array()
            .iter()
            .zip(self.hand_joints.to_array())
            .any(|(a, b)| (a - b).abs() > 1e-3);
        if moved && joints.to_array().iter().all(|v| v.is_finite()) {
            self.hand_joints = *joints;
            self.hand = self.config.body.hand_shape(joints);
        }
    }

    /// The arm's kinematic model.
    pub fn model(&self) -> &Lwr4 {
        &self.model
    }

    /// The robot's body at arm joints `q`, the fingers as last measured (world frame).
    pub fn body_at(&self, q: &JointVector) -> RobotBody {
        self.config
            .body
            .pose(&self.model.chain(q), &self.config.mount, &self.hand)
    }

    /// The configuration it was made with.
    pub fn config(&self) -> &MotionConfig {
        &self.config
    }

    /// The arm's limits as the shaping applies them (scaled by [`MotionConfig::limits`]).
    pub fn limits(&self) -> &JointMotionLimits {
        &self.limits
    }

    /// The latest progress report.
    pub fn progress(&self) -> MotionProgress {
        self.monitor.last()
    }

    /// The commanded position and velocity of the last cycle.
    pub fn commanded(&self) -> (JointVector, JointVector) {
        (self.q_cmd, self.v_cmd)
    }

    /// The joint velocity the last IK step asked for (before the limits).
    pub fn ik_velocity(&self) -> JointVector {
        self.v_ik
    }

    /// One 2 ms cycle: the command for this measurement, following `target`.
    pub fn cycle(
        &mut self,
        state: &ArmState,
        target: &MotionTarget,
    ) -> Result<JointCommand, MotionError> {
        finite("measured joint position", state.q.iter())?;
        finite("commanded joint position", state.q_commanded.iter())?;
        if target.id != self.target_id {
            // A target handed in directly (not through `MotionHandle`, which checks it) is
            // checked once, when it is new: too many repellers, a NaN goal or a joint goal out
            // of the limits is an error, not a panic or a NaN command.
            target.validate(&self.limits)?;
            self.target_id = target.id;
            let has_goal = target.joints.is_some() || target.field.attractor.is_some();
            self.monitor.retarget(target.id, state.stamp, has_goal);
            self.phase = if target.via.is_some()
                && (target.joints.is_some() || target.field.attractor.is_some())
            {
                MotionPhase::Via
            } else if target.joints.is_some() {
                MotionPhase::Joint
            } else if target.field.attractor.is_some() && target.via.is_some() {
                MotionPhase::Via
            } else if target.field.attractor.is_some() && self.needs_elbow_flip(&state.q) {
                MotionPhase::ToReady
            } else {
                MotionPhase::Cartesian
            };
            // Measure the new goal at once rather than at the next 240 Hz tick.
            self.next_ik = state.stamp;
            if !has_goal && self.engaged {
                // A hold (a halted skill, a skill giving up): stop heading anywhere from this
                // cycle on, braking at the arm's acceleration limit.
                self.brake_now(state.stamp);
            }
        }
        let dt = self.config.cycle.as_secs_f64();
        self.monitor.torque(&state.torque_external, dt);
        if !state.commanding || !self.engaged {
            // Mirror the controller: the first command repeats what it is commanded to.
            self.engaged = state.commanding;
            self.q_cmd = state.q_commanded;
            self.v_cmd = JointVector::zeros();
            self.v_ik = JointVector::zeros();
            self.twist = Vector6::zeros();
            self.next_ik = state.stamp;
            if !state.commanding {
                self.monitor.fault(state.stamp);
            }
            return Ok(self.command());
        }
        let lead = (self.q_cmd - state.q).amax();
        if state.stamp >= self.next_ik {
            let period = Duration::from_secs_f64(1.0 / self.config.ik_rate);
            self.next_ik = (self.next_ik + period).max(state.stamp);
            self.v_ik = self.tick(state, target, lead)?;
        }
        // Leash: no joint runs further ahead of the measured arm than `max_lead`.
        let mut wanted = self.v_ik;
        for i in 0..7 {
            let ahead = self.q_cmd[i] - state.q[i];
            if ahead.abs() > self.config.max_lead && wanted[i] * ahead > 0.0 {
                wanted[i] = 0.0;
            }
        }
        self.v_cmd = self.limits.shape(&self.q_cmd, &self.v_cmd, &wanted, dt);
        self.q_cmd += self.v_cmd * dt;
        Ok(self.command())
    }

    /// One 240 Hz tick: the joint velocity wanted, by phase, and the progress report.
    fn tick(
        &mut self,
        state: &ArmState,
        target: &MotionTarget,
        lead: f64,
    ) -> Result<JointVector, MotionError> {
        let now = state.stamp;
        let via = match self.phase {
            MotionPhase::ToReady => Some(self.config.ready),
            MotionPhase::Via => target.via,
            _ => None,
        };
        if via.is_some_and(|g| g.error(&state.q) <= self.config.ready_handover) {
            // There: take up the goal (a joint goal, or the Cartesian one with a smooth start),
            // with a full stall time.
            self.phase = if target.joints.is_some() && self.phase == MotionPhase::Via {
                MotionPhase::Joint
            } else {
                MotionPhase::Cartesian
            };
            self.twist = Vector6::zeros();
            self.monitor.restart(now);
        }
        let goal = match self.phase {
            MotionPhase::Joint => target.joints,
            MotionPhase::ToReady | MotionPhase::Via => via,
            MotionPhase::Cartesian => None,
        };
        if let Some(goal) = goal {
            let chain = self.model.chain(&state.q);
            let mount = &self.config.mount;
            let body = self.config.body.pose(&chain, mount, &self.hand);
            let clearance = target.field.clearance(&body);
            let hand = mount.hand(&chain);
            let cartesian = target.field.attractor.as_ref().map(|a| a.error(&hand));
            let sigma = self.monitor.last().sigma_min;
            self.monitor.update_joint(
                now,
                self.phase,
                goal.error(&state.q),
                goal.tolerance,
                cartesian,
                clearance,
                sigma,
                lead,
            );
            let qd = goal.velocity(&state.q);
            // Kept clear where the arm is being taken: the commanded joints, which lead the
            // compliant arm's measured ones.
            let guard_chain = self.model.chain(&self.q_cmd);
            let guard = self.config.body.pose(&guard_chain, mount, &self.hand);
            return Ok(self.keep_clear(&guard_chain, &guard, &body, &target.field, &qd));
        }
        let step = self.ik_step(&state.q, target)?;
        self.monitor
            .update(now, step.goal_error, step.clearance, step.sigma_min, lead);
        Ok(step.qd)
    }

    /// A joint move's velocity `qd`, changed as little as it can be (least squares) so that no
    /// part of `body` (or of `measured`) the field's repellers act on heads into one, and one
    /// inside a safety distance moves out (`Repulsion::push_out`, weighted by the strength),
    /// where it would not already: the ready move and a way in go around known obstacles too,
    /// rather than through them.
    fn keep_clear(
        &mut self,
        chain: &ChainFrames,
        body: &RobotBody,
        measured: &RobotBody,
        field: &VectorField,
        qd: &JointVector,
    ) -> JointVector {
        let mut h = nalgebra::SMatrix::<f64, 7, 7>::identity();
        let mut g = *qd;
        let mut any = false;
        for (k, (part, shape)) in body.parts().enumerate() {
            let mut nearest = f64::INFINITY;
            let Some((r, witness)) = stronger(
                field.repulsion(part, shape, &mut nearest),
                field.repulsion(part, &measured.shapes[k], &mut nearest),
            ) else {
                continue;
            };
            let row = clearance_row(&self.config.mount, chain, part, &witness, &r.normal);
            // One-sided, as the field's rows: held from heading in, pushed out only inside the
            // safety distance (a push across the whole range would hold the arm off a way-in
            // configuration whose fingertips sit inside the table's range but clear of it).
            if row.dot(qd) >= r.push_out {
                continue;
            }
            let w = KEEP_CLEAR_WEIGHT * r.strength;
            h += row * row.transpose() * w;
            g += row * (r.push_out * w);
            any = true;
        }
        if !any {
            return *qd;
        }
        h.cholesky().map_or(*qd, |c| c.solve(&g))
    }

    /// Joint 4 is bent the other way from the ready posture's: the field cannot get there.
    fn needs_elbow_flip(&self, q: &JointVector) -> bool {
        let ready = self.config.ready.q[3];
        self.config
            .elbow_flip
            .is_some_and(|t| q[3] * ready.signum() < -t)
    }

    /// Stop heading anywhere from this cycle on: the IK's velocity and the attractor's twist are
    /// dropped at once (not at the next 240 Hz tick), so the limits' shaping brakes the
    /// commanded motion from the next command, at the arm's acceleration limit (a stop in one
    /// cycle would be a jump the arm refuses). What a tripped finger watch does.
    pub fn brake_now(&mut self, now: Duration) {
        self.v_ik = JointVector::zeros();
        self.twist = Vector6::zeros();
        self.phase = MotionPhase::Cartesian;
        self.next_ik = now + Duration::from_secs_f64(1.0 / self.config.ik_rate);
    }

    /// The arm stopped itself: disengage until it commands again.
    pub fn fault(&mut self, now: Duration) {
        self.engaged = false;
        self.monitor.fault(now);
    }

    fn command(&self) -> JointCommand {
        JointCommand {
            q: self.q_cmd,
            stiffness: self.config.stiffness,
            damping: self.config.damping,
        }
    }

    /// One field + IK step at the measured joints `q`: the joint velocity the field asks for.
    /// Public so that it can be benchmarked and inspected; [`cycle`](Self::cycle) calls it at
    /// the IK rate.
    pub fn ik_step(
        &mut self,
        q: &JointVector,
        target: &MotionTarget,
    ) -> Result<IkStep, MotionError> {
        let mount = &self.config.mount;
        let chain = self.model.chain(q);
        let hand = mount.hand(&chain);
        let field = &target.field;
        let dt = 1.0 / self.config.ik_rate;

        // The attractor's twist, with a smooth start.
        let wanted = field
            .attractor
            .as_ref()
            .map_or_else(Vector6::zeros, |a| a.twist(&hand));
        let dv = wanted - self.twist;
        let lin = limit_norm(
            &dv.fixed_rows::<3>(0).into_owned(),
            self.config.linear_acceleration * dt,
        );
        let ang = limit_norm(
            &dv.fixed_rows::<3>(3).into_owned(),
            self.config.angular_acceleration * dt,
        );
        self.twist += Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z);

        // Repellers: modulate the hand's velocity for the palm and fingers, rows for the links.
        // Kept clear where the arm is commanded to (its commands lead the compliant arm) and
        // where it is measured (it may swing past a command that turned back): each repeller
        // acts on whichever pose of a part is nearer it.
        let guard_q = if self.engaged { self.q_cmd } else { *q };
        let guard_chain = self.model.chain(&guard_q);
        let body = self.config.body.pose(&guard_chain, mount, &self.hand);
        let measured = self.config.body.pose(&chain, mount, &self.hand);
        let mut v_hand = self.twist.fixed_rows::<3>(0).into_owned();
        let w_hand = self.twist.fixed_rows::<3>(3).into_owned();
        let mut n_rows = 0;
        // The hand's parts with the hand at the goal: each repeller holds a part back only
        // where it would come nearer than it will be there (`Influence::up_to`).
        let at_goal = field.attractor.as_ref().map(|a| {
            let flange_in_world = a.goal * mount.palm_in_flange.inverse();
            let placed = HandMount {
                arm_base_in_world: flange_in_world * guard_chain.flange.inverse(),
                palm_in_flange: mount.palm_in_flange,
            };
            self.config.body.pose(&guard_chain, &placed, &self.hand)
        });
        // The hand's Jacobian in the world frame.
        let hand_in_arm_base = mount.arm_base_in_world.inverse() * hand;
        let jb = Lwr4::jacobian_of_point(&chain, &hand_in_arm_base.translation.vector, 7);
        let r = mount.arm_base_in_world.rotation.to_rotation_matrix();
        let mut jw = Jacobian::zeros();
        jw.fixed_rows_mut::<3>(0)
            .copy_from(&(r.matrix() * jb.fixed_rows::<3>(0)));
        jw.fixed_rows_mut::<3>(3)
            .copy_from(&(r.matrix() * jb.fixed_rows::<3>(3)));

        // How the hand moves now (the commanded joint velocity through its Jacobian), for the
        // repellers' braking distances.
        let moving = jw * self.v_cmd;
        let braking = Braking {
            linear: moving.fixed_rows::<3>(0).into_owned(),
            angular: moving.fixed_rows::<3>(3).into_owned(),
            deceleration: self.config.braking_deceleration,
            delay: self.config.braking_delay.as_secs_f64(),
        };
        // The clearance reported: the smallest of every part's to every repeller that acts on
        // it (a sphere passed over counted at a lower bound of it).
        let mut clearance = f64::INFINITY;
        // The farthest a hand part can be from the measured palm: the hand's extent, and how far
        // the commanded palm is from the measured one.
        let lever = HAND_REACH
            + (body.palm_centre() - measured.palm_centre()).norm()
            + (hand.translation.vector - measured.palm_centre()).norm();
        for (k, (part, shape)) in body.parts().enumerate() {
            if part.on_hand() {
                let goal_shape = at_goal.as_ref().map(|b| &b.shapes[k]);
                let mut strongest = None;
                v_hand = field.modulate_part(
                    part,
                    shape,
                    Some(&measured.shapes[k]),
                    goal_shape,
                    &hand.translation.vector,
                    lever,
                    &v_hand,
                    &w_hand,
                    &braking,
                    &mut clearance,
                    &mut strongest,
                );
                // The modulated twist is what the hand is asked for; near a singularity the
                // joints cannot give it, so the part also gets a row of its own, as a link does:
                // held from coming nearer, pushed out inside the safety distance.
                if let Some((r, witness)) = strongest {
                    // Weighed as a joint move's clearance is, not as a link's: the hand task
                    // itself is what drives the part in (a turn swinging a fingertip down), and
                    // at the links' weight of 4 it won. The full weight from the edge of the
                    // range, not ramped with the strength: ramped (a development A/B, one line
                    // changed), the teapot's Table-I run reached 16 of 20 grasps, not 17 (the
                    // goal benchmark was the same).
                    // A row only holds where the part heads in faster than it may.
                    self.rows[n_rows] = JointRow {
                        row: clearance_row(mount, &chain, part, &witness, &r.normal),
                        velocity: r.push_out,
                        weight: KEEP_CLEAR_WEIGHT,
                    };
                    n_rows += 1;
                }
            } else if let Some((r, witness)) = stronger(
                field.repulsion(part, shape, &mut clearance),
                field.repulsion(part, &measured.shapes[k], &mut clearance),
            ) {
                // Held from coming nearer across the range; pushed out only inside the safety
                // distance (`Repulsion::push_out`).
                self.rows[n_rows] = JointRow {
                    row: clearance_row(mount, &chain, part, &witness, &r.normal),
                    velocity: r.push_out,
                    weight: self.config.link_weight * r.strength,
                };
                n_rows += 1;
            }
        }
        // Each sphere turns the part of the velocity it removes along its surface, and a push
        // adds to it: over many repellers in a row that can compound. The hand never goes
        // faster than it was asked to plus the strongest push-out.
        let cap = self.twist.fixed_rows::<3>(0).norm() + field.max_push();
        let speed = v_hand.norm();
        if speed > cap {
            v_hand *= cap / speed;
        }
        let mut twist = self.twist;
        twist.fixed_rows_mut::<3>(0).copy_from(&v_hand);

        let weights = self.config.joint_weighting.weights(q, &self.limits);
        let posture = if field.attractor.is_some() {
            self.config
                .posture
                .pull(q, &self.config.joint_weighting, &self.limits)
        } else {
            JointVector::zeros()
        };
        // The links' rows are one-sided: a link may move away from a repeller freely. Each row
        // asks for the larger of its push-out and what the solution without the rows gives the
        // link along it, so a row only holds a link back that would come nearer, and it changes
        // continuously with the arm's state (not switched on and off by a test).
        let sigma = self.dls.sigma_min(&jw, &target.task, &weights);
        let solution = if n_rows == 0 {
            self.dls
                .solve_at(&jw, &twist, &target.task, &weights, &[], &posture, sigma)?
        } else {
            let free =
                self.dls
                    .solve_at(&jw, &twist, &target.task, &weights, &[], &posture, sigma)?;
            let mut holds = false;
            for r in &mut self.rows[..n_rows] {
                let along = r.row.dot(&free.qd);
                holds |= along < r.velocity;
                r.velocity = r.velocity.max(along);
            }
            // With no row holding a link back, every row asks for what the free solution
            // already gives: it is the answer, and the second solve is saved.
            if holds {
                self.dls.solve_at(
                    &jw,
                    &twist,
                    &target.task,
                    &weights,
                    &self.rows[..n_rows],
                    &posture,
                    sigma,
                )?
            } else {
                free
            }
        };
        Ok(IkStep {
            qd: solution.qd,
            goal_error: field.attractor.as_ref().map(|a| a.error(&hand)),
            clearance,
            sigma_min: solution.sigma_min,
        })
    }
}

/// Every part of the hand (palm box, finger capsules with their radius) lies within this of
/// the palm box's centre (m): the box's half-diagonal is 8.4 cm and the open fingers reach
/// 14 cm past the palm surface, 2 cm from the centre; 0.2 m bounds both with room for any
/// pre-shape.
const HAND_REACH: f64 = 0.2;

/// The joint-space row of a part's velocity along `normal` (world) at `witness` (world, a point
/// of `part`): `nᵀ J_p` in the arm-base frame, `J_p` the point's linear Jacobian through the
/// joints that move the part, at `chain`.
fn clearance_row(
    mount: &HandMount,
    chain: &ChainFrames,
    part: BodyPart,
    witness: &Vector3<f64>,
    normal: &Vector3<f64>,
) -> JointVector {
    let at = mount
        .arm_base_in_world
        .inverse_transform_point(&nalgebra::Point3::from(*witness));
    let jp = Lwr4::jacobian_of_point(chain, &at.coords, part.moving_joints());
    jp.fixed_rows::<3>(0).transpose() * (mount.arm_base_in_world.rotation.inverse() * normal)
}

/// The stronger of two repulsions of one part (at its commanded and its measured pose).
fn stronger(
    a: Option<(Repulsion, Vector3<f64>)>,
    b: Option<(Repulsion, Vector3<f64>)>,
) -> Option<(Repulsion, Vector3<f64>)> {
    match (a, b) {
        (Some(a), Some(b)) => Some(if b.0.strength > a.0.strength { b } else { a }),
        (a, b) => a.or(b),
    }
}

/// Weight of a part's clearance against the joint move's own velocity in
/// [`MotionController::keep_clear`] (per (m/s)² against per (rad/s)²), at full strength: 100, so
/// that a part heading into a repeller is turned away almost entirely (98 % of its velocity
/// toward it removed, for a point about 0.7 m out along the arm); at the field's link weight of 4
/// only two thirds was, and a fingertip on a joint-space way in dipped a fraction of a
/// millimetre into the table (`examples/reach_benchmark.rs`, seed 99).
const KEEP_CLEAR_WEIGHT: f64 = 100.0;

fn limit_norm(v: &Vector3<f64>, max: f64) -> Vector3<f64> {
    let n = v.norm();
    if n > max { v * (max / n) } else { *v }
}

/// The loop's half: runs one cycle per call on the loop's thread.
pub struct MotionDriver {
    controller: MotionController,
    targets: Output<MotionTarget>,
    progress: Input<MotionProgress>,
    recover: Arc<AtomicU64>,
    recovered: u64,
    /// The finger watch of the goal being followed, if it has a guard.
    watch: Option<TouchWatch>,
    /// What the loop follows once the watch tripped: no goal, the tripped goal's id.
    holding: Option<MotionTarget>,
    /// The mission log's arm channels, when the run records one.
    tap: Option<ArmTap>,
    /// The latest error a cycle ended in, for the skill to name.
    faults: Input<Option<ArmFault>>,
}

/// The error a cycle of the arm's loop ended in, as the skill gets to read it: a progress report
/// only says `Faulted`; this says why (a limit, a lost link, the controller leaving command
/// mode).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArmFault {
    /// Stamp of the last progress report before the fault.
    pub after: Duration,
    /// The error, as text.
    pub reason: String,
}

/// The skill's half: set goals, read progress, acknowledge faults.
pub struct MotionHandle {
    limits: JointMotionLimits,
    ready: JointGoal,
    targets: Input<MotionTarget>,
    progress: Output<MotionProgress>,
    recover: Arc<AtomicU64>,
    next_id: u64,
    faults: Output<Option<ArmFault>>,
}

/// A controller split into the skill's [`MotionHandle`] and the loop's [`MotionDriver`].
pub fn motion_loop(
    model: Lwr4,
    config: MotionConfig,
) -> Result<(MotionHandle, MotionDriver), MotionError> {
    let controller = MotionController::new(model, config)?;
    let limits = controller.limits().clone();
    let ready = controller.config().ready;
    let (tw, tr) = triple_buffer(&MotionTarget::hold(0));
    let (pw, pr) = triple_buffer(&MotionProgress::idle());
    let recover = Arc::new(AtomicU64::new(0));
    let (fw, fr) = triple_buffer(&None);
    Ok((
        MotionHandle {
            limits,
            ready,
            targets: tw,
            progress: pr,
            recover: recover.clone(),
            next_id: 1,
            faults: fr,
        },
        MotionDriver {
            controller,
            targets: tr,
            progress: pw,
            recover,
            recovered: 0,
            watch: None,
            holding: None,
            tap: None,
            faults: fw,
        },
    ))
}

impl MotionDriver {
    /// One 2 ms cycle on `arm`: read, compute, write, report. Never blocks beyond the arm's own
    /// `read`; a fault is reported as [`MotionStatus::Faulted`] and returned. Without a hand
    /// reading a goal's finger watch sees nothing (see [`run_with_hand`](Self::run_with_hand)).
    pub fn run_once(&mut self, arm: &mut dyn Arm) -> Result<MotionProgress, MotionError> {
        self.run_with_hand(arm, None)
    }

    /// [`run_once`](Self::run_once) with the hand's newest reading: the fingers' capsules follow
    /// it, and a goal's [`TouchGuard`] watches its torques in this very cycle.
    pub fn run_with_hand(
        &mut self,
        arm: &mut dyn Arm,
        hand: Option<&HandState>,
    ) -> Result<MotionProgress, MotionError> {
        if let Some(h) = hand {
            self.controller.set_hand(&h.joints);
        }
        let wanted = self.recover.load(Ordering::Acquire);
        let result = if wanted != self.recovered {
            self.recovered = wanted;
            // A recovery that fails (FRI refusing command mode) is reported like a failed
            // cycle: the skill reads why.
            let recovered = arm.recover().map_err(MotionError::from);
            if recovered.is_ok() {
                self.faults.write(None);
            }
            recovered.and_then(|()| self.cycle(arm, hand))
        } else {
            self.cycle(arm, hand)
        };
        let mut progress = match &result {
            Ok(_) => self.controller.progress(),
            Err(e) => {
                // Only on the cycle that failed: the text is made (and allocated) once per fault.
                let after = self.controller.progress().stamp;
                self.faults.write(Some(ArmFault {
                    after,
                    reason: e.to_string(),
                }));
                self.controller.progress_faulted()
            }
        };
        if let Ok(q) = &result {
            progress.joints = *q;
        }
        if let Some(touch) = self.watch.as_ref().and_then(TouchWatch::touch)
            && progress.target == self.watch.as_ref().map_or(0, TouchWatch::goal)
        {
            progress.touch = Some(touch);
            if progress.status != MotionStatus::Faulted {
                progress.status = MotionStatus::Touched;
            }
        }
        self.progress.write(progress);
        result.map(|_| progress)
    }

    /// One cycle; the measured joints it ran on.
    fn cycle(
        &mut self,
        arm: &mut dyn Arm,
        hand: Option<&HandState>,
    ) -> Result<JointVector, MotionError> {
        let state = arm.read()?;
        let target = self.targets.read();
        // The finger watch belongs to the goal that asked for it; a new goal drops it.
        match (&target.guard, &self.watch) {
            (Some(g), w) if w.as_ref().is_none_or(|w| w.goal() != target.id) => {
                self.watch = Some(TouchWatch::new(target.id, *g));
                self.holding = None;
            }
            (None, Some(_)) => {
                self.watch = None;
                self.holding = None;
            }
            _ => {}
        }
        if let (Some(watch), Some(h)) = (self.watch.as_mut(), hand)
            && self.holding.is_none()
            && watch.feed(h, &state.q).is_some()
        {
            self.controller.brake_now(state.stamp);
            self.holding = Some(MotionTarget::hold(target.id));
        }
        let following = self.holding.as_ref().unwrap_or(target);
        let command = match self.controller.cycle(&state, following) {
            Ok(c) => c,
            Err(e) => {
                self.controller.fault(state.stamp);
                return Err(e);
            }
        };
        if let Err(e) = arm.write(&command) {
            self.controller.fault(state.stamp);
            return Err(e.into());
        }
        if let Some(tap) = &self.tap {
            tap.cycle(&state, &command, hand, self.watch.as_ref());
        }
        Ok(state.q)
    }

    /// Record every cycle to a mission log's arm channels from now on.
    pub fn record_to(&mut self, tap: ArmTap) {
        self.tap = Some(tap);
    }

    /// The hand's measured joints, for the finger capsules ([`MotionController::set_hand`]);
    /// the arm backend's cycle passes them on its own.
    pub fn set_hand(&mut self, joints: &HandJoints) {
        self.controller.set_hand(joints);
    }

    /// The controller it runs, to inspect its state.
    pub fn controller(&self) -> &MotionController {
        &self.controller
    }
}

/// The driver as the arm backend's cycle: the FRI thread, or the simulator's physics step, runs
/// it once per measurement, with the hand's newest reading. A fault the arm reports (a limit, a
/// refused command) keeps the loop running — the driver holds the arm and reports `Faulted`
/// until recovered — but a lost link ends it.
impl ArmCycle for MotionDriver {
    fn run_cycle(&mut self, arm: &mut dyn Arm, hand: Option<&HandState>) -> CycleFlow {
        match self.run_with_hand(arm, hand) {
            Err(MotionError::Arm(DriverError::ConnectionLost { .. })) => CycleFlow::Stop,
            _ => CycleFlow::Continue,
        }
    }
}

impl MotionController {
    fn progress_faulted(&self) -> MotionProgress {
        let mut p = self.monitor.last();
        p.status = MotionStatus::Faulted;
        p
    }
}

impl MotionHandle {
    /// Follow `field` from the next cycle on (the field may be changed at any time). Returns the
    /// id progress reports will carry. An invalid field (a NaN goal, a negative radius) is
    /// refused and the loop keeps its current goal.
    pub fn move_to(&mut self, field: VectorField, task: TaskWeights) -> Result<u64, MotionError> {
        self.send(MotionTarget {
            id: self.next_id,
            field,
            task,
            joints: None,
            via: None,
            guard: None,
        })
    }

    /// Follow `target` (its id is replaced by a fresh one, which is returned): a field, with a
    /// joint-space way first if it has a `via` — what [`MotionPreview`](crate::motion::MotionPreview)
    /// found. Refused, and the current goal kept, if it is invalid.
    pub fn follow(&mut self, mut target: MotionTarget) -> Result<u64, MotionError> {
        target.id = self.next_id;
        self.send(target)
    }

    /// Move in joint space to `goal` (see [`JointGoal`]); `Arrived` once every
    /// joint is within its tolerance. A goal outside the joint limits (less the driver's margin)
    /// or not finite is refused and the loop keeps its current goal.
    pub fn move_joints(&mut self, goal: JointGoal) -> Result<u64, MotionError> {
        self.send(MotionTarget::joints(self.next_id, goal))
    }

    /// Move in joint space to `goal` keeping clear of `field`'s repellers (its attractor, if
    /// any, only gives the reported distance): the ready move, or one out of the camera's view,
    /// around the obstacles perception knows. Refused, and the current goal kept, if either is
    /// invalid.
    pub fn move_joints_avoiding(
        &mut self,
        goal: JointGoal,
        field: VectorField,
    ) -> Result<u64, MotionError> {
        self.send(MotionTarget {
            field,
            ..MotionTarget::joints(self.next_id, goal)
        })
    }

    /// [`move_joints_avoiding`](Self::move_joints_avoiding) to the ready posture.
    pub fn move_to_ready_avoiding(&mut self, field: VectorField) -> Result<u64, MotionError> {
        self.move_joints_avoiding(self.ready, field)
    }

    /// Move in joint space to the ready posture (`MotionConfig::ready`).
    pub fn move_to_ready(&mut self) -> u64 {
        let id = self.take_id();
        self.targets.write(MotionTarget::joints(id, self.ready));
        id
    }

    fn send(&mut self, target: MotionTarget) -> Result<u64, MotionError> {
        target.validate(&self.limits)?;
        let id = self.take_id();
        self.targets.write(target);
        Ok(id)
    }

    /// Drop the goal and the repellers: the arm brakes and holds.
    pub fn hold(&mut self) -> u64 {
        let id = self.take_id();
        self.targets.write(MotionTarget::hold(id));
        id
    }

    /// The id of the next goal, used up.
    fn take_id(&mut self) -> u64 {
        let id = self.next_id;
        self.next_id += 1;
        id
    }

    /// The newest progress report.
    pub fn progress(&mut self) -> MotionProgress {
        *self.progress.read()
    }

    /// The latest error a cycle of the loop ended in (a refused command, a lost link, a
    /// recovery the arm refused), if any since the loop started or last recovered.
    pub fn last_fault(&mut self) -> Option<ArmFault> {
        self.faults.read().clone()
    }

    /// Acknowledge a fault: the loop recovers the arm at its next cycle.
    pub fn recover(&self) {
        self.recover.fetch_add(1, Ordering::AcqRel);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::{Attractor, MAX_REPELLERS, SphereRepeller};
    use nalgebra::{Isometry3, Vector3};
    use rosie_drivers::frames::RobotModel;

    /// A target handed to the cycle directly, not through the handle: checked when it is new,
    /// and refused with an error rather than a panic (the cycle keeps a fixed-size row array).
    #[test]
    fn a_target_with_too_many_repellers_is_an_error_not_a_panic() {
        let robot = RobotModel::default();
        let mut c =
            MotionController::new(robot.arm.clone(), MotionConfig::for_robot(&robot)).unwrap();
        let q = c.config().ready.q;
        let state = ArmState {
            stamp: Duration::from_millis(2),
            q,
            q_commanded: q,
            torque_measured: JointVector::zeros(),
            torque_external: JointVector::zeros(),
            commanding: true,
        };
        let mut target = MotionTarget::hold(1);
        target.field.attractor = Some(Attractor::new(Isometry3::translation(0.6, 0.0, 1.0)));
        target.field.spheres = (0..70)
            .map(|i| SphereRepeller::new(Vector3::new(0.6, 0.01 * i as f64, 0.9), 0.03))
            .collect();
        assert!(matches!(
            c.cycle(&state, &target),
            Err(MotionError::TooManyRepellers { count: 70, .. })
        ));
        target.field.spheres.truncate(MAX_REPELLERS);
        target.id = 2;
        assert!(c.cycle(&state, &target).is_ok());
    }
}
