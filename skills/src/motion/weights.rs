//! Task weights and joint weights: how the inverse kinematics shares the motion.
//!
//! The seed robot's controller steers the IK by changing weights every cycle rather than by
//! adding hard constraints:
//!
//! - **task weights** say how much the hand's position matters against its orientation (an
//!   approach far from the object cares about position; the last centimetres care about both);
//! - **joint weights** grow as a joint nears its limit while moving toward it (Chan and Dubey's
//!   weighted least norm), so the redundant arm finds the same hand motion with other joints and
//!   the limit is approached gently rather than hit by the limiter;
//! - a **preferred posture** pulls the arm, inside the null space of the task, toward a
//!   comfortable configuration (elbow away from its limits), so the one redundant degree of
//!   freedom does not drift.

use rosie_drivers::JointVector;
use serde::{Deserialize, Serialize};

use super::error::{MotionError, finite, positive};
use super::limits::JointMotionLimits;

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

    pub fn validate(&self) -> Result<(), MotionError> {
        positive("position task weight", self.position)?;
        positive("orientation task weight", self.orientation)
    }
}

/// Joint weights that rise near the position limits.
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
    pub fn validate(&self) -> Result<(), MotionError> {
        positive("joint-limit zone", self.zone)?;
        positive("joint-limit gain", self.gain)
    }

    /// The joint weights at `q`, given the joint velocity of the last solution: a joint only
    /// gets heavy while it moves toward its limit (moving away stays cheap, so it can leave).
    pub fn weights(
        &self,
        q: &JointVector,
        moving: &JointVector,
        limits: &JointMotionLimits,
    ) -> JointVector {
        JointVector::from_fn(|i, _| {
            let (to_limit, toward) = if q[i] >= 0.0 {
                (limits.position_high[i] - q[i], moving[i] >= 0.0)
            } else {
                (q[i] - limits.position_low[i], moving[i] <= 0.0)
            };
            if !toward || to_limit >= self.zone {
                return 1.0;
            }
            let x = (1.0 - to_limit.max(0.0) / self.zone).clamp(0.0, 1.0);
            1.0 + self.gain * x * x
        })
    }
}

/// A comfortable posture the arm is pulled toward in the task's null space.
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
    /// Elbow bent to the middle of its range, upper-arm roll and wrist centred: far from the
    /// stretched singularity and from every limit.
    fn default() -> Self {
        Self {
            q: JointVector::from_column_slice(&[0.0, 0.5, 0.0, -1.4, 0.0, 0.7, 0.0]),
            gain: 0.8,
            max_speed: 0.3,
        }
    }
}

impl PreferredPosture {
    pub fn validate(&self) -> Result<(), MotionError> {
        finite("preferred posture", self.q.iter())?;
        if !(self.gain.is_finite() && self.gain >= 0.0) {
            return Err(MotionError::InvalidParameter {
                what: "posture gain",
                reason: format!("{} is not finite and >= 0", self.gain),
            });
        }
        positive("posture speed", self.max_speed)
    }

    /// The joint velocity that pulls `q` toward the posture.
    pub fn pull(&self, q: &JointVector) -> JointVector {
        JointVector::from_fn(|i, _| {
            (self.gain * (self.q[i] - q[i])).clamp(-self.max_speed, self.max_speed)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::limits::LimitFractions;
    use rosie_drivers::ArmLimits;

    #[test]
    fn weight_rises_only_toward_a_close_limit() {
        let l = JointMotionLimits::new(&ArmLimits::lwr4(), &LimitFractions::default()).unwrap();
        let w = JointLimitWeighting::default();
        let mut q = JointVector::zeros();
        q[1] = l.position_high[1] - 0.05;
        let toward = JointVector::repeat(0.1);
        let away = JointVector::repeat(-0.1);
        let wt = w.weights(&q, &toward, &l);
        assert!(wt[1] > 30.0, "{}", wt[1]);
        assert_eq!(wt[0], 1.0);
        assert_eq!(w.weights(&q, &away, &l)[1], 1.0);
    }

    #[test]
    fn posture_pull_is_capped() {
        let p = PreferredPosture::default();
        let v = p.pull(&JointVector::repeat(3.0));
        assert!(v.amax() <= p.max_speed + 1e-12);
    }
}
