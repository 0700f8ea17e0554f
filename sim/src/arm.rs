//! The simulated LWR-4 in joint impedance mode.

use nalgebra::{Isometry3, Point3, Vector3};
use rosie_drivers::{ARM_CYCLE, ChainFrames, DriverError, JointCommand, JointVector, Lwr4};

const DEVICE: &str = "arm";

/// Consecutive missed command cycles after which the simulated controller stops the arm:
/// 10 cycles (20 ms), an estimate of how fast the KRC's communication quality falls below what
/// command mode accepts (the FRI documents the quality levels, not this count). Scenes set it as
/// `robot.missed_cycle_limit`.
pub const DEFAULT_MISSED_CYCLE_LIMIT: u32 = 10;

/// The masses that load the arm's joint torque sensors. **Estimates**, not identified values:
/// KUKA gives the LWR-4 as about 16 kg in all; the moving links get 14.4 kg of it, apportioned by
/// size (2.7 kg each for the four big links, 1.7, 1.6 and 0.3 kg for the wrist), with each centre
/// of mass put 0.1 m from the joint along the link (the link's half of the 0.40 m upper arm or the
/// 0.39 m forearm), the wrist's at the wrist point and the flange's 5 cm out. The DLR-HIT hand is
/// taken as 1.5 kg, 4 cm behind the palm surface. Replace these with an identified model (e.g.
/// the controller's own `gravity[7]`) when one is at hand; a skill should threshold the external
/// torque estimate, which does not depend on them.
#[derive(Debug, Clone, PartialEq)]
pub struct MassModel {
    /// Mass of link `i` (moved by joints 1..=i+1), kg.
    pub link_mass: [f64; 7],
    /// Centre of mass of link `i` in joint `i`'s frame (the chain's `joints[i]`), m.
    pub link_com: [Vector3<f64>; 7],
    /// The hand's mass (kg).
    pub hand_mass: f64,
    /// The hand's centre of mass in the palm frame (m); -z is behind the palm surface.
    pub hand_com: Vector3<f64>,
}

impl Default for MassModel {
    fn default() -> Self {
        Self {
            link_mass: [2.7, 2.7, 2.7, 2.7, 1.7, 1.6, 0.3],
            link_com: [
                Vector3::new(0.0, 0.0, -0.1),
                Vector3::new(0.0, 0.1, 0.0),
                Vector3::new(0.0, 0.0, -0.1),
                Vector3::new(0.0, -0.1, 0.0),
                Vector3::new(0.0, 0.0, -0.1),
                Vector3::zeros(),
                Vector3::new(0.0, 0.0, 0.05),
            ],
            hand_mass: 1.5,
            hand_com: Vector3::new(0.0, 0.0, -0.04),
        }
    }
}

impl MassModel {
    /// The joint torques that hold the links and the hand against gravity (what the gravity
    /// compensation adds to the motor torques), for the chain posed in the arm base, the arm
    /// base and the palm in the world, and gravity `g` (m/s², world -z).
    pub fn holding_torque(
        &self,
        chain: &ChainFrames,
        arm_base: &Isometry3<f64>,
        palm: &Isometry3<f64>,
        g: f64,
    ) -> JointVector {
        let up = arm_base.inverse().rotation * Vector3::z();
        let mut tau = JointVector::zeros();
        for (i, frame) in chain.joints.iter().enumerate() {
            let com = frame * Point3::from(self.link_com[i]);
            let j = Lwr4::jacobian_of_point(chain, &com.coords, i + 1);
            tau += j.fixed_rows::<3>(0).transpose() * (up * (self.link_mass[i] * g));
        }
        let hand = arm_base.inverse() * (palm * Point3::from(self.hand_com));
        let j = Lwr4::jacobian_of_point(chain, &hand.coords, 7);
        tau + j.fixed_rows::<3>(0).transpose() * (up * (self.hand_mass * g))
    }
}

/// The arm's simulated state.
///
/// The controller tracks the commanded position through a spring-damper per joint,
/// `tau = K (q_cmd - q) - D qdot` with `D = 2 zeta sqrt(K I)`, on top of its own gravity
/// compensation (so gravity does not move the arm, but the weight of a held object and every
/// contact force do: they enter as external torques `J^T F` and deflect the arm as much as the
/// low stiffness lets them). The joint torque sensors see the compensation all the same: the
/// measured torque (FRI's `msrJntTrq`) is the impedance torque plus the torque that holds the
/// links and the hand up, from the estimated masses of [`MassModel`], as on the real arm; only
/// the external torque estimate (`estExtJntTrq`) has gravity taken out. Joint inertias are constant and diagonal: a simplification that keeps
/// the deflection honest (it depends only on stiffness) and the step cheap.
///
/// Like the real controller, a command that leaves the position limits, or whose velocity or
/// acceleration exceeds the limits scaled by the safety factor, stops the arm: it brakes where it
/// is and refuses commands until recovered. The controller knows only its own cycle, so velocity
/// and acceleration are the differences between this cycle's command and the last one accepted,
/// divided by the fixed 2 ms cycle, never by the wall time since the last write: a remote that
/// misses cycles and then catches up along its trajectory makes a jump, and is stopped for it.
/// Once commanding (from the first accepted write until `recover`), a remote that misses
/// [`DEFAULT_MISSED_CYCLE_LIMIT`] cycles in a row loses command mode as the FRI controller's
/// communication check would, and the arm stops the same way.
#[derive(Debug, Clone)]
pub struct ArmSim {
    /// The true arm's kinematics and the controller's limits (position, velocity,
    /// acceleration, torque).
    pub model: Lwr4,
    /// Joint positions (rad), joint 1 first.
    pub q: JointVector,
    /// Joint velocities (rad/s).
    pub qd: JointVector,
    /// The command the impedance controller tracks: the last one accepted, or the current
    /// position after a stop or `recover`.
    pub command: JointCommand,
    /// Joint inertias about each axis (kg m²), constant.
    pub inertia: JointVector,
    /// The controller's `safetyLimits` factor on velocity and acceleration.
    pub safety_factor: f64,
    /// Last impedance (motor) torque per joint (Nm), clamped to the torque limits; while faulted,
    /// the brakes' torque, which cancels the external one.
    pub torque_motor: JointVector,
    /// Last external torque per joint (Nm): contacts and held loads as `J^T F`, gravity of the
    /// arm excluded.
    pub torque_external: JointVector,
    /// The gravity compensation's share of the motor torques (see [`MassModel`]).
    pub torque_gravity: JointVector,
    /// The link and hand masses the gravity compensation (and the torque sensors) account for.
    pub masses: MassModel,
    /// This cycle's sensor noise on the measured and the external torques, drawn once per step
    /// by the world from the arm's own stream.
    pub noise_measured: JointVector,
    /// This cycle's noise on the external torque estimate (Nm).
    pub noise_external: JointVector,
    /// Why the controller stopped the arm, while it is stopped; `None` when it accepts commands.
    pub fault: Option<String>,
    /// Consecutive cycles without a command, while commanding, that stop the arm (at least 1).
    pub missed_cycle_limit: u32,
    /// Consecutive cycles missed so far.
    pub missed_cycles: u32,
    /// True from the first accepted command until `recover`.
    pub commanding: bool,
    /// A command arrived in the current cycle.
    written: bool,
    /// The command accepted by the end of the last cycle, and its velocity: what this cycle's
    /// command is checked against (a second write in one cycle replaces the first).
    cycle_q: JointVector,
    cycle_velocity: JointVector,
    last_command_velocity: JointVector,
}

impl ArmSim {
    /// An arm at rest at `q` (rad), holding it with the soft default command, not yet commanding.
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
            torque_gravity: JointVector::zeros(),
            masses: MassModel::default(),
            noise_measured: JointVector::zeros(),
            noise_external: JointVector::zeros(),
            fault: None,
            missed_cycle_limit: DEFAULT_MISSED_CYCLE_LIMIT,
            missed_cycles: 0,
            commanding: false,
            written: false,
            cycle_q: q,
            cycle_velocity: JointVector::zeros(),
            last_command_velocity: JointVector::zeros(),
        }
    }

    fn stop(&mut self, reason: String) {
        tracing::warn!(%reason, "simulated arm controller stopped the arm");
        self.fault = Some(reason);
        self.qd = JointVector::zeros();
        self.hold_here();
    }

    /// Command the measured position, with no velocity carried into the next cycle's checks.
    fn hold_here(&mut self) {
        self.command.q = self.q;
        self.last_command_velocity = JointVector::zeros();
        self.cycle_q = self.q;
        self.cycle_velocity = JointVector::zeros();
    }

    /// Accept this cycle's command, checking it as the controller does.
    pub fn write(&mut self, cmd: &JointCommand) -> Result<(), DriverError> {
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
        let dt = ARM_CYCLE.as_secs_f64();
        let v = (cmd.q - self.cycle_q) / dt;
        let a = (v - self.cycle_velocity) / dt;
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
        self.written = true;
        self.commanding = true;
        Ok(())
    }

    /// Leave command mode holding where the arm is, as a remote side that stops commanding
    /// does: the command becomes the measured position (the joint springs brake the arm), and
    /// cycles without a command no longer count as missed. A fault stays until `recover`.
    pub fn stop_commanding(&mut self) {
        self.hold_here();
        self.commanding = false;
        self.missed_cycles = 0;
        self.written = false;
    }

    /// Leave the fault state (and command mode), holding the current position.
    pub fn recover(&mut self) {
        self.fault = None;
        self.qd = JointVector::zeros();
        self.stop_commanding();
    }

    /// Close the current command cycle: count it as missed if it brought no command while
    /// commanding, and stop the arm once too many were missed in a row.
    fn end_cycle(&mut self) {
        if self.fault.is_none() && self.commanding {
            if self.written {
                self.missed_cycles = 0;
            } else {
                self.missed_cycles += 1;
                if self.missed_cycles >= self.missed_cycle_limit.max(1) {
                    let reason = format!(
                        "no command for {} consecutive cycles: command mode lost",
                        self.missed_cycles
                    );
                    self.stop(reason);
                }
            }
        }
        self.written = false;
        self.cycle_q = self.command.q;
        self.cycle_velocity = self.last_command_velocity;
    }

    /// Advance one cycle of `dt` under the external torques `tau_ext` (Nm).
    pub fn step(&mut self, dt: f64, tau_ext: &JointVector) {
        self.end_cycle();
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

    #[test]
    fn tracks_a_command_through_the_spring() {
        let mut arm = ArmSim::new(Lwr4::default(), JointVector::zeros());
        let mut cmd = JointCommand::soft(JointVector::zeros());
        // Ramp joint 2 to 0.1 rad within the velocity and acceleration limits.
        for i in 1..=250u64 {
            let s = (i as f64 / 250.0).min(1.0);
            cmd.q[1] = 0.1 * (3.0 * s * s - 2.0 * s * s * s);
            arm.write(&cmd).unwrap();
            arm.step(0.002, &JointVector::zeros());
        }
        // Keep commanding the goal every cycle, as the FRI remote must.
        for _ in 0..500 {
            arm.write(&cmd).unwrap();
            arm.step(0.002, &JointVector::zeros());
        }
        assert!(arm.fault.is_none());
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
        let err = arm.write(&cmd).unwrap_err();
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
            arm.write(&JointCommand::soft(JointVector::zeros())),
            Err(DriverError::Faulted { .. })
        ));
        arm.recover();
        arm.write(&JointCommand::soft(JointVector::zeros()))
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
            arm.write(&cmd),
            Err(DriverError::LimitViolation {
                what: "position",
                ..
            })
        ));
    }

    /// A ramp of joint 4 at `speed` rad/s, one command per cycle, skipping the cycles in `skip`.
    fn ramp(
        arm: &mut ArmSim,
        speed: f64,
        cycles: u32,
        skip: std::ops::Range<u32>,
    ) -> Result<(), DriverError> {
        for i in 1..=cycles {
            if !skip.contains(&i) {
                let mut q = JointVector::zeros();
                q[3] = speed * 0.002 * i as f64;
                arm.write(&JointCommand::soft(q))?;
            }
            arm.step(0.002, &JointVector::zeros());
        }
        Ok(())
    }

    #[test]
    fn catching_up_after_missed_cycles_is_a_velocity_jump() {
        // 1.5 rad/s on joint 4 (limit 160 deg/s = 2.79 rad/s), accelerated gently.
        let speed = 1.5;
        let mut arm = ArmSim::new(Lwr4::default(), JointVector::zeros());
        arm.last_command_velocity[3] = speed;
        arm.cycle_velocity[3] = speed;
        ramp(&mut arm, speed, 20, 0..0).expect("a steady ramp passes");
        // Miss cycles 21 and 22: the command for 23 is three cycles' travel in one cycle.
        let mut arm2 = ArmSim::new(Lwr4::default(), JointVector::zeros());
        arm2.last_command_velocity[3] = speed;
        arm2.cycle_velocity[3] = speed;
        let err = ramp(&mut arm2, speed, 30, 21..23).unwrap_err();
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
        assert!(arm2.fault.is_some());
    }

    #[test]
    fn missing_cycles_while_commanding_stops_the_arm_until_recovered() {
        let mut arm = ArmSim::new(Lwr4::default(), JointVector::zeros());
        arm.missed_cycle_limit = 3;
        // Not yet commanding: no commands, no fault.
        for _ in 0..50 {
            arm.step(0.002, &JointVector::zeros());
        }
        assert!(arm.fault.is_none());
        let hold = JointCommand::soft(JointVector::zeros());
        arm.write(&hold).unwrap();
        arm.step(0.002, &JointVector::zeros());
        // Two misses are tolerated, and a command resets the count.
        for _ in 0..2 {
            arm.step(0.002, &JointVector::zeros());
        }
        arm.write(&hold).unwrap();
        for _ in 0..3 {
            arm.step(0.002, &JointVector::zeros());
        }
        assert!(
            arm.fault.is_none(),
            "stopped after {} misses",
            arm.missed_cycles
        );
        arm.step(0.002, &JointVector::zeros());
        assert!(
            arm.fault.is_some(),
            "three missed cycles should stop the arm"
        );
        assert!(matches!(arm.write(&hold), Err(DriverError::Faulted { .. })));
        arm.recover();
        for _ in 0..10 {
            arm.step(0.002, &JointVector::zeros());
        }
        assert!(
            arm.fault.is_none(),
            "after recover the arm is out of command mode"
        );
        arm.write(&hold).unwrap();
    }
}
