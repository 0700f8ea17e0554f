//! Joint-space moves: to the ready posture, to a stowed posture, to any joint configuration.

use rosie_drivers::JointVector;
use serde::{Deserialize, Serialize};

use super::error::{MotionError, finite, positive};
use super::field::arrival_speed;
use rosie_drivers::ik::JointMotionLimits;

/// A joint-space goal and how to get there.
///
/// The Cartesian field cannot take the arm everywhere from everywhere: the null-space posture
/// pull cannot change the elbow's branch (the sign of joint 4), so from the folded start beside
/// the table (elbow bent the other way) the field drives the wrist and shoulder into their limits
/// and stalls. A joint-space move goes straight (in joint space) to a configuration instead.
///
/// It is a joint attractor, not a trajectory, so it keeps the controller's properties: every
/// 240 Hz tick it is evaluated afresh from the *measured* joints (pushed aside, it resumes from
/// wherever the arm is), and its joint velocity goes through the same shaping as the field's
/// ([`JointMotionLimits`]: position margin and braking distance, velocity, acceleration) and the
/// same leash, on the same compliant joint impedance. All joints move together along the
/// straight line in joint space: the largest error sets the speed profile
/// (`min(gain·e, max_speed, sqrt(2·deceleration·e))`, as the Cartesian arrival), so they arrive
/// together. Halting is the controller's `hold`, as for any goal.
///
/// The controller uses it on its own (see [`MotionController`](crate::motion::MotionController))
/// when a Cartesian goal is set while the elbow is on the other branch, and as the way in of a
/// previewed target ([`MotionTarget::via`](crate::motion::MotionTarget::via)); skills use it
/// directly through `MotionHandle::move_joints` and `move_to_ready` (e.g. to take the arm out of
/// the camera's view). A joint move keeps the arm clear of its target's repellers (the goal's
/// field for a way in or the ready move before a Cartesian goal, the field given to
/// `move_joints_avoiding` or `move_to_ready_avoiding`; a bare `move_joints` carries none): its
/// velocity is changed as little as it can be so that no part heads into one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JointGoal {
    /// The configuration (rad).
    pub q: JointVector,
    /// Speed of the joint with the largest error (rad/s); the shaper caps it further at the
    /// joints' velocity limits.
    pub max_speed: f64,
    /// Speed per radian of error near the goal (1/s).
    pub gain: f64,
    /// Deceleration planned for the arrival (rad/s²).
    pub deceleration: f64,
    /// Arrived when every joint is within this (rad).
    pub tolerance: f64,
}

impl JointGoal {
    /// A calm move to `q`: 0.6 rad/s, arriving within 0.005 rad.
    pub fn new(q: JointVector) -> Self {
        Self {
            q,
            max_speed: 0.6,
            gain: 2.0,
            deceleration: 1.0,
            tolerance: 0.005,
        }
    }

    /// Every value finite and meaningful, and `q` inside the commanded range of `limits`.
    pub fn validate(&self, limits: &JointMotionLimits) -> Result<(), MotionError> {
        finite("joint goal", self.q.iter())?;
        positive("joint move speed", self.max_speed)?;
        positive("joint move gain", self.gain)?;
        positive("joint move deceleration", self.deceleration)?;
        positive("joint move tolerance", self.tolerance)?;
        if let Some(i) = (0..7)
            .find(|&i| self.q[i] < limits.position_low[i] || self.q[i] > limits.position_high[i])
        {
            return Err(MotionError::InvalidParameter {
                what: "joint goal",
                reason: format!(
                    "joint {} at {:.3} rad is outside {:.3}..{:.3} (limits less margin)",
                    i + 1,
                    self.q[i],
                    limits.position_low[i],
                    limits.position_high[i]
                ),
            });
        }
        Ok(())
    }

    /// Largest joint error from `q` (rad).
    pub fn error(&self, q: &JointVector) -> f64 {
        (self.q - q).amax()
    }

    /// The joint velocity toward the goal from the measured `q`: along the straight line in
    /// joint space, with the arrival profile on the largest error.
    pub fn velocity(&self, q: &JointVector) -> JointVector {
        let e = self.q - q;
        let n = e.amax();
        // NaN (a bad measurement) as well as "there": stand still.
        if n.is_nan() || n <= 1e-12 {
            return JointVector::zeros();
        }
        e * (arrival_speed(n, self.gain, self.max_speed, self.deceleration) / n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rosie_drivers::ArmLimits;
    use rosie_drivers::ik::LimitFractions;

    fn limits() -> JointMotionLimits {
        JointMotionLimits::new(&ArmLimits::lwr4(), &LimitFractions::default()).unwrap()
    }

    #[test]
    fn joints_move_together_along_the_line_at_the_speed_limit() {
        let g = JointGoal::new(JointVector::from_column_slice(&[
            1.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0,
        ]));
        let v = g.velocity(&JointVector::zeros());
        assert!((v[0] - g.max_speed).abs() < 1e-12);
        assert!((v[1] / v[0] - 0.5).abs() < 1e-12);
        assert_eq!(g.velocity(&g.q), JointVector::zeros());
    }

    #[test]
    fn a_goal_outside_the_limits_or_nan_is_refused() {
        let l = limits();
        let mut q = JointVector::zeros();
        assert!(JointGoal::new(q).validate(&l).is_ok());
        q[3] = 2.2;
        assert!(JointGoal::new(q).validate(&l).is_err());
        q[3] = f64::NAN;
        assert!(JointGoal::new(q).validate(&l).is_err());
        let mut g = JointGoal::new(JointVector::zeros());
        g.max_speed = -1.0;
        assert!(g.validate(&l).is_err());
    }

    #[test]
    fn shaped_joint_move_converges_inside_every_limit() {
        let l = limits();
        let arm = ArmLimits::lwr4();
        let dt = 0.002;
        let start = JointVector::from_column_slice(&[-0.9, 0.35, 0.0, -1.75, 0.0, 0.9, 0.0]);
        let mut g = JointGoal::new(JointVector::from_column_slice(&[
            0.0, -0.4, 0.0, 1.5, 0.0, -1.0, 0.0,
        ]));
        g.max_speed = 10.0; // the shaper, not the goal, must keep it in limits
        g.deceleration = 50.0;
        let (mut q, mut v) = (start, JointVector::zeros());
        for _ in 0..3000 {
            let next = l.shape(&q, &v, &g.velocity(&q), dt);
            for i in 0..7 {
                assert!(next[i].abs() <= arm.velocity[i]);
                assert!((next[i] - v[i]).abs() / dt <= arm.acceleration[i] + 1e-6);
            }
            v = next;
            q += v * dt;
            assert!(l.contains(&q));
        }
        assert!(g.error(&q) < g.tolerance, "{}", g.error(&q));
    }
}
