//! Task weights and joint weights: how the inverse kinematics shares the motion.
//!
//! The seed robot's controller steers the IK by changing weights every cycle rather than by
//! adding hard constraints:
//!
//! - **task weights** say how much the hand's position matters against its orientation (an
//!   approach far from the object cares about position; the last centimetres care about both);
//! - **joint weights** grow as a joint nears its limit (a weighted least norm, after Chan and
//!   Dubey), so the redundant arm finds the same hand motion with other joints and the limit is
//!   approached gently rather than hit by the limiter. Unlike Chan and Dubey the weight depends on
//!   the position only, not on the direction of motion: a direction-dependent weight switches
//!   every cycle when the joint's velocity changes sign, and on a compliant arm that chatter in
//!   the null space shows up as hand error. Leaving the limit is the posture pull's job, which
//!   also pushes away from limits;
//! - a **preferred posture** pulls the arm, inside the null space of the task, toward a
//!   comfortable configuration (elbow away from its limits), so the one redundant degree of
//!   freedom does not drift.

use crate::JointVector;
use serde::{Deserialize, Serialize};

use super::error::{IkError, finite, positive};
use super::motion_limits::JointMotionLimits;

/// Relative importance of the hand's position and orientation error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TaskWeights {
    /// Weight of the three linear rows (per m/s).
    pub position: f64,
    /// Weight of the three angular rows (per rad/s).
    pub orientation: f64,
}

impl Default for TaskWeights {
    fn default() -> Self {
        Self {
            position: 1.0,
            orientation: 0.3,
        }
    }
}

impl TaskWeights {
    /// Position only: the orientation rows are almost free.
    pub fn position_only() -> Self {
        Self {
            position: 1.0,
            orientation: 1e-4,
        }
    }

    /// An [`IkError::InvalidParameter`] unless both weights are finite and positive.
    pub fn validate(&self) -> Result<(), IkError> {
        positive("position task weight", self.position)?;
        positive("orientation task weight", self.orientation)
    }
}

/// Joint weights that rise near the position limits.
///
/// A weighted least norm after Chan and Dubey: the redundant arm finds the same hand motion with
/// other joints and a limit is approached gently rather than hit by the limiter. Unlike Chan and
/// Dubey the weight depends on the position only, not on the direction of motion: a
/// direction-dependent weight switches every cycle when the joint's velocity changes sign, and on
/// a compliant arm that chatter in the null space shows up as hand error. Leaving the limit is the
/// [`PreferredPosture`] pull's job.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JointLimitWeighting {
    /// Distance from the (margin-reduced) limit at which the weight starts to rise (rad).
    pub zone: f64,
    /// Extra weight at the limit: the weight goes from 1 at the zone's edge to `1 + gain`.
    pub gain: f64,
}

impl Default for JointLimitWeighting {
    fn default() -> Self {
        Self {
            zone: 0.35,
            gain: 60.0,
        }
    }
}

impl JointLimitWeighting {
    /// An [`IkError::InvalidParameter`] unless `zone` and `gain` are finite and positive.
    pub fn validate(&self) -> Result<(), IkError> {
        positive("joint-limit zone", self.zone)?;
        positive("joint-limit gain", self.gain)
    }

    /// How deep joint `i` is in its limit zone: 0 outside, 1 at the limit; negative on the low
    /// side.
    pub fn depth(&self, q: &JointVector, limits: &JointMotionLimits, i: usize) -> f64 {
        let high = limits.position_high[i] - q[i];
        let low = q[i] - limits.position_low[i];
        let x = |to_limit: f64| (1.0 - to_limit.max(0.0) / self.zone).clamp(0.0, 1.0);
        if high < low { x(high) } else { -x(low) }
    }

    /// The joint weights at `q`: 1 outside the zone, rising smoothly to `1 + gain` at a limit.
    pub fn weights(&self, q: &JointVector, limits: &JointMotionLimits) -> JointVector {
        JointVector::from_fn(|i, _| {
            let x = self.depth(q, limits, i);
            1.0 + self.gain * x * x
        })
    }
}

/// A comfortable posture the arm is pulled toward in the task's null space, so the one redundant
/// degree of freedom does not drift.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PreferredPosture {
    /// The posture (rad).
    pub q: JointVector,
    /// Pull per radian of difference (1/s).
    pub gain: f64,
    /// Largest joint speed of the pull (rad/s).
    pub max_speed: f64,
}

impl Default for PreferredPosture {
    /// The ready posture facing the table (+x of the arm base): upper arm leaning forward, elbow
    /// bent by 1.5 rad, wrist centred, far from the stretched singularity and from every limit.
    /// The null space cannot change the elbow's branch (the sign of joint 4): an arm bent the
    /// other way keeps its branch and is only pulled along its self-motion.
    fn default() -> Self {
        Self {
            q: JointVector::from_column_slice(&[0.0, -0.4, 0.0, 1.5, 0.0, -1.0, 0.0]),
            gain: 0.8,
            max_speed: 0.2,
        }
    }
}

impl PreferredPosture {
    /// An [`IkError`] unless the posture is finite, `gain` finite and `>= 0` and `max_speed`
    /// finite and positive.
    pub fn validate(&self) -> Result<(), IkError> {
        finite("preferred posture", self.q.iter())?;
        if !(self.gain.is_finite() && self.gain >= 0.0) {
            return Err(IkError::InvalidParameter {
                what: "posture gain",
                reason: format!("{} is not finite and >= 0", self.gain),
            });
        }
        positive("posture speed", self.max_speed)
    }

    /// The joint velocity that pulls `q` toward the posture and, inside a joint's limit zone,
    /// away from the limit.
    pub fn pull(
        &self,
        q: &JointVector,
        weighting: &JointLimitWeighting,
        limits: &JointMotionLimits,
    ) -> JointVector {
        JointVector::from_fn(|i, _| {
            let away = -weighting.depth(q, limits, i) * self.max_speed;
            (self.gain * (self.q[i] - q[i]) + away).clamp(-self.max_speed, self.max_speed)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ArmLimits;
    use crate::ik::motion_limits::LimitFractions;

    #[test]
    fn weight_rises_near_a_limit_only() {
        let l = JointMotionLimits::new(&ArmLimits::lwr4(), &LimitFractions::default()).unwrap();
        let w = JointLimitWeighting::default();
        let mut q = JointVector::zeros();
        q[1] = l.position_high[1] - 0.05;
        q[2] = l.position_low[2] + 0.05;
        let wt = w.weights(&q, &l);
        assert!(wt[1] > 30.0 && wt[2] > 30.0, "{wt}");
        assert_eq!(wt[0], 1.0);
    }

    #[test]
    fn posture_pull_is_capped_and_leaves_limits() {
        let l = JointMotionLimits::new(&ArmLimits::lwr4(), &LimitFractions::default()).unwrap();
        let p = PreferredPosture::default();
        let v = p.pull(
            &JointVector::repeat(3.0),
            &JointLimitWeighting::default(),
            &l,
        );
        assert!(v.amax() <= p.max_speed + 1e-12);
        let mut q = p.q;
        q[0] = l.position_low[0] + 0.01;
        let v = p.pull(&q, &JointLimitWeighting::default(), &l);
        assert!(v[0] > 0.0);
    }
}
