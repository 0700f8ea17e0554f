//! What the control loop tells the skill that set the goal: how far, and whether it is getting
//! anywhere.

use std::time::Duration;

use rosie_drivers::JointVector;
use serde::{Deserialize, Serialize};

use super::error::{MotionError, positive};
use super::touch_guard::FingerTouch;

/// The loop's state as the skill sees it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum MotionStatus {
    /// No goal: holding still.
    Idle,
    /// Heading for the goal.
    Moving,
    /// Within the arrival tolerance.
    Arrived,
    /// No progress toward the goal for `stall_time`, and nothing is pushing back.
    Stalled,
    /// Held back by a contact or a push.
    BlockedByContact,
    /// The arm refused a command or its measurement failed; holding until recovered.
    Faulted,
    /// The goal's finger watch felt a touch ([`MotionProgress::touch`]); holding until another
    /// goal is set.
    Touched,
}

/// What the loop is following.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum MotionPhase {
    /// The Cartesian vector field toward the hand goal (or holding without one).
    #[default]
    Cartesian,
    /// A joint-space move the skill asked for (`MotionHandle::move_joints`).
    Joint,
    /// On the way to the ready posture before following the Cartesian goal: the elbow was on
    /// the other branch.
    ToReady,
    /// On a joint-space way to a configuration for the goal before following the field the
    /// rest of the way ([`MotionTarget::via`](crate::motion::MotionTarget::via)).
    Via,
}

/// One progress report.
///
/// The skill never sees joint commands; it sees distance and angle to the goal, the clearance to
/// the nearest repeller, and a status: moving, arrived, stalled (no progress for a while — a
/// local minimum of the field, an unreachable goal), or blocked by contact (the arm is held back:
/// the external torque estimate is high or the commanded position runs ahead of the measured
/// one). Stall and contact need time to be believed, so a noisy torque sample or a slow start do
/// not raise them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MotionProgress {
    /// Time of the measurement it is based on.
    pub stamp: Duration,
    /// The goal it is about (the id `MotionHandle::move_to` returned).
    pub target: u64,
    /// How the move is going.
    pub status: MotionStatus,
    /// Distance of the hand to the goal position (m).
    pub distance: f64,
    /// Angle of the hand to the goal orientation (rad).
    pub angle: f64,
    /// Smallest clearance of the body's parts to the repellers that act on them (m; infinite
    /// with none).
    pub clearance: f64,
    /// Smallest singular value of the weighted Jacobian (small: near a singularity).
    pub sigma_min: f64,
    /// Largest filtered external joint torque (Nm).
    pub external_torque: f64,
    /// Largest lead of the commanded over the measured position (rad).
    pub lead: f64,
    /// What the loop is following.
    #[serde(default)]
    pub phase: MotionPhase,
    /// Largest joint error to the joint goal being followed (rad; 0 in the Cartesian phase).
    #[serde(default)]
    pub joint_error: f64,
    /// The arm's measured joints this report is based on (rad).
    pub joints: JointVector,
    /// Where the goal's finger watch felt a touch, once it did.
    #[serde(default)]
    pub touch: Option<FingerTouch>,
}

impl MotionProgress {
    /// The report before the loop ran.
    pub fn idle() -> Self {
        Self {
            stamp: Duration::ZERO,
            target: 0,
            status: MotionStatus::Idle,
            distance: 0.0,
            angle: 0.0,
            clearance: f64::INFINITY,
            sigma_min: 0.0,
            external_torque: 0.0,
            lead: 0.0,
            phase: MotionPhase::Cartesian,
            joint_error: 0.0,
            joints: JointVector::zeros(),
            touch: None,
        }
    }
}

/// Thresholds of the status.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ProgressConfig {
    /// Arrived within this distance (m) ...
    pub arrival_distance: f64,
    /// ... and this angle (rad).
    pub arrival_angle: f64,
    /// Stalled after this long without `stall_progress` of improvement.
    pub stall_time: Duration,
    /// Improvement that counts as progress (m; the angle counts at `0.1 m/rad`).
    pub stall_progress: f64,
    /// Improvement of the largest joint error that counts as progress in a joint move (rad).
    pub stall_joint_progress: f64,
    /// External torque (filtered, Nm) that means contact.
    pub contact_torque: f64,
    /// Command lead (rad) that means the arm is held back.
    pub contact_lead: f64,
    /// Contact must last this long to be reported.
    pub contact_time: Duration,
    /// Time constant of the torque filter.
    pub torque_filter: Duration,
}

impl Default for ProgressConfig {
    fn default() -> Self {
        Self {
            arrival_distance: 0.002,
            arrival_angle: 0.01,
            stall_time: Duration::from_millis(1500),
            stall_progress: 0.003,
            stall_joint_progress: 0.01,
            contact_torque: 5.0,
            contact_lead: 0.12,
            contact_time: Duration::from_millis(150),
            torque_filter: Duration::from_millis(25),
        }
    }
}

impl ProgressConfig {
    /// A [`MotionError::InvalidParameter`] unless the distances, angles, torques and the filter's
    /// time constant are finite and positive.
    pub fn validate(&self) -> Result<(), MotionError> {
        positive("arrival distance", self.arrival_distance)?;
        positive("arrival angle", self.arrival_angle)?;
        positive("stall progress", self.stall_progress)?;
        positive("stall joint progress", self.stall_joint_progress)?;
        positive("contact torque", self.contact_torque)?;
        positive("contact lead", self.contact_lead)?;
        positive("torque filter", self.torque_filter.as_secs_f64())
    }
}

/// Turns the loop's measurements into a [`MotionProgress`].
#[derive(Debug, Clone)]
pub struct ProgressMonitor {
    pub config: ProgressConfig,
    torque: JointVector,
    best: f64,
    improved_at: Duration,
    contact_since: Option<Duration>,
    last: MotionProgress,
}

impl ProgressMonitor {
    pub fn new(config: ProgressConfig) -> Self {
        Self {
            config,
            torque: JointVector::zeros(),
            best: f64::INFINITY,
            improved_at: Duration::ZERO,
            contact_since: None,
            last: MotionProgress::idle(),
        }
    }

    /// A new goal (`has_goal`: it has an attractor): progress is measured afresh, and the
    /// report about it starts as `Moving` (or `Idle`), never with the previous goal's `Arrived`
    /// or `Stalled`.
    pub fn retarget(&mut self, id: u64, now: Duration, has_goal: bool) {
        self.best = f64::INFINITY;
        self.improved_at = now;
        self.contact_since = None;
        self.last.target = id;
        self.last.stamp = now;
        if self.last.status != MotionStatus::Faulted {
            self.last.status = if has_goal {
                MotionStatus::Moving
            } else {
                MotionStatus::Idle
            };
        }
    }

    /// Feed one cycle's external torque estimate (every 2 ms).
    pub fn torque(&mut self, external: &JointVector, dt: f64) {
        let a = (dt / self.config.torque_filter.as_secs_f64()).min(1.0);
        self.torque += (external.map(|t| if t.is_finite() { t } else { 0.0 }) - self.torque) * a;
    }

    /// Mark a fault.
    pub fn fault(&mut self, now: Duration) -> MotionProgress {
        self.last.stamp = now;
        self.last.status = MotionStatus::Faulted;
        self.last
    }

    /// Progress is measured afresh without a new goal (the loop changed how it heads for the
    /// same goal, e.g. after reaching the ready posture): a full `stall_time` from `now`.
    pub fn restart(&mut self, now: Duration) {
        self.best = f64::INFINITY;
        self.improved_at = now;
        if matches!(self.last.status, MotionStatus::Stalled) {
            self.last.status = MotionStatus::Moving;
        }
    }

    /// Update from one control step of the Cartesian field. `goal` (distance, angle) is `None`
    /// without an attractor.
    pub fn update(
        &mut self,
        now: Duration,
        goal: Option<(f64, f64)>,
        clearance: f64,
        sigma_min: f64,
        lead: f64,
    ) -> MotionProgress {
        let c = self.config;
        let (distance, angle, status) = match goal {
            None => {
                self.contact(now, lead);
                (0.0, 0.0, MotionStatus::Idle)
            }
            Some((d, a)) => {
                let arrived = d <= c.arrival_distance && a <= c.arrival_angle;
                let status = self.judge(now, d + 0.1 * a, c.stall_progress, arrived, lead);
                (d, a, status)
            }
        };
        self.report(now, status, distance, angle, clearance, sigma_min, lead);
        self.last.phase = MotionPhase::Cartesian;
        self.last.joint_error = 0.0;
        self.last
    }

    /// Update from one step of a joint move (`phase` `Joint`, `ToReady` or `Via`): progress is
    /// the largest joint error, arrival within `tolerance` (a `ToReady` or `Via` move never
    /// arrives: the Cartesian goal follows). `goal` is the hand's distance and angle to the Cartesian goal,
    /// if there is one, for the report.
    #[allow(clippy::too_many_arguments)]
    pub fn update_joint(
        &mut self,
        now: Duration,
        phase: MotionPhase,
        joint_error: f64,
        tolerance: f64,
        goal: Option<(f64, f64)>,
        clearance: f64,
        sigma_min: f64,
        lead: f64,
    ) -> MotionProgress {
        let arrived = phase == MotionPhase::Joint && joint_error <= tolerance;
        let step = self.config.stall_joint_progress;
        let status = self.judge(now, joint_error, step, arrived, lead);
        let (d, a) = goal.unwrap_or((0.0, 0.0));
        self.report(now, status, d, a, clearance, sigma_min, lead);
        self.last.phase = phase;
        self.last.joint_error = joint_error;
        self.last
    }

    /// Contact: the external torque or the command lead has been high for `contact_time`.
    fn contact(&mut self, now: Duration, lead: f64) -> bool {
        let c = &self.config;
        let pushed = self.torque.amax() > c.contact_torque || lead > c.contact_lead;
        if pushed {
            self.contact_since.get_or_insert(now);
        } else {
            self.contact_since = None;
        }
        self.contact_since
            .is_some_and(|t| now.saturating_sub(t) >= c.contact_time)
    }

    /// The status from a progress score (smaller is better) that must improve by `step`.
    fn judge(
        &mut self,
        now: Duration,
        score: f64,
        step: f64,
        arrived: bool,
        lead: f64,
    ) -> MotionStatus {
        let in_contact = self.contact(now, lead);
        if score < self.best - step {
            self.best = score;
            self.improved_at = now;
        }
        if arrived {
            self.improved_at = now;
            MotionStatus::Arrived
        } else if in_contact {
            MotionStatus::BlockedByContact
        } else if now.saturating_sub(self.improved_at) >= self.config.stall_time {
            MotionStatus::Stalled
        } else {
            MotionStatus::Moving
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn report(
        &mut self,
        now: Duration,
        status: MotionStatus,
        distance: f64,
        angle: f64,
        clearance: f64,
        sigma_min: f64,
        lead: f64,
    ) {
        self.last = MotionProgress {
            stamp: now,
            target: self.last.target,
            status,
            distance,
            angle,
            clearance,
            sigma_min,
            external_torque: self.torque.amax(),
            lead,
            phase: self.last.phase,
            joint_error: self.last.joint_error,
            joints: self.last.joints,
            touch: None,
        };
    }

    pub fn last(&self) -> MotionProgress {
        self.last
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ms(n: u64) -> Duration {
        Duration::from_millis(n)
    }

    #[test]
    fn no_progress_becomes_a_stall_and_progress_clears_it() {
        let mut m = ProgressMonitor::new(ProgressConfig::default());
        m.retarget(1, ms(0), true);
        assert_eq!(
            m.update(ms(0), Some((0.3, 0.0)), 1.0, 0.2, 0.0).status,
            MotionStatus::Moving
        );
        assert_eq!(
            m.update(ms(2000), Some((0.3, 0.0)), 1.0, 0.2, 0.0).status,
            MotionStatus::Stalled
        );
        assert_eq!(
            m.update(ms(2010), Some((0.2, 0.0)), 1.0, 0.2, 0.0).status,
            MotionStatus::Moving
        );
        assert_eq!(
            m.update(ms(2020), Some((0.001, 0.001)), 1.0, 0.2, 0.0)
                .status,
            MotionStatus::Arrived
        );
    }

    #[test]
    fn a_new_goal_never_inherits_the_previous_arrival() {
        let mut m = ProgressMonitor::new(ProgressConfig::default());
        m.retarget(1, ms(0), true);
        m.update(ms(10), Some((0.001, 0.001)), 1.0, 0.2, 0.0);
        assert_eq!(m.last().status, MotionStatus::Arrived);
        m.retarget(2, ms(20), true);
        assert_eq!(m.last().target, 2);
        assert_eq!(m.last().status, MotionStatus::Moving);
        m.retarget(3, ms(30), false);
        assert_eq!(m.last().status, MotionStatus::Idle);
    }

    #[test]
    fn a_lasting_torque_is_a_contact_a_blip_is_not() {
        let mut m = ProgressMonitor::new(ProgressConfig::default());
        m.retarget(1, ms(0), true);
        let push = JointVector::repeat(20.0);
        m.torque(&push, 0.002);
        let s = m.update(ms(2), Some((0.3, 0.0)), 1.0, 0.2, 0.0);
        assert_eq!(s.status, MotionStatus::Moving);
        for i in 0..200 {
            m.torque(&push, 0.002);
            m.update(ms(4 + 2 * i), Some((0.3, 0.0)), 1.0, 0.2, 0.0);
        }
        assert_eq!(m.last().status, MotionStatus::BlockedByContact);
    }
}
