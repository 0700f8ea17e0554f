//! The simulated LWR-4 in joint impedance mode.
//!
//! The controller tracks the commanded position through a spring-damper per joint,
//! `tau = K (q_cmd - q) - D qdot` with `D = 2 zeta sqrt(K I)`, on top of its own gravity
//! compensation (so gravity is not simulated, but the weight of a held object and every contact
//! force are: they enter as external torques `J^T F` and deflect the arm as much as the low
//! stiffness lets them). Joint inertias are constant and diagonal: a simplification that keeps
//! the deflection honest (it depends only on stiffness) and the step cheap.
//!
//! Like the real controller, a command that leaves the position limits, or whose velocity or
//! acceleration (from consecutive commands) exceeds the limits scaled by the safety factor, stops
//! the arm: it brakes where it is and refuses commands until recovered.

use std::time::Duration;

use rosie_drivers::{DriverError, JointCommand, JointVector, Lwr4};

const DEVICE: &str = "arm";

/// The arm's simulated state.
#[derive(Debug, Clone)]
pub struct ArmSim {
    pub model: Lwr4,
    pub q: JointVector,
    pub qd: JointVector,
    pub command: JointCommand,
    /// Joint inertias about each axis (kg m²), constant.
    pub inertia: JointVector,
    /// The controller's `safetyLimits` factor on velocity and acceleration.
    pub safety_factor: f64,
    /// Last impedance (motor) torque and external torque.
    pub torque_motor: JointVector,
    pub torque_external: JointVector,
    /// This cycle's sensor noise on the measured and the external torques, drawn once per step
    /// by the world from the arm's own stream.
    pub noise_measured: JointVector,
    pub noise_external: JointVector,
    pub fault: Option<String>,
    last_write: Option<Duration>,
    last_command_velocity: JointVector,
}

impl ArmSim {
    pub fn new(model: Lwr4, q: JointVector) -> Self {
        Self {
            model,
            q,
            qd: JointVector::zeros(),
            command: JointCommand::soft(q),
            inertia: JointVector::from_column_slice(&[2.5, 2.5, 0.6, 0.6, 0.15, 0.06, 0.03]),
            safety_factor: 1.0,
            torque_motor: JointVector::zeros(),
            torque_external: JointVector::zeros(),
            noise_measured: JointVector::zeros(),
            noise_external: JointVector::zeros(),
            fault: None,
            last_write: None,
            last_command_velocity: JointVector::zeros(),
        }
    }

    fn stop(&mut self, reason: String) {
        tracing::warn!(%reason, "simulated arm controller stopped the arm");
        self.fault = Some(reason);
        self.qd = JointVector::zeros();
        self.command.q = self.q;
        self.last_command_velocity = JointVector::zeros();
    }

    /// Accept one cycle's command at time `now`, checking it as the controller does.
    pub fn write(&mut self, cmd: &JointCommand, now: Duration) -> Result<(), DriverError> {
        if let Some(reason) = &self.fault {
            return Err(DriverError::Faulted {
                device: DEVICE,
                reason: reason.clone(),
            });
        }
        cmd.validate(DEVICE)?;
        let lim = &self.model.limits;
        if let Some(j) = lim.position_violation(&cmd.q) {
            let e = DriverError::LimitViolation {
                device: DEVICE,
                joint: j,
                value: cmd.q[j],
                limit: lim.position[j],
                what: "position",
            };
            self.stop(e.to_string());
            return Err(e);
        }
        let dt = self
            .last_write
            .map(|t| now.saturating_sub(t).as_secs_f64())
            .unwrap_or(0.0)
            .max(rosie_drivers::ARM_CYCLE.as_secs_f64());
        let v = (cmd.q - self.command.q) / dt;
        let a = (v - self.last_command_velocity) / dt;
        for j in 0..7 {
            let (vl, al) = (
                lim.velocity[j] * self.safety_factor,
                lim.acceleration[j] * self.safety_factor,
            );
            let violation = if v[j].abs() > vl {
                Some((v[j], vl, "velocity"))
            } else if a[j].abs() > al {
                Some((a[j], al, "acceleration"))
            } else {
                None
            };
            if let Some((value, limit, what)) = violation {
                let e = DriverError::LimitViolation {
                    device: DEVICE,
                    joint: j,
                    value,
                    limit,
                    what,
                };
                self.stop(e.to_string());
                return Err(e);
            }
        }
        self.command = cmd.clone();
        self.last_command_velocity = v;
        self.last_write = Some(now);
        Ok(())
    }

    /// Leave the fault state, holding the current position.
    pub fn recover(&mut self) {
        self.fault = None;
        self.command.q = self.q;
        self.qd = JointVector::zeros();
        self.last_command_velocity = JointVector::zeros();
        self.last_write = None;
    }

    /// Advance by `dt` under the external torques `tau_ext` (Nm).
    pub fn step(&mut self, dt: f64, tau_ext: &JointVector) {
        self.torque_external = *tau_ext;
        if self.fault.is_some() {
            self.torque_motor = -tau_ext;
            return;
        }
        const SUBSTEPS: usize = 2;
        let h = dt / SUBSTEPS as f64;
        let lim = &self.model.limits;
        for _ in 0..SUBSTEPS {
            for j in 0..7 {
                let k = self.command.stiffness[j];
                let d = 2.0 * self.command.damping[j] * (k * self.inertia[j]).sqrt();
                let tau = (k * (self.command.q[j] - self.q[j]) - d * self.qd[j])
                    .clamp(-lim.torque[j], lim.torque[j]);
                self.torque_motor[j] = tau;
                self.qd[j] += (tau + tau_ext[j]) / self.inertia[j] * h;
                self.q[j] += self.qd[j] * h;
                // The mechanical end stop.
                if self.q[j].abs() > lim.position[j] {
                    self.q[j] = self.q[j].clamp(-lim.position[j], lim.position[j]);
                    self.qd[j] = 0.0;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ms(n: u64) -> Duration {
        Duration::from_millis(n)
    }

    #[test]
    fn tracks_a_command_through_the_spring() {
        let mut arm = ArmSim::new(Lwr4::default(), JointVector::zeros());
        let mut cmd = JointCommand::soft(JointVector::zeros());
        let mut t = 0;
        // Ramp joint 2 to 0.1 rad within the velocity and acceleration limits.
        for i in 1..=250u64 {
            let s = (i as f64 / 250.0).min(1.0);
            cmd.q[1] = 0.1 * (3.0 * s * s - 2.0 * s * s * s);
            t += 2;
            arm.write(&cmd, ms(t)).unwrap();
            arm.step(0.002, &JointVector::zeros());
        }
        for _ in 0..500 {
            arm.step(0.002, &JointVector::zeros());
        }
        assert!((arm.q[1] - 0.1).abs() < 1e-3, "q2 = {}", arm.q[1]);
    }

    #[test]
    fn an_external_torque_deflects_by_torque_over_stiffness() {
        let mut arm = ArmSim::new(Lwr4::default(), JointVector::zeros());
        let mut tau = JointVector::zeros();
        tau[0] = 8.0;
        for _ in 0..3000 {
            arm.step(0.002, &tau);
        }
        let k = arm.command.stiffness[0];
        assert!((arm.q[0] - 8.0 / k).abs() < 1e-4, "q1 = {}", arm.q[0]);
    }

    #[test]
    fn a_jump_in_the_command_stops_the_arm_like_the_controller() {
        let mut arm = ArmSim::new(Lwr4::default(), JointVector::zeros());
        let mut cmd = JointCommand::soft(JointVector::zeros());
        cmd.q[3] = 0.2; // 0.2 rad in one 2 ms cycle = 100 rad/s
        let err = arm.write(&cmd, ms(2)).unwrap_err();
        assert!(
            matches!(
                err,
                DriverError::LimitViolation {
                    joint: 3,
                    what: "velocity",
                    ..
                }
            ),
            "{err}"
        );
        assert!(matches!(
            arm.write(&JointCommand::soft(JointVector::zeros()), ms(4)),
            Err(DriverError::Faulted { .. })
        ));
        arm.recover();
        arm.write(&JointCommand::soft(JointVector::zeros()), ms(6))
            .unwrap();
    }

    #[test]
    fn a_command_beyond_the_position_limit_is_refused() {
        let mut q = JointVector::zeros();
        q[1] = 2.0944; // 120 deg, at the limit
        let mut arm = ArmSim::new(Lwr4::default(), q);
        let mut cmd = JointCommand::soft(q);
        cmd.q[1] = 2.0950;
        assert!(matches!(
            arm.write(&cmd, ms(2)),
            Err(DriverError::LimitViolation {
                what: "position",
                ..
            })
        ));
    }
}
