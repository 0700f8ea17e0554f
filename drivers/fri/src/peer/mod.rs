//! A simulated KUKA controller: the robot side of FRI, with any [`Arm`] behind it.
//!
//! The peer is an [`ArmCycle`]: whoever steps the arm behind it (the simulator's physics step,
//! which calls its arm cycle once per 2 ms with the world's arm) runs one controller cycle per
//! step. Each cycle it reads the arm, sends the measurement datagram a KRC would (every field
//! filled from the arm and its kinematic model), waits for the answer, and applies it as the
//! controller does:
//!
//! - monitor mode until the remote's KRL request to enter arrives while the quality is PERFECT,
//!   the control mode JNT_IMP and the drives on (the KRL program's `friStart`); a request to
//!   leave returns to monitor mode and the arm holds where it is;
//! - in command mode the answer's joint positions, stiffness and damping become the arm's
//!   command, but only at a quality of BAD or better; the arm's own controller checks (position,
//!   velocity, acceleration, missed cycles) stop it with a fault, after which the peer reports
//!   monitor mode with an error until the remote asks to enter again (the operator's
//!   acknowledge and `friStart`, in one); below BAD it leaves command mode by itself;
//! - the link is rated by [`quality`] from the recent answers.
//!
//! Two pacings ([`PeerPacing`]): **lock-step** waits for each answer (up to a generous
//! timeout), so the robot's time advances only as fast as the remote answers and a loaded
//! machine cannot make a test flaky; **real time** waits only until the cycle's deadline, as a
//! KRC does, for a stepper that keeps wall time (the jitter measurement, `rosie peer fri`).
//! Faults are injected per datagram ([`PeerFaults`]) or live ([`PeerControl`]).

mod faults;
mod quality;

use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use rosie_drivers::arm_loop::{ArmCycle, CycleFlow};
use rosie_drivers::{Arm, HandState, JointCommand, JointVector};

pub use faults::{PeerControl, PeerFaults, PeerReport};

use crate::command::Command;
use crate::handshake::{KrlRequests, ModeRequest};
use crate::header::{Header, seq_ahead};
use crate::measurement::Measurement;
use crate::modes::{FriState, Quality};
use quality::QualityWindow;
use std::sync::atomic::Ordering;

/// How long a lock-step peer waits for an answer before any remote has answered: one cycle.
pub(crate) const UNHEARD_WAIT: Duration = Duration::from_millis(2);

/// How the peer waits for answers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PeerPacing {
    /// Wait for each answer for up to this long (wall time) before counting it missed, from the
    /// remote's first answer on (until then, and again after a miss, one cycle).
    LockStep(Duration),
    /// Wait until this long after sending (wall time), the share of the cycle a KRC gives.
    RealTime(Duration),
}

/// The peer's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct PeerConfig {
    /// Where the remote listens (the measurements go there).
    pub remote: SocketAddr,
    /// The peer's own address (port 0 picks one).
    pub bind: SocketAddr,
    /// How it waits for answers.
    pub pacing: PeerPacing,
    /// Random faults.
    pub faults: PeerFaults,
    /// The KRL program's convention for mode requests.
    pub krl: KrlRequests,
    /// The `safetyLimits` factor it reports (the arm behind it checks its own).
    pub safety_limits: f32,
}

impl PeerConfig {
    /// Lock-step against a remote at `remote`, with a 10 s answer timeout: a missing answer in
    /// lock-step is a remote that stopped, not a slow machine.
    pub fn lock_step(remote: SocketAddr) -> Self {
        Self {
            remote,
            bind: SocketAddr::from(([127, 0, 0, 1], 0)),
            pacing: PeerPacing::LockStep(Duration::from_secs(10)),
            faults: PeerFaults::default(),
            krl: KrlRequests::default(),
            safety_limits: 1.0,
        }
    }
}

/// Why the peer could not start.
#[derive(Debug, thiserror::Error)]
pub enum PeerError {
    /// A setting is out of range.
    #[error("FRI peer settings: {0}")]
    Config(String),
    /// The socket could not be opened.
    #[error("FRI peer socket on {addr}: {source}")]
    Socket {
        /// The address.
        addr: SocketAddr,
        /// What the system said.
        source: std::io::Error,
    },
}

/// The simulated controller.
pub struct ControllerPeer {
    socket: UdpSocket,
    config: PeerConfig,
    control: PeerControl,
    rng: fastrand::Rng,
    seq: u16,
    refl: u16,
    state: FriState,
    base: [f32; 7],
    window: QualityWindow,
    misses: u32,
    held: Option<Box<[u8; crate::MEASUREMENT_SIZE]>>,
    latency: f64,
    jitter: f64,
    arm_faulted: bool,
    heard: bool,
    buf: Box<[u8; 2048]>,
}

impl ControllerPeer {
    /// Opens the peer's socket.
    pub fn new(config: PeerConfig) -> Result<Self, PeerError> {
        config.faults.check().map_err(PeerError::Config)?;
        config.krl.check().map_err(PeerError::Config)?;
        let socket = UdpSocket::bind(config.bind).map_err(|source| PeerError::Socket {
            addr: config.bind,
            source,
        })?;
        Ok(Self {
            socket,
            rng: fastrand::Rng::with_seed(config.faults.seed),
            control: PeerControl::new(),
            seq: 0,
            refl: 0,
            state: FriState::Monitor,
            base: [0.0; 7],
            window: QualityWindow::new(),
            misses: 0,
            held: None,
            latency: 0.0,
            jitter: 0.0,
            arm_faulted: false,
            heard: false,
            buf: Box::new([0; 2048]),
            config,
        })
    }

    /// The peer's own address.
    pub fn local_addr(&self) -> Option<SocketAddr> {
        self.socket.local_addr().ok()
    }

    /// A handle to inject faults and read counters while the peer runs.
    pub fn control(&self) -> PeerControl {
        self.control.clone()
    }

    fn quality(&self) -> Quality {
        self.control
            .forced()
            .unwrap_or_else(|| self.window.quality())
    }

    fn set_state(&mut self, state: FriState, arm: &mut dyn Arm) {
        let s = &self.control.0;
        match (self.state, state) {
            (FriState::Command, FriState::Command) | (FriState::Monitor, FriState::Monitor) => {}
            (_, FriState::Command) => {
                s.entered.fetch_add(1, Ordering::Relaxed);
            }
            (FriState::Command, _) => {
                s.left.fetch_add(1, Ordering::Relaxed);
                let _ = arm.stop();
            }
            _ => {}
        }
        self.state = state;
        s.state
            .store(i32::from(state.to_wire() as i16), Ordering::Relaxed);
    }

    fn measurement(
        &self,
        arm: &dyn Arm,
        state: &rosie_drivers::ArmState,
        quality: Quality,
    ) -> Measurement {
        let f = |v: &JointVector| -> [f32; 7] { std::array::from_fn(|j| v[j] as f32) };
        let model = arm.model();
        let mut m = Measurement::zeroed();
        m.header = Header {
            send_seq: self.seq,
            refl_seq: self.refl,
            ..Header::default()
        };
        m.intf.timestamp = state.stamp.as_secs_f32();
        m.intf.state = self.state;
        m.intf.quality = quality;
        m.intf.safety_limits = self.config.safety_limits;
        let miss = self.window.miss_rate() as f32;
        m.intf.answer_rate = 1.0 - miss;
        m.intf.miss_rate = miss;
        m.intf.miss_counter = self.misses;
        m.intf.latency = self.latency as f32;
        m.intf.jitter = self.jitter as f32;
        m.robot.error = u16::from(self.arm_faulted);
        m.msr_jnt_pos = f(&state.q);
        let commanded = f(&state.q_commanded);
        if self.state == FriState::Command {
            m.cmd_jnt_pos = self.base;
            m.cmd_jnt_pos_fri_offset = std::array::from_fn(|j| commanded[j] - self.base[j]);
        } else {
            m.cmd_jnt_pos = commanded;
        }
        let pose = model.forward(&state.q);
        let (r, t) = (pose.rotation.to_rotation_matrix(), pose.translation.vector);
        for row in 0..3 {
            for col in 0..3 {
                m.msr_cart_pos[4 * row + col] = r[(row, col)] as f32;
            }
            m.msr_cart_pos[4 * row + 3] = t[row] as f32;
        }
        m.cmd_cart_pos = m.msr_cart_pos;
        m.msr_jnt_trq = f(&state.torque_measured);
        m.est_ext_jnt_trq = f(&state.torque_external);
        // FRI's Jacobian rows are X Y Z RZ RY RX; the model's are x y z rx ry rz.
        let jac = model.jacobian(&state.q);
        for (fri_row, row) in [0usize, 1, 2, 5, 4, 3].into_iter().enumerate() {
            for col in 0..7 {
                m.jacobian[7 * fri_row + col] = jac[(row, col)] as f32;
            }
        }
        m
    }

    fn send(&mut self, bytes: &[u8]) {
        if self.socket.send_to(bytes, self.config.remote).is_ok() {
            self.control.0.sent.fetch_add(1, Ordering::Relaxed);
        }
    }

    /// The answer to measurement `seq`, if it comes in time.
    fn answer(&mut self, seq: u16, sent_at: Instant) -> Option<Command> {
        let wait = match self.config.pacing {
            // Lock-step begins with the remote's first answer: before it, nobody is there to
            // wait for, and a stepper must not stall (a real controller sends on regardless).
            PeerPacing::LockStep(d) if self.heard => d,
            PeerPacing::LockStep(_) => UNHEARD_WAIT,
            PeerPacing::RealTime(d) => d,
        };
        let deadline = sent_at + wait;
        loop {
            if self.control.0.released.load(Ordering::Relaxed) {
                return None;
            }
            let left = deadline.checked_duration_since(Instant::now())?;
            // In slices, so that a release is seen within 20 ms.
            let slice = left.min(Duration::from_millis(20));
            if slice.is_zero() || self.socket.set_read_timeout(Some(slice)).is_err() {
                return None;
            }
            let n = match self.socket.recv_from(&mut self.buf[..]) {
                Ok((n, _)) => n,
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) =>
                {
                    continue;
                }
                Err(_) => return None,
            };
            match Command::decode(&self.buf[..n]) {
                Ok(c) if c.header.refl_seq == seq => {
                    self.heard = true;
                    return Some(c);
                }
                // An answer to an earlier measurement, come late: the cycle it belonged to is
                // over.
                Ok(c) if seq_ahead(seq, c.header.refl_seq) > 0 => continue,
                Ok(_) | Err(_) => {
                    self.control.0.rejected.fetch_add(1, Ordering::Relaxed);
                }
            }
        }
    }

    fn apply(
        &mut self,
        answer: &Command,
        arm: &mut dyn Arm,
        state: &rosie_drivers::ArmState,
        quality: Quality,
    ) {
        self.refl = answer.header.send_seq;
        match self.config.krl.read(&answer.krl) {
            ModeRequest::Enter
                if self.state == FriState::Monitor && quality == Quality::Perfect =>
            {
                if self.arm_faulted {
                    let _ = arm.recover();
                    self.arm_faulted = false;
                }
                self.base = std::array::from_fn(|j| state.q_commanded[j] as f32);
                self.set_state(FriState::Command, arm);
                return;
            }
            ModeRequest::Leave if self.state == FriState::Command => {
                self.set_state(FriState::Monitor, arm);
                return;
            }
            _ => {}
        }
        if self.state != FriState::Command || !quality.allows_commanding() {
            return;
        }
        if !answer.flags.has(crate::CommandFlags::JNTPOS) {
            return;
        }
        let v = |a: &[f32; 7]| JointVector::from_fn(|j, _| f64::from(a[j]));
        let mut command = JointCommand::soft(v(&answer.jnt_pos));
        if answer.flags.has(crate::CommandFlags::JNTSTIFF) {
            command.stiffness = v(&answer.jnt_stiffness);
        }
        if answer.flags.has(crate::CommandFlags::JNTDAMP) {
            command.damping = v(&answer.jnt_damping);
        }
        if arm.write(&command).is_ok() {
            self.control.0.applied.fetch_add(1, Ordering::Relaxed);
        }
    }

    /// One controller cycle on `arm`.
    pub fn cycle(&mut self, arm: &mut dyn Arm) {
        let s = self.control.0.clone();
        s.cycles.fetch_add(1, Ordering::Relaxed);
        let state = match arm.read() {
            Ok(state) => state,
            Err(_) => return,
        };
        // The arm's own checks stopped it: the controller is out of command mode.
        if !state.commanding && !self.arm_faulted {
            self.arm_faulted = true;
            s.arm_faults.fetch_add(1, Ordering::Relaxed);
            self.set_state(FriState::Monitor, arm);
        }
        let quality = self.quality();
        s.quality
            .store(i32::from(quality.to_wire() as i16), Ordering::Relaxed);
        // Below BAD the controller does not take commands: it leaves command mode itself and
        // the arm holds (the remote sees MON and must ask again, at PERFECT).
        if self.state == FriState::Command && !quality.allows_commanding() {
            self.set_state(FriState::Monitor, arm);
        }
        if s.restart.swap(false, Ordering::Relaxed) {
            self.seq = 0;
            self.heard = false;
        }
        self.seq = self.seq.wrapping_add(1);
        let bytes = self.measurement(arm, &state, quality).encode();
        let mut faults = self.config.faults.clone();
        if let Some(p) = self.control.loss() {
            faults.measurement_loss = p;
            faults.answer_loss = p;
        }
        let lost = {
            let forced = s.lose_next.load(Ordering::Relaxed);
            if forced > 0 {
                s.lose_next.store(forced - 1, Ordering::Relaxed);
            }
            forced > 0
                || s.silent.load(Ordering::Relaxed)
                || self.rng.f64() < faults.measurement_loss
        };
        let mut answered = None;
        let mut timed_out = false;
        if !lost {
            if self.rng.f64() < faults.delay {
                std::thread::sleep(faults.delay_by);
            }
            let sent_at = Instant::now();
            if self.held.is_none() && self.rng.f64() < faults.reorder {
                self.held = Some(Box::new(bytes));
            } else {
                self.send(&bytes);
                if let Some(old) = self.held.take() {
                    self.send(&old[..]);
                }
                answered = self.answer(self.seq, sent_at);
                timed_out = answered.is_none();
                if answered.is_some() {
                    let delay = sent_at.elapsed().as_secs_f64();
                    self.jitter += 0.05 * ((delay - self.latency).abs() - self.jitter);
                    self.latency += 0.05 * (delay - self.latency);
                    if self.rng.f64() < faults.answer_loss || s.drop_answers.load(Ordering::Relaxed)
                    {
                        answered = None;
                    }
                }
            }
        }
        // A remote that let a lock-step answer time out has gone (or is not yet back): wait for
        // it again only once it answers.
        if timed_out {
            self.heard = false;
        }
        self.window.record(answered.is_some());
        match answered {
            Some(answer) => {
                s.answered.fetch_add(1, Ordering::Relaxed);
                self.apply(&answer, arm, &state, quality);
            }
            None => {
                s.missed.fetch_add(1, Ordering::Relaxed);
                self.misses = self.misses.saturating_add(1);
            }
        }
    }
}

impl ArmCycle for ControllerPeer {
    fn run_cycle(&mut self, arm: &mut dyn Arm, _hand: Option<&HandState>) -> CycleFlow {
        self.cycle(arm);
        CycleFlow::Continue
    }
}

impl std::fmt::Debug for ControllerPeer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ControllerPeer")
            .field("remote", &self.config.remote)
            .field("state", &self.state)
            .finish_non_exhaustive()
    }
}
