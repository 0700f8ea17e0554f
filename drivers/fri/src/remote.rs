//! The remote side of FRI: the [`Arm`] the executive's 500 Hz loop drives on the real LWR-4.
//!
//! The controller sets the pace. `read` blocks on the socket until the next measurement, and
//! every measurement gets exactly one answer, within its cycle unless the loop failed to write:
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

/// A counter this far behind the last one is the controller's side starting again (FRI closed
/// and opened by the KRL program), not a late datagram.
const RESTART_WINDOW: i32 = 16;

/// Cycles a brake may take before the remote asks to leave command mode regardless: the
/// longest stop from the velocity limits at a tenth of the acceleration limits, with room.
const BRAKE_CYCLES_MAX: u32 = 600;

/// What came with a measurement.
#[derive(Debug, Clone, Copy, Default)]
struct Arrival {
    /// Measurements lost before it (a gap in the counter).
    lost: u32,
    /// The counter jumped far back: the controller's side restarted.
    restarted: bool,
}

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
    undelivered: u32,
    braking_for: u32,
    /// The socket's read timeout as last set.
    read_timeout: Duration,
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
            undelivered: 0,
            braking_for: 0,
            read_timeout: Duration::ZERO,
            buf: Box::new([0; 2048]),
            config,
            model,
            clock,
        };
        arm.receive(true)?;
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
    /// skipped; a gap in the controller's counter is counted as loss, a jump far back as a
    /// restart of the controller's side. `first` accepts any counter (and learns the
    /// controller's address when none is configured). Gives up with
    /// [`DriverError::ConnectionLost`] once no usable measurement came for the silence limit
    /// (the handshake limit for the first), whatever else arrived meanwhile.
    fn receive(&mut self, first: bool) -> Result<Arrival, DriverError> {
        let patience = if first {
            self.config.handshake_timeout
        } else {
            self.config.silence_timeout
        };
        let deadline = Instant::now() + patience;
        let mut refused = 0u64;
        let mut last_refusal = String::new();
        loop {
            // The whole patience for the first datagram; only what is left of it after a
            // refused one. The socket's timeout is set only when it changes: the usual cycle,
            // one good measurement, costs no extra system call.
            let left = if refused == 0 {
                patience
            } else {
                deadline.saturating_duration_since(Instant::now())
            };
            if left.is_zero() {
                return Err(self.silence(patience, refused, &last_refusal));
            }
            if self.read_timeout != left {
                if let Err(e) = self.socket.set_read_timeout(Some(left)) {
                    return Err(DriverError::ConnectionLost {
                        device: DEVICE,
                        reason: format!("FRI socket: {e}"),
                    });
                }
                self.read_timeout = left;
            }
            let (n, from) = match self.socket.recv_from(&mut self.buf[..]) {
                Ok(x) => x,
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) =>
                {
                    return Err(self.silence(patience, refused, &last_refusal));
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
                refused += 1;
                last_refusal = format!(
                    "a datagram from {from}, not the controller {}",
                    self.controller
                );
                continue;
            }
            let m = match Measurement::decode(&self.buf[..n]) {
                Ok(m) => match m.implausible() {
                    None => m,
                    Some(why) => {
                        self.refuse(&why);
                        refused += 1;
                        last_refusal = why;
                        continue;
                    }
                },
                Err(e) => {
                    let why = e.to_string();
                    self.refuse(&why);
                    refused += 1;
                    last_refusal = why;
                    continue;
                }
            };
            let mut arrival = Arrival::default();
            if !first {
                let ahead = seq_ahead(m.header.send_seq, self.latest.header.send_seq);
                if ahead <= -RESTART_WINDOW {
                    arrival.restarted = true;
                } else if ahead <= 0 {
                    Counters::add(&self.counters.out_of_order, 1);
                    refused += 1;
                    last_refusal = format!(
                        "measurement #{} came after #{} (out of order)",
                        m.header.send_seq, self.latest.header.send_seq
                    );
                    continue;
                } else {
                    arrival.lost = (ahead - 1) as u32;
                }
            }
            if arrival.lost > 0 {
                Counters::add(&self.counters.lost, u64::from(arrival.lost));
                self.counters.longest_loss.fetch_max(
                    u64::from(arrival.lost),
                    std::sync::atomic::Ordering::Relaxed,
                );
            }
            Counters::add(&self.counters.received, 1);
            // Did the controller get our last answer?
            let delivered = !self.sent_any || m.header.refl_seq == self.own_seq;
            if delivered {
                self.undelivered = 0;
            } else {
                let gone = seq_ahead(self.own_seq, m.header.refl_seq).max(1);
                Counters::add(&self.counters.answers_lost, gone as u64);
                self.undelivered = self.undelivered.saturating_add(1);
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
            return Ok(arrival);
        }
    }

    /// Counts a refused datagram; logs the first and then every power of two.
    fn refuse(&self, why: &str) {
        let seen = self
            .counters
            .rejected
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        if seen == 0 || (seen + 1).is_power_of_two() {
            tracing::warn!(refused = seen + 1, "FRI datagram refused: {why}");
        }
    }

    /// The link is gone: what the remote waited for, and what came instead.
    fn silence(&self, patience: Duration, refused: u64, last: &str) -> DriverError {
        let on = self
            .socket
            .local_addr()
            .map_or_else(|_| self.config.bind.to_string(), |a| a.to_string());
        let reason = if refused == 0 {
            format!(
                "no FRI measurement datagram for {} ms on {on}",
                patience.as_millis()
            )
        } else {
            format!(
                "no usable FRI measurement for {} ms on {on}: {refused} datagram(s) refused, \
                 the last {last}",
                patience.as_millis()
            )
        };
        DriverError::ConnectionLost {
            device: DEVICE,
            reason,
        }
    }

    fn raise(&mut self, reason: String, then: Phase) {
        if then == Phase::Braking && self.phase != Phase::Braking {
            self.braking_for = 0;
        }
        if self.fault.is_none() {
            tracing::error!(%reason, "FRI remote stopping the arm");
            self.fault = Some(reason);
            self.fault_reported = false;
        }
        self.phase = then;
        self.want_command = false;
    }

    /// The faults this measurement shows, given what the remote is doing.
    fn supervise(&mut self, arrival: Arrival) {
        let m = &self.latest;
        let (state, quality, drives) = (m.intf.state, m.intf.quality, m.robot.drives_on());
        let (control, error) = (m.robot.control, m.robot.error);
        if self.phase != Phase::Commanding {
            return;
        }
        let lost = arrival.lost;
        let limit = self.config.max_lost_in_a_row;
        let (reason, then) = if arrival.restarted {
            (
                "the controller's datagram counter started again (FRI was closed and opened on \
                 the controller)"
                    .to_string(),
                Phase::Braking,
            )
        } else if lost >= limit {
            (
                format!(
                    "{lost} FRI measurement datagrams lost in a row ({} ms without a \
                     measurement; the limit is {limit}): the link cannot carry command mode",
                    (lost + 1) * 2,
                ),
                Phase::Braking,
            )
        } else if self.undelivered >= limit {
            (
                format!(
                    "{} FRI answers in a row did not reach the controller (the limit is \
                     {limit}): the link cannot carry command mode",
                    self.undelivered
                ),
                Phase::Braking,
            )
        } else if !quality.allows_commanding() {
            (
                format!(
                    "FRI link quality fell to {} in command mode (commanding needs BAD or \
                     better): leaving command mode (the controller reports {})",
                    quality.name(),
                    state.name()
                ),
                Phase::Braking,
            )
        } else if state != FriState::Command {
            (
                format!(
                    "the controller left command mode (state {}, quality {})",
                    state.name(),
                    quality.name()
                ),
                Phase::Monitor,
            )
        } else if !drives {
            (
                format!("the arm's drives went off (power {:#04x})", m.robot.power),
                Phase::Monitor,
            )
        } else if control != ControlMode::JointImpedance {
            (
                format!(
                    "the controller switched to {} control while commanded in JNT_IMP",
                    control.name()
                ),
                Phase::Braking,
            )
        } else if error != 0 {
            (
                format!("the controller reports robot error flags {error:#06x}"),
                Phase::Braking,
            )
        } else {
            return;
        };
        self.raise(reason, then);
    }

    /// Why the controller cannot be asked for command mode now, if it cannot.
    fn entry_refusal(m: &Measurement, min_safety_factor: f32) -> Option<String> {
        let mut why = Vec::new();
        if m.intf.state != FriState::Monitor {
            why.push(format!("state {} (MON needed)", m.intf.state.name()));
        }
        if m.intf.quality != Quality::Perfect {
            why.push(format!(
                "quality {} (PERFECT needed)",
                m.intf.quality.name()
            ));
        }
        if m.robot.control != ControlMode::JointImpedance {
            why.push(format!(
                "control {} (JNT_IMP needed)",
                m.robot.control.name()
            ));
        }
        if !m.robot.drives_on() {
            why.push(format!("drives off (power {:#04x})", m.robot.power));
        }
        let cycle = ARM_CYCLE.as_secs_f32();
        for (name, t) in [
            ("desiredMsrSampleTime", m.intf.desired_msr_sample_time),
            ("desiredCmdSampleTime", m.intf.desired_cmd_sample_time),
        ] {
            if (t - cycle).abs() > 1e-5 {
                why.push(format!("{name} {t} s (this remote runs at {cycle} s)"));
            }
        }
        if m.intf.safety_limits < min_safety_factor {
            why.push(format!(
                "safetyLimits {:.3} (below {min_safety_factor}, the share of the limits the \
                 motion controller plans with: raise the override, or lower the motion \
                 controller's `safety_factor` and `min_safety_factor` together)",
                m.intf.safety_limits
            ));
        }
        (!why.is_empty()).then(|| why.join(", "))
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
        // A controller out of command mode, or with its drives off, holds the arm itself: the
        // remote mirrors (hardware.md), whatever it was doing.
        if (!in_command || !m.robot.drives_on())
            && matches!(self.phase, Phase::Braking | Phase::Leaving)
        {
            self.phase = Phase::Monitor;
        }
        match self.phase {
            Phase::Monitor => {
                let request = if in_command && !self.want_command {
                    ModeRequest::Leave
                } else if self.want_command
                    && Self::entry_refusal(m, self.config.min_safety_factor).is_none()
                {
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
                if self.phase == Phase::Braking {
                    self.braking_for = self.braking_for.saturating_add(1);
                    // At rest, or braking for longer than any stop takes (answers that never
                    // arrive freeze the reference's velocity): leave command mode.
                    if !b.shaped || self.braking_for > BRAKE_CYCLES_MAX {
                        self.phase = Phase::Leaving;
                    }
                }
                self.sent_v = b.v;
                self.send(&b.q, ModeRequest::None);
            }
            Phase::Leaving => {
                let q = self.reference.q;
                self.sent_v = JointVector::zeros();
                self.send(&q, ModeRequest::Leave);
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
                let reason = if self.want_command {
                    format!(
                        "the controller did not enter command mode within {} ms of its cycles: \
                         {}",
                        self.config.handshake_timeout.as_millis(),
                        Self::entry_refusal(m, self.config.min_safety_factor).unwrap_or_else(
                            || {
                                "asked, but the KRL program did not switch (does it follow the \
                             `krl:` convention?)"
                                    .into()
                            }
                        )
                    )
                } else {
                    format!(
                        "the controller did not leave command mode within {} ms of its cycles \
                         (state {}, quality {})",
                        self.config.handshake_timeout.as_millis(),
                        m.intf.state.name(),
                        m.intf.quality.name()
                    )
                };
                self.want_command = false;
                return Err(DriverError::Faulted {
                    device: DEVICE,
                    reason,
                });
            }
            if !self.answered {
                self.answer_fallback();
            }
            let arrival = self.receive(false)?;
            cycles += 1 + u64::from(arrival.lost);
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
        let arrival = self.receive(false)?;
        self.supervise(arrival);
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
        if self.answered {
            // Not commanding: `read` answered already, and reported any fault once.
            return Ok(());
        }
        let factor = f64::from(self.latest.intf.safety_limits);
        let checked = command
            .validate(DEVICE)
            .and_then(|()| self.guard.check(&command.q, &self.reference, factor));
        match checked {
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
            // Bounded: the brake ends at rest or after BRAKE_CYCLES_MAX, and the handshake's
            // budget ends the rest.
            if self.phase == Phase::Leaving || self.phase == Phase::Monitor {
                return self.run_handshake();
            }
        }
    }
}

impl Drop for FriArm {
    /// A remote dropped in command mode (a loop that never started, a failed build) still
    /// brakes the arm and leaves command mode: a remote that just fell silent would leave the
    /// controller to stop the arm with an error.
    fn drop(&mut self) {
        if (self.phase != Phase::Monitor || self.latest.intf.state == FriState::Command)
            && let Err(e) = Arm::stop(self)
        {
            tracing::warn!("FRI remote dropped: {e}");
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
