//! The arm interface: one FRI cycle at a time.

use std::time::Duration;

use nalgebra::SVector;
use serde::{Deserialize, Serialize};

use crate::arm_loop::Pacing;
use crate::error::DriverError;
use crate::lwr4::Lwr4;

/// Seven joint values (positions in rad, torques in Nm, stiffness in Nm/rad, ...).
pub type JointVector = SVector<f64, 7>;

/// One measurement of the arm, as FRI reports it every cycle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArmState {
    /// Time of the measurement on the run's clock (`rosie_time::Clock`); the controller schedules
    /// its 240 Hz IK from it.
    pub stamp: Duration,
    /// Measured joint positions (msrJntPos).
    pub q: JointVector,
    /// The position the controller is currently commanded to (cmdJntPos + FRI offset).
    pub q_commanded: JointVector,
    /// Measured joint torques (msrJntTrq): what the joint torque sensors read, so it includes the
    /// torque that holds the arm and the hand up against gravity (tens of Nm on joints 2 and 4)
    /// and depends on the pose. To detect a contact, threshold `torque_external`, not this.
    pub torque_measured: JointVector,
    /// The controller's estimate of external joint torques (estExtJntTrq): what a contact or a
    /// push does to the arm.
    pub torque_external: JointVector,
    /// True while the controller accepts commands: on FRI, command mode with the drives on and no
    /// fault; the simulator accepts one whenever it is not faulted (also right after
    /// [`Arm::stop`], where FRI first needs the robot program to switch back to command mode).
    pub commanding: bool,
}

/// One cycle's command in joint impedance mode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointCommand {
    /// Commanded joint positions (rad).
    pub q: JointVector,
    /// Joint stiffness (Nm/rad); low values make the arm yield to contacts.
    pub stiffness: JointVector,
    /// Normalised joint damping (0.7 = critical).
    pub damping: JointVector,
}

impl JointCommand {
    /// The seed robot's safe, soft setting: low stiffness per joint, damping 0.7.
    pub fn soft(q: JointVector) -> Self {
        Self {
            q,
            stiffness: JointVector::from_column_slice(&[
                800.0, 800.0, 400.0, 400.0, 150.0, 80.0, 40.0,
            ]),
            damping: JointVector::repeat(0.7),
        }
    }

    /// The command as a check of its own values: finite, stiffness and damping not negative.
    pub fn validate(&self, device: &'static str) -> Result<(), DriverError> {
        let bad = |what: &str| DriverError::InvalidCommand {
            device,
            reason: what.to_string(),
        };
        if self.q.iter().any(|v| !v.is_finite()) {
            return Err(bad("joint position is not finite"));
        }
        if self.stiffness.iter().any(|v| !v.is_finite() || *v < 0.0) {
            return Err(bad("stiffness must be finite and >= 0"));
        }
        if self.damping.iter().any(|v| !v.is_finite() || *v < 0.0) {
            return Err(bad("damping must be finite and >= 0"));
        }
        Ok(())
    }
}

/// A 7-DOF arm in joint impedance mode.
///
/// An arm is driven by one loop (see [`crate::arm_loop`]): the loop owns it and calls `read` and
/// `write` once per cycle; skills never hold it.
///
/// On the robot the arm's control loop is a real-time thread paced by the controller's datagrams,
/// not a tokio task: every 2 ms it `read`s the measurement and `write`s one joint command (joint
/// positions, stiffness, damping; joint impedance mode). The methods are therefore synchronous
/// and cheap. The first command after connecting must mirror the measured commanded position
/// (`ArmState::q_commanded`), or the controller's velocity check stops the arm.
pub trait Arm: Send {
    /// How this backend's cycles are paced: by the device's datagrams, or by a timer.
    fn pacing(&self) -> Pacing;
    /// The kinematic model and limits of this arm.
    fn model(&self) -> &Lwr4;
    /// The latest measurement. On the robot this waits for the cycle's datagram; a lost link is
    /// `DriverError::Timeout` / `ConnectionLost`.
    fn read(&mut self) -> Result<ArmState, DriverError>;
    /// This cycle's command. A command outside the position, velocity or acceleration limits
    /// stops the arm (`DriverError::LimitViolation`, then `Faulted` until `recover`).
    fn write(&mut self, command: &JointCommand) -> Result<(), DriverError>;
    /// Leave a fault state and hold the current position (the operator's acknowledge).
    fn recover(&mut self) -> Result<(), DriverError>;
    /// Bring the arm to rest where it is and leave command mode: command the measured position,
    /// so the joint springs brake it and it holds. Called by the loop when it ends; safe to call
    /// at any time, also when the arm is faulted or the link is gone (then it does what still
    /// can be done). On FRI the remote cannot leave command mode by itself: the backend keeps
    /// answering every measurement with the hold command while it asks the robot's program to
    /// switch to monitor mode (the KRL handshake), until the measurement shows monitor mode or a
    /// bounded time has passed; a remote that simply fell silent would have the controller stop
    /// the arm with a fault instead. The simulator leaves command mode at once.
    fn stop(&mut self) -> Result<(), DriverError>;
}
