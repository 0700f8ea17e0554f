//! The checks every command passes before it is sent, and the brake a fault applies.
//!
//! The KRC checks each command it receives against its joint limits, and against velocity and
//! acceleration limits scaled by its `safetyLimits` factor, computing velocity as the difference
//! to the last command it accepted over the fixed cycle. A command that fails stops the robot
//! with a fault. The remote therefore checks the same things first, against the same reference:
//! the position the controller reports it is commanded to (`cmdJntPos + cmdJntPosFriOffset`) and
//! the velocity of the last command the controller is known to have received.
//!
//! Three outcomes:
//! - **Refused**: a target beyond the position limits less the driver's margin (0.5 deg,
//!   hardware.md), or a *jump*: a target further from the controller's commanded position than
//!   the joint may travel in [`CommandGuard::jump_cycles`] cycles at its velocity limit. Nothing
//!   produces such a command but a fault upstream, so it stops the arm.
//! - **Shaped**: after a lost answer the controller is one step behind the motion controller's
//!   trajectory, and sending the trajectory as it is would be a velocity and acceleration spike
//!   the KRC stops the arm for. Within the jump bound the command is brought back to the
//!   trajectory over a few cycles, its velocity kept within the limits and its change within the
//!   acceleration limit, each scaled by the safety factor and a 5 % margin (float rounding on the
//!   wire must not tip a command over the controller's own check).
//! - **Passed** unchanged otherwise (the motion controller already keeps within the limits).
//!
//! The brake ([`CommandGuard::brake`]) takes the commanded position from its present velocity to
//! rest at the (scaled) acceleration limit, which is the fastest stop the controller accepts: an
//! instant hold would itself be an acceleration violation at any speed above a few deg/s.

use rosie_drivers::{ArmLimits, DriverError, JOINTS, JointVector};

/// Share of the controller's velocity and acceleration limits a shaped or braking command uses.
const MARGIN: f64 = 0.95;

/// The controller's reference for its checks: where it is commanded to and how fast that moved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// Commanded position (rad): `cmdJntPos + cmdJntPosFriOffset` of the latest measurement.
    pub q: JointVector,
    /// Velocity of the last command the controller received (rad/s).
    pub v: JointVector,
}

/// Checks and shapes commands for one arm's limits.
#[derive(Debug, Clone, PartialEq)]
pub struct CommandGuard {
    limits: ArmLimits,
    dt: f64,
    /// How many cycles at its velocity limit a joint may be from the controller's commanded
    /// position before a target counts as a jump (10: the lag ten lost answers in a row leave,
    /// which is also where the link check stops the arm).
    pub jump_cycles: f64,
}

/// What the guard made of a command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Checked {
    /// The position to send (rad).
    pub q: JointVector,
    /// Its velocity against the reference (rad/s).
    pub v: JointVector,
    /// True when it differs from the target asked for.
    pub shaped: bool,
}

impl CommandGuard {
    /// A guard for `limits` with a cycle of `dt` seconds.
    pub fn new(limits: ArmLimits, dt: f64) -> Self {
        Self {
            limits,
            dt,
            jump_cycles: 10.0,
        }
    }

    fn scaled(factor: f64) -> f64 {
        if factor.is_finite() {
            factor.clamp(0.0, 1.0) * MARGIN
        } else {
            0.0
        }
    }

    /// The command to send for `target`, or why it is refused.
    pub fn check(
        &self,
        target: &JointVector,
        reference: &Reference,
        safety_factor: f64,
    ) -> Result<Checked, DriverError> {
        let s = Self::scaled(safety_factor);
        let mut q = *target;
        let mut v = JointVector::zeros();
        let mut shaped = false;
        for j in 0..JOINTS {
            let bound = self.limits.position[j] - self.limits.position_margin;
            if !target[j].is_finite() || target[j].abs() > bound {
                return Err(DriverError::LimitViolation {
                    device: "arm",
                    joint: j,
                    value: target[j],
                    limit: bound,
                    what: "position",
                });
            }
            let vl = self.limits.velocity[j] * s;
            let jump = self.limits.velocity[j]
                * safety_factor.clamp(0.0, 1.0)
                * self.dt
                * self.jump_cycles;
            let step = target[j] - reference.q[j];
            if step.abs() > jump {
                return Err(DriverError::LimitViolation {
                    device: "arm",
                    joint: j,
                    value: step,
                    limit: jump,
                    what: "jump from the commanded position",
                });
            }
            let dv = self.limits.acceleration[j] * s * self.dt;
            let (lo, hi) = (
                (reference.v[j] - dv).max(-vl),
                (reference.v[j] + dv).min(vl),
            );
            let wanted = step / self.dt;
            let vj = if lo <= hi {
                wanted.clamp(lo, hi)
            } else {
                // The reference is faster than the limit allows (the factor just dropped):
                // slow down as fast as the acceleration limit lets.
                reference.v[j] - dv * reference.v[j].signum()
            };
            if vj != wanted {
                shaped = true;
                q[j] = reference.q[j] + vj * self.dt;
            }
            v[j] = vj;
            // A shaped step may carry the command past the target: it, too, must be in range.
            if !q[j].is_finite() || q[j].abs() > bound {
                return Err(DriverError::LimitViolation {
                    device: "arm",
                    joint: j,
                    value: q[j],
                    limit: bound,
                    what: "position",
                });
            }
        }
        Ok(Checked { q, v, shaped })
    }

    /// One braking step from `reference`: the velocity brought toward zero by the scaled
    /// acceleration limit. `shaped` is false once the arm's command is at rest.
    pub fn brake(&self, reference: &Reference, safety_factor: f64) -> Checked {
        // Never below a tenth of the limits, whatever the factor says: a factor near 0 must not
        // leave the arm unable to stop.
        let s = Self::scaled(safety_factor).max(MARGIN * 0.1);
        let mut v = JointVector::zeros();
        for j in 0..JOINTS {
            let dv = self.limits.acceleration[j] * s * self.dt;
            let r = reference.v[j];
            v[j] = if r.abs() <= dv {
                0.0
            } else {
                r - dv * r.signum()
            };
        }
        let q = self.limits.clamp_position(&(reference.q + v * self.dt));
        Checked {
            q,
            v,
            shaped: v.iter().any(|x| *x != 0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn guard() -> CommandGuard {
        CommandGuard::new(ArmLimits::lwr4(), 0.002)
    }

    fn at(q: f64, v: f64) -> Reference {
        Reference {
            q: JointVector::repeat(q),
            v: JointVector::repeat(v),
        }
    }

    #[test]
    fn a_command_within_the_limits_passes_unchanged() {
        let r = at(0.1, 0.2);
        let t = JointVector::repeat(0.1 + 0.2 * 0.002);
        let c = guard().check(&t, &r, 1.0).unwrap();
        assert!(!c.shaped);
        assert_eq!(c.q, t);
    }

    #[test]
    fn a_target_past_the_margin_is_refused() {
        let lim = ArmLimits::lwr4();
        let mut t = JointVector::zeros();
        t[1] = lim.position[1] - 0.2 * lim.position_margin;
        let mut r = at(0.0, 0.0);
        r.q[1] = t[1];
        let e = guard().check(&t, &r, 1.0).unwrap_err();
        assert!(matches!(
            e,
            DriverError::LimitViolation {
                joint: 1,
                what: "position",
                ..
            }
        ));
    }

    #[test]
    fn a_jump_is_refused_and_a_step_behind_is_shaped() {
        let g = guard();
        let r = at(0.0, 0.3);
        let far = JointVector::repeat(0.2);
        let e = g.check(&far, &r, 1.0).unwrap_err();
        assert!(matches!(e, DriverError::LimitViolation { what, .. } if what.starts_with("jump")));
        // Two steps of the trajectory at once, as after a lost answer.
        let two = JointVector::repeat(2.0 * 0.3 * 0.002);
        let c = g.check(&two, &r, 1.0).unwrap();
        assert!(c.shaped);
        let lim = ArmLimits::lwr4();
        for j in 0..JOINTS {
            assert!((c.v[j] - 0.3).abs() <= lim.acceleration[j] * 0.002 + 1e-12);
            assert!(c.q[j] < two[j] && c.q[j] > 0.3 * 0.002);
        }
    }

    #[test]
    fn the_safety_factor_scales_the_velocity_bound() {
        let g = guard();
        let lim = ArmLimits::lwr4();
        let mut r = at(0.0, 0.0);
        r.v[0] = lim.velocity[0] * 0.5;
        let t = JointVector::from_fn(|j, _| if j == 0 { r.v[0] * 0.002 } else { 0.0 });
        assert!(!g.check(&t, &r, 1.0).unwrap().shaped);
        let c = g.check(&t, &r, 0.25).unwrap();
        assert!(c.shaped && c.v[0] < r.v[0]);
    }

    #[test]
    fn the_brake_comes_to_rest_within_the_acceleration_limit() {
        let g = guard();
        let lim = ArmLimits::lwr4();
        let mut r = at(0.0, 0.5);
        let mut cycles = 0;
        loop {
            let b = g.brake(&r, 1.0);
            for j in 0..JOINTS {
                assert!((b.v[j] - r.v[j]).abs() <= lim.acceleration[j] * 0.002 + 1e-12);
            }
            r = Reference { q: b.q, v: b.v };
            cycles += 1;
            if !b.shaped {
                break;
            }
            assert!(cycles < 1000);
        }
        assert_eq!(r.v, JointVector::zeros());
    }
}
