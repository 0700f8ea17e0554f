//! The joint limits of docs/hardware.md, enforced on what the controller sends: the shaping is
//! described on [`JointMotionLimits`].

use crate::{ArmLimits, JointVector};
use serde::{Deserialize, Serialize};

use super::error::{IkError, positive};

/// How much of the hardware limits the controller uses. The defaults (85 % for velocity and
/// acceleration, half the acceleration for braking) leave room for rounding and for the
/// controller's `safetyLimits` factor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LimitFractions {
    /// Fraction of the velocity limit used.
    pub velocity: f64,
    /// Fraction of the acceleration limit used for speeding up and turning.
    pub acceleration: f64,
    /// Fraction of the acceleration limit assumed when planning to brake before a position limit
    /// (smaller than `acceleration`, so the braking curve can always be followed).
    pub braking: f64,
    /// The controller's `safetyLimits` factor on velocity and acceleration (1 = full limits).
    pub safety_factor: f64,
}

impl Default for LimitFractions {
    fn default() -> Self {
        Self {
            velocity: 0.85,
            acceleration: 0.85,
            braking: 0.5,
            safety_factor: 1.0,
        }
    }
}

/// Per-joint limits as the shaper applies them (already scaled).
///
/// The LWR-4 controller checks every command against position, velocity and acceleration limits
/// (velocity and acceleration from consecutive 2 ms commands) and stops the arm on the first
/// violation. The inverse kinematics only proposes a joint velocity; [`JointMotionLimits::shape`]
/// turns it into the next step so that the commanded positions can never trip a check: the whole
/// velocity vector is scaled down (not clipped per joint) to the velocity limits, so the hand keeps
/// its Cartesian direction; each joint's velocity toward a position limit is capped at what it can
/// still brake from within the remaining distance; the change from the previous cycle is clipped
/// to the acceleration limit; the integrated position is clamped inside the margin.
#[derive(Debug, Clone, PartialEq)]
pub struct JointMotionLimits {
    /// Lowest commanded position (rad): the position limit less the driver's margin.
    pub position_low: JointVector,
    /// Highest commanded position (rad): the position limit less the driver's margin.
    pub position_high: JointVector,
    /// Usable velocity (rad/s): the hardware limit times the velocity fraction and the safety
    /// factor.
    pub velocity: JointVector,
    /// Usable acceleration (rad/s²): the hardware limit times the acceleration fraction and the
    /// safety factor.
    pub acceleration: JointVector,
    /// Deceleration assumed for braking before a position limit (rad/s²).
    pub braking: JointVector,
}

impl JointMotionLimits {
    /// The limits of `arm`, scaled by `fractions`; an [`IkError::InvalidParameter`] unless every
    /// fraction is in (0, 1] and `braking <= acceleration`.
    pub fn new(arm: &ArmLimits, fractions: &LimitFractions) -> Result<Self, IkError> {
        positive("velocity fraction", fractions.velocity)?;
        positive("acceleration fraction", fractions.acceleration)?;
        positive("braking fraction", fractions.braking)?;
        positive("safety factor", fractions.safety_factor)?;
        if fractions.velocity > 1.0
            || fractions.acceleration > 1.0
            || fractions.braking > fractions.acceleration
            || fractions.safety_factor > 1.0
        {
            return Err(IkError::InvalidParameter {
                what: "limit fractions",
                reason: "fractions must be at most 1, braking at most acceleration".into(),
            });
        }
        let v = |a: &[f64; 7], f: f64| JointVector::from_fn(|i, _| a[i] * f);
        let s = fractions.safety_factor;
        let high = JointVector::from_fn(|i, _| arm.position[i] - arm.position_margin);
        Ok(Self {
            position_low: -high,
            position_high: high,
            velocity: v(&arm.velocity, fractions.velocity * s),
            acceleration: v(&arm.acceleration, fractions.acceleration * s),
            braking: v(&arm.acceleration, fractions.braking * s),
        })
    }

    /// The velocity to command for the next `dt` seconds, from the commanded position `q` and
    /// the previous commanded velocity `previous`, as close to `wanted` as the limits allow.
    /// Non-finite entries of `wanted` count as zero.
    pub fn shape(
        &self,
        q: &JointVector,
        previous: &JointVector,
        wanted: &JointVector,
        dt: f64,
    ) -> JointVector {
        let mut v = wanted.map(|x| if x.is_finite() { x } else { 0.0 });
        // 1. Keep the direction: one scale for all joints.
        let mut scale: f64 = 1.0;
        for i in 0..7 {
            if v[i].abs() > self.velocity[i] {
                scale = scale.min(self.velocity[i] / v[i].abs());
            }
        }
        v *= scale;
        for i in 0..7 {
            // 2. Able to brake before the position limit.
            let up = self.brake_speed(self.position_high[i] - q[i], self.braking[i], dt);
            let down = self.brake_speed(q[i] - self.position_low[i], self.braking[i], dt);
            v[i] = v[i].clamp(-down, up);
            // 3. Acceleration from the previous command.
            let dv = self.acceleration[i] * dt;
            v[i] = v[i].clamp(previous[i] - dv, previous[i] + dv);
            // 4. Never past the margin.
            let next = (q[i] + v[i] * dt).clamp(self.position_low[i], self.position_high[i]);
            v[i] = (next - q[i]) / dt;
        }
        v
    }

    /// The largest speed from which braking at `a` stops within `distance`, counting this
    /// cycle's step and one more of reaction.
    fn brake_speed(&self, distance: f64, a: f64, dt: f64) -> f64 {
        if distance <= 0.0 {
            return 0.0;
        }
        let b = 1.5 * dt;
        (a * (-b + (b * b + 2.0 * distance / a).sqrt())).max(0.0)
    }

    /// `q` clamped into the commanded range.
    pub fn clamp(&self, q: &JointVector) -> JointVector {
        JointVector::from_fn(|i, _| q[i].clamp(self.position_low[i], self.position_high[i]))
    }

    /// True when `q` lies inside the commanded range.
    pub fn contains(&self, q: &JointVector) -> bool {
        (0..7).all(|i| q[i] >= self.position_low[i] && q[i] <= self.position_high[i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> JointMotionLimits {
        JointMotionLimits::new(&ArmLimits::lwr4(), &LimitFractions::default()).unwrap()
    }

    #[test]
    fn velocity_is_scaled_as_a_whole_keeping_direction() {
        let l = limits();
        let mut wanted = JointVector::zeros();
        wanted[0] = 10.0;
        wanted[1] = 5.0;
        // Start already moving fast so acceleration does not bind.
        let prev = wanted * (l.velocity[0] / 10.0);
        let v = l.shape(&JointVector::zeros(), &prev, &wanted, 0.002);
        assert!((v[0] - l.velocity[0]).abs() < 1e-9);
        assert!((v[1] / v[0] - 0.5).abs() < 1e-9);
    }

    #[test]
    fn acceleration_is_clipped_per_cycle() {
        let l = limits();
        let wanted = JointVector::repeat(1.0);
        let v = l.shape(&JointVector::zeros(), &JointVector::zeros(), &wanted, 0.002);
        for i in 0..7 {
            assert!(v[i] <= l.acceleration[i] * 0.002 + 1e-12);
        }
    }

    #[test]
    fn driving_into_a_limit_brakes_and_stops_inside_the_margin() {
        let l = limits();
        let dt = 0.002;
        let mut q = JointVector::zeros();
        let mut v = JointVector::zeros();
        let wanted = JointVector::repeat(100.0);
        let arm = ArmLimits::lwr4();
        for _ in 0..5000 {
            let next = l.shape(&q, &v, &wanted, dt);
            for i in 0..7 {
                assert!(next[i].abs() <= arm.velocity[i] + 1e-9);
                assert!((next[i] - v[i]).abs() / dt <= arm.acceleration[i] + 1e-6);
            }
            v = next;
            q += v * dt;
            assert!(l.contains(&q), "{q}");
        }
        // Ended at rest against the margin.
        assert!(v.amax() < 1e-9);
        assert!((q[1] - l.position_high[1]).abs() < 1e-3);
    }

    #[test]
    fn nan_wish_is_treated_as_stop() {
        let l = limits();
        let v = l.shape(
            &JointVector::zeros(),
            &JointVector::zeros(),
            &JointVector::repeat(f64::NAN),
            0.002,
        );
        assert_eq!(v, JointVector::zeros());
    }

    #[test]
    fn bad_fractions_are_refused() {
        let f = LimitFractions {
            velocity: 1.5,
            ..Default::default()
        };
        assert!(JointMotionLimits::new(&ArmLimits::lwr4(), &f).is_err());
    }
}
