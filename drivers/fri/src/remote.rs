//! The remote side of FRI: the [`Arm`] the executive's 500 Hz loop drives on the real LWR-4.
//!
//! The controller sets the pace. `read` blocks on the socket until the next measurement, and
//! every measurement gets exactly one answer within its cycle:
//!
//! - in command mode, the command the loop `write`s, after the [`CommandGuard`]'s checks;
//! - otherwise (monitor mode, a fault, braking, the handshake) an answer `read` itself sends at
//!   once: the mirror of the controller's commanded position outside command mode, so the arm
//!   does not jump when command mode begins, or a step of the brake;
//! - a measurement the loop did not answer (its cycle failed before writing) is answered late,
//!   at the next `read`, with a braking step, and counted.
//!
//! Faults stop the arm by braking it at the acceleration limit, then asking the KRL program to
//! leave command mode, all while still answering every measurement: a remote that just fell
//! silent would make the controller stop the arm with an error instead. The faults:
//! [`FriConfig::max_lost_in_a_row`] measurements lost in a row, a quality of UNACCEPTABLE in
//! command mode (commanding needs BAD or better), the controller dropping out of command mode or
//! switching its drives off, and a command the guard refuses. The first `read` after the fault
//! returns it as [`DriverError::Faulted`] with the reason; later reads report the arm as not
//! commanding until [`Arm::recover`] runs the handshake into command mode again. A link silent
//! for [`FriConfig::silence_timeout`] is [`DriverError::ConnectionLost`], which ends the loop.

use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::time::{Duration, Instant};

use rosie_drivers::arm_loop::Pacing;
use rosie_drivers::{ARM_CYCLE, Arm, ArmState, DriverError, JointCommand, JointVector, Lwr4};
use rosie_time::Clock;

use crate::command::Command;
use crate::config::FriConfig;
use crate::guard::{CommandGuard, Reference};
use crate::handshake::ModeRequest;
use crate::header::{Header, seq_ahead};
use crate::krl::KrlData;
use crate::link::{Counters, LinkMonitor};
use crate::measurement::Measurement;
use crate::modes::{ControlMode, FriState, Quality};

const DEVICE: &str = "arm";

/// Why the remote could not start.
#[derive(Debug, thiserror::Error)]
pub enum FriError {
    /// The settings are inconsistent.
    #[error("FRI settings: {0}")]
    Config(String),
    /// The socket could not be opened or set up.
    #[error("FRI socket on {addr}: {source}")]
    Socket {
        /// The address it was to listen on.
        addr: SocketAddr,
        /// What the system said.
        source: std::io::Error,
    },
    /// The controller did not send a measurement, or refused the handshake.
    #[error(transparent)]
    Driver(#[from] DriverError),
}

/// What the remote is doing with the arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// Mirroring: the controller is (or is to be) in monitor mode.
    Monitor,
    /// The loop's commands go through.
    Commanding,
    /// A fault: the commanded position is braked to rest.
    Braking,
    /// At rest, asking the KRL program to leave command mode.
    Leaving,
}

/// The LWR-4 over FRI: the remote side of the link.
pub struct FriArm {
    socket: UdpSocket,
    controller: SocketAddr,
    config: FriConfig,
    model: Lwr4,
    clock: Arc<dyn Clock>,
    guard: CommandGuard,
    counters: Arc<Counters>,
    latest: Measurement,
    answered: bool,
    own_seq: u16,
    sent_any: bool,
    reference: Reference,
    sent_v: JointVector,
    gains: (JointVector, JointVector),
    phase: Phase,
    want_command: bool,
    fault: Option<String>,
    fault_reported: bool,
    buf: Box<[u8; 2048]>,
}

impl FriArm {
    /// Listens on `config.bind`, waits for the controller's first measurement and runs the
    /// handshake into command mode (hardware.md: the KRL program switches once the state is MON,
    /// the quality PERFECT and the control mode JNT_IMP).
    pub fn connect(
        config: FriConfig,
        model: Lwr4,
        clock: Arc<dyn Clock>,
    ) -> Result<Self, FriError> {
        let socket = Self::bind(&config)?;
        Self::connect_on(socket, config, model, clock)
    }

    /// [`FriArm::connect`] on a socket already bound (to learn its port before the controller
    /// is told where to send).
    pub fn connect_on(
        socket: UdpSocket,
        config: FriConfig,
        model: Lwr4,
        clock: Arc<dyn Clock>,
    ) -> Result<Self, FriError> {
        let mut arm = Self::listen_on(socket, config, model, clock)?;
        arm.want_command = true;
        arm.run_handshake()?;
        Ok(arm)
    }

    /// The socket `config.bind` names.
    pub fn bind(config: &FriConfig) -> Result<UdpSocket, FriError> {
        UdpSocket::bind(config.bind).map_err(|source| FriError::Socket {
            addr: config.bind,
            source,
        })
    }

    /// Waits on `socket` for the first measurement, answering in monitor mode; no request for
    /// command mode is made (what a hardware check wants).
    pub fn listen_on(
        socket: UdpSocket,
        config: FriConfig,
        model: Lwr4,
        clock: Arc<dyn Clock>,
    ) -> Result<Self, FriError> {
        config.check().map_err(FriError::Config)?;
        let guard = {
            let mut g = CommandGuard::new(model.limits.clone(), ARM_CYCLE.as_secs_f64());
            g.jump_cycles = config.jump_cycles;
            g
        };
        let soft = JointCommand::soft(JointVector::zeros());
        let mut arm = Self {
            controller: config.controller.unwrap_or(config.bind),
            socket,
            guard,
            counters: Arc::new(Counters::default()),
            latest: Measurement::zeroed(),
            answered: true,
            own_seq: 0,
            sent_any: false,
            reference: Reference {
                q: JointVector::zeros(),
                v: JointVector::zeros(),
            },
            sent_v: JointVector::zeros(),
            gains: (soft.stiffness, soft.damping),
            phase: Phase::Monitor,
            want_command: false,
            fault: None,
            fault_reported: true,
            buf: Box::new([0; 2048]),
            config,
            model,
            clock,
        };
        let timeout = |arm: &Self, d: Duration| {
            arm.socket
                .set_read_timeout(Some(d))
                .map_err(|source| FriError::Socket {
                    addr: arm.config.bind,
                    source,
                })
        };
        timeout(&arm, arm.config.handshake_timeout)?;
        arm.receive(true)?;
        timeout(&arm, arm.config.silence_timeout)?;
        arm.answer_fallback();
        Ok(arm)
    }

    /// The address the remote listens on (the port the controller must send to).
    pub fn local_addr(&self) -> Option<SocketAddr> {
        self.socket.local_addr().ok()
    }

    /// A reader of the link counters, for reports while the loop owns the arm.
    pub fn link(&self) -> LinkMonitor {
        LinkMonitor(self.counters.clone())
    }

    /// The latest measurement, every field.
    pub fn latest(&self) -> &Measurement {
        &self.latest
    }

    /// Answers measurements in monitor mode for `duration` (wall time): what a hardware check
    /// does to watch the link without commanding.
    pub fn monitor_for(&mut self, duration: Duration) -> Result<(), DriverError> {
        let end = Instant::now() + duration;
        while Instant::now() < end {
            self.read()?;
        }
        Ok(())
    }

    /// The next fresh measurement: refused, foreign and out-of-order datagrams are counted and
    /// skipped; a gap in the controller's counter is counted as loss. `first` accepts any
    /// counter (and learns the controller's address when none is configured).
    fn receive(&mut self, first: bool) -> Result<u32, DriverError> {
        loop {
            let (n, from) = match self.socket.recv_from(&mut self.buf[..]) {
                Ok(x) => x,
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) =>
                {
                    let after = if first {
                        self.config.handshake_timeout
                    } else {
                        self.config.silence_timeout
                    };
                    return Err(DriverError::ConnectionLost {
                        device: DEVICE,
                        reason: format!(
                            "no FRI measurement datagram for {} ms on {}",
                            after.as_millis(),
                            self.config.bind
                        ),
                    });
                }
                Err(e) => {
                    return Err(DriverError::ConnectionLost {
                        device: DEVICE,
                        reason: format!("FRI socket: {e}"),
                    });
                }
            };
            if first && self.config.controller.is_none() {
                self.controller = from;
            } else if from != self.controller {
                Counters::add(&self.counters.foreign, 1);
                continue;
            }
            let m = match Measurement::decode(&self.buf[..n]) {
                Ok(m) => m,
                Err(e) => {
                    let seen = self
                        .counters
                        .rejected
                        .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    if seen.is_power_of_two() || seen == 0 {
                        tracing::warn!(error = %e, refused = seen + 1, "FRI datagram refused");
                    }
                    continue;
                }
            };
            let lost = if first {
                0
            } else {
                let ahead = seq_ahead(m.header.send_seq, self.latest.header.send_seq);
                if ahead <= 0 {
                    Counters::add(&self.counters.out_of_order, 1);
                    continue;
                }
                (ahead - 1) as u32
            };
            if lost > 0 {
                Counters::add(&self.counters.lost, u64::from(lost));
                self.counters
                    .longest_loss
                    .fetch_max(u64::from(lost), std::sync::atomic::Ordering::Relaxed);
            }
            Counters::add(&self.counters.received, 1);
            // Did the controller get our last answer?
            let delivered = !self.sent_any || m.header.refl_seq == self.own_seq;
            if self.sent_any && !delivered {
                let gone = seq_ahead(self.own_seq, m.header.refl_seq).max(1);
                Counters::add(&self.counters.answers_lost, gone as u64);
            }
            let q_ref = JointVector::from_fn(|j, _| f64::from(m.commanded_position()[j]));
            let v_ref = if delivered {
                self.sent_v
            } else {
                self.reference.v
            };
            self.reference = Reference { q: q_ref, v: v_ref };
            self.latest = m;
            self.answered = false;
            return Ok(lost);
        }
    }

    fn raise(&mut self, reason: String, then: Phase) {
        if self.fault.is_none() {
            tracing::error!(%reason, "FRI remote stopping the arm");
            self.fault = Some(reason);
            self.fault_reported = false;
        }
        self.phase = then;
        self.want_command = false;
    }

    /// The faults this measurement shows, given what the remote is doing.
    fn supervise(&mut self, lost: u32) {
        let m = &self.latest;
        let (state, quality, drives) = (m.intf.state, m.intf.quality, m.robot.drives_on());
        if self.phase != Phase::Commanding {
            return;
        }
        if lost >= self.config.max_lost_in_a_row {
            let reason = format!(
                "{lost} FRI measurement datagrams lost in a row ({} ms without a measurement; \
                 the limit is {}): the link cannot carry command mode",
                (lost + 1) * 2,
                self.config.max_lost_in_a_row
            );
            self.raise(reason, Phase::Braking);
        } else if !quality.allows_commanding() {
            let reason = format!(
                "FRI link quality fell to {} in command mode (commanding needs BAD or \
                 better): leaving command mode (the controller reports {})",
                quality.name(),
                state.name()
            );
            self.raise(reason, Phase::Braking);
        } else if state != FriState::Command {
            let reason = format!(
                "the controller left command mode (state {}, quality {})",
                state.name(),
                quality.name()
            );
            self.raise(reason, Phase::Monitor);
        } else if !drives {
            let reason = format!("the arm's drives went off (power {:#04x})", m.robot.power);
            self.raise(reason, Phase::Monitor);
        }
    }

    fn send(&mut self, q: &JointVector, request: ModeRequest) {
        self.own_seq = self.own_seq.wrapping_add(1);
        let mut krl = KrlData::default();
        self.config.krl.write(&mut krl, request);
        let f = |v: &JointVector| std::array::from_fn(|j| v[j] as f32);
        let cmd = Command::joint_impedance(
            Header {
                send_seq: self.own_seq,
                refl_seq: self.latest.header.send_seq,
                ..Header::default()
            },
            krl,
            f(q),
            f(&self.gains.0),
            f(&self.gains.1),
        );
        if let Err(e) = self.socket.send_to(&cmd.encode(), self.controller) {
            tracing::warn!(error = %e, "FRI answer not sent");
        }
        self.sent_any = true;
        self.answered = true;
    }

    /// Answers the latest measurement without the loop's command: mirror, brake or leave.
    fn answer_fallback(&mut self) {
        let m = &self.latest;
        let in_command = m.intf.state == FriState::Command;
        let factor = f64::from(m.intf.safety_limits);
        match self.phase {
            Phase::Monitor => {
                let ready = m.intf.state == FriState::Monitor
                    && m.intf.quality == Quality::Perfect
                    && m.robot.control == ControlMode::JointImpedance
                    && m.robot.drives_on();
                let request = if in_command && !self.want_command {
                    ModeRequest::Leave
                } else if self.want_command && ready {
                    ModeRequest::Enter
                } else {
                    ModeRequest::None
                };
                let q = self.reference.q;
                self.sent_v = JointVector::zeros();
                self.send(&q, request);
            }
            Phase::Commanding | Phase::Braking => {
                let b = self.guard.brake(&self.reference, factor);
                if self.phase == Phase::Braking && !b.shaped {
                    self.phase = Phase::Leaving;
                }
                self.sent_v = b.v;
                self.send(&b.q, ModeRequest::None);
            }
            Phase::Leaving => {
                if !in_command {
                    self.phase = Phase::Monitor;
                }
                let q = self.reference.q;
                self.sent_v = JointVector::zeros();
                self.send(
                    &q,
                    if in_command {
                        ModeRequest::Leave
                    } else {
                        ModeRequest::None
                    },
                );
            }
        }
    }

    /// Runs measurements through the fallback answers until the phase settles: into command
    /// mode when `want_command`, else into monitor mode with the controller out of command mode.
    fn run_handshake(&mut self) -> Result<(), DriverError> {
        // Counted in the controller's cycles, not wall time: a lock-step controller's time
        // runs at its own pace, and the budget is what the robot would give.
        let budget =
            (self.config.handshake_timeout.as_secs_f64() / ARM_CYCLE.as_secs_f64()).ceil() as u64;
        let mut cycles = 0u64;
        loop {
            let m = &self.latest;
            let in_command = m.intf.state == FriState::Command;
            if self.want_command
                && self.phase == Phase::Monitor
                && in_command
                && m.robot.drives_on()
            {
                self.phase = Phase::Commanding;
                self.reference.v = JointVector::zeros();
                if !self.answered {
                    let q = self.reference.q;
                    self.sent_v = JointVector::zeros();
                    self.send(&q, ModeRequest::None);
                }
                return Ok(());
            }
            if !self.want_command && self.phase == Phase::Monitor && !in_command {
                if !self.answered {
                    self.answer_fallback();
                }
                return Ok(());
            }
            if cycles >= budget {
                let m = &self.latest;
                let reason = format!(
                    "the controller did not {} command mode within {} ms of its cycles \
                     (state {}, quality {}, control {}, power {:#04x}; entering needs MON, \
                     PERFECT, JNT_IMP and the drives on)",
                    if self.want_command { "enter" } else { "leave" },
                    self.config.handshake_timeout.as_millis(),
                    m.intf.state.name(),
                    m.intf.quality.name(),
                    m.robot.control.name(),
                    m.robot.power
                );
                self.want_command = false;
                return Err(DriverError::Faulted {
                    device: DEVICE,
                    reason,
                });
            }
            if !self.answered {
                self.answer_fallback();
            }
            let lost = self.receive(false)?;
            cycles += 1 + u64::from(lost);
        }
    }

    fn to_vec(a: &[f32; 7]) -> JointVector {
        JointVector::from_fn(|j, _| f64::from(a[j]))
    }
}

impl Arm for FriArm {
    fn pacing(&self) -> Pacing {
        Pacing::Device { nominal: ARM_CYCLE }
    }

    fn model(&self) -> &Lwr4 {
        &self.model
    }

    fn read(&mut self) -> Result<ArmState, DriverError> {
        if !self.answered {
            Counters::add(&self.counters.late_answers, 1);
            self.answer_fallback();
        }
        let lost = self.receive(false)?;
        self.supervise(lost);
        let commanding = self.phase == Phase::Commanding;
        if !commanding {
            self.answer_fallback();
        }
        let m = &self.latest;
        let state = ArmState {
            stamp: self.clock.now(),
            q: Self::to_vec(&m.msr_jnt_pos),
            q_commanded: Self::to_vec(&m.commanded_position()),
            torque_measured: Self::to_vec(&m.msr_jnt_trq),
            torque_external: Self::to_vec(&m.est_ext_jnt_trq),
            commanding,
        };
        if !self.fault_reported {
            self.fault_reported = true;
            if let Some(reason) = &self.fault {
                return Err(DriverError::Faulted {
                    device: DEVICE,
                    reason: reason.clone(),
                });
            }
        }
        Ok(state)
    }

    fn write(&mut self, command: &JointCommand) -> Result<(), DriverError> {
        command.validate(DEVICE)?;
        if self.answered {
            // Not commanding: `read` answered already.
            return match &self.fault {
                Some(reason) => Err(DriverError::Faulted {
                    device: DEVICE,
                    reason: reason.clone(),
                }),
                None => Ok(()),
            };
        }
        let factor = f64::from(self.latest.intf.safety_limits);
        match self.guard.check(&command.q, &self.reference, factor) {
            Ok(checked) => {
                if checked.shaped {
                    Counters::add(&self.counters.shaped, 1);
                }
                self.gains = (command.stiffness, command.damping);
                self.sent_v = checked.v;
                self.send(&checked.q, ModeRequest::None);
                Ok(())
            }
            Err(e) => {
                self.raise(
                    format!("command refused before sending: {e}"),
                    Phase::Braking,
                );
                self.fault_reported = true;
                self.answer_fallback();
                Err(e)
            }
        }
    }

    fn recover(&mut self) -> Result<(), DriverError> {
        self.fault = None;
        self.fault_reported = true;
        if self.phase == Phase::Commanding {
            return Ok(());
        }
        self.want_command = true;
        if !self.answered {
            self.answer_fallback();
        }
        self.receive(false)?;
        self.run_handshake()
    }

    fn stop(&mut self) -> Result<(), DriverError> {
        self.want_command = false;
        if self.phase == Phase::Commanding {
            self.phase = Phase::Braking;
        }
        if !self.answered {
            self.answer_fallback();
        }
        loop {
            self.receive(false)?;
            if self.phase == Phase::Monitor && self.latest.intf.state != FriState::Command {
                self.answer_fallback();
                return Ok(());
            }
            self.answer_fallback();
            // Bounded: the brake ends, and the handshake's own timeout ends the rest.
            if self.phase == Phase::Leaving || self.phase == Phase::Monitor {
                return self.run_handshake();
            }
        }
    }
}

impl std::fmt::Debug for FriArm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FriArm")
            .field("controller", &self.controller)
            .field("phase", &self.phase)
            .field("fault", &self.fault)
            .finish_non_exhaustive()
    }
}
