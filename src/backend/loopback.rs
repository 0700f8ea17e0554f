//! `--backend loopback`: the simulator behind the real robot's protocols, on loopback.
//!
//! Every device the robot drives over a wire is reached over that wire: the arm through the
//! FRI backend against the simulated KUKA controller, the hand through the hand link against
//! its simulated controller, the head through the PowerCube backend on a pseudo-terminal
//! against two simulated modules. Only the camera, whose protocol belongs to the vendor's
//! library, is the simulator's directly. The skills get exactly the [`Robot`] `--robot` builds
//! ([`super::hardware::connect`]), so a mission that runs here has run the real drivers' code.
//!
//! Time: the simulation's virtual clock, stepped by the run's drive loop as for `--backend
//! sim`. The FRI peer runs in lock-step (it waits for each answer), so the arm loop thread and
//! the physics take turns and a loaded machine slows the run down instead of failing it; the
//! remote's silence limit is raised to 10 s accordingly (a step waits while perception runs in
//! the drive loop). The hand peer publishes one reading per step, before the arm's measurement.
//!
//! Faults can be scheduled on the robot's clock ([`ScheduledFault`]), to see how a tree copes
//! with a link that loses datagrams, a quality drop or a head that stops answering.

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use rosie_drivers::arm_loop::{ArmCycle, ArmLoop, CycleFlow};
use rosie_drivers::{Arm, DriverError, HandState};
use rosie_fri::peer::{PeerConfig, PeerControl, PeerFaults};
use rosie_fri::{ControllerPeer, FriConfig, FriState, Quality};
use rosie_hand_link::HandPeer;
use rosie_powercube::ModulePeer;
use rosie_sim::{Scene, Simulation};
use rosie_skills::Robot;

use super::SimCompute;
use super::hardware::{self, Hardware, HardwareError, RobotChannels, Sources};
use crate::robot_description::{HandDescription, PanTiltDescription, RobotDescription};

/// Something to do to a link at a moment of robot time.
#[derive(Debug, Clone, PartialEq)]
pub enum FaultEvent {
    /// Lose this many FRI measurements in a row.
    FriLose(u32),
    /// Report this FRI quality from now on (`None`: the measured one again).
    FriQuality(Option<Quality>),
    /// The PowerCube modules stop (`true`) or resume answering.
    PanTiltSilent(bool),
    /// The hand controller stops (`true`) or resumes sending and receiving.
    HandSilent(bool),
}

/// A fault and when it happens: robot time since the backends were all up (the mission's
/// start).
#[derive(Debug, Clone, PartialEq)]
pub struct ScheduledFault {
    /// When.
    pub at: Duration,
    /// What.
    pub event: FaultEvent,
}

impl std::str::FromStr for ScheduledFault {
    type Err = String;

    /// `fri-lose=20@2.5s`, `fri-quality=UNACCEPTABLE@3s`, `fri-quality=measured@4s`,
    /// `pan-tilt-silent@0s`, `pan-tilt-answers@1s`, `hand-silent@2s`, `hand-answers@3s`.
    fn from_str(text: &str) -> Result<Self, String> {
        let (what, at) = text
            .rsplit_once('@')
            .ok_or_else(|| format!("`{text}`: expected WHAT@TIME, such as fri-lose=20@2.5s"))?;
        let at = humantime::parse_duration(at.trim())
            .map_err(|e| format!("`{text}`: time `{at}`: {e}"))?;
        let (name, value) = match what.split_once('=') {
            Some((n, v)) => (n.trim(), Some(v.trim())),
            None => (what.trim(), None),
        };
        let event = match (name, value) {
            ("fri-lose", Some(n)) => FaultEvent::FriLose(
                n.parse()
                    .map_err(|_| format!("`{text}`: `{n}` is not a count of datagrams"))?,
            ),
            ("fri-quality", Some(q)) => FaultEvent::FriQuality(match q {
                "UNACCEPTABLE" => Some(Quality::Unacceptable),
                "BAD" => Some(Quality::Bad),
                "OK" => Some(Quality::Ok),
                "PERFECT" => Some(Quality::Perfect),
                "measured" => None,
                other => {
                    return Err(format!(
                        "`{text}`: quality `{other}`: one of UNACCEPTABLE, BAD, OK, PERFECT, measured"
                    ));
                }
            }),
            ("pan-tilt-silent", None) => FaultEvent::PanTiltSilent(true),
            ("pan-tilt-answers", None) => FaultEvent::PanTiltSilent(false),
            ("hand-silent", None) => FaultEvent::HandSilent(true),
            ("hand-answers", None) => FaultEvent::HandSilent(false),
            _ => {
                return Err(format!(
                    "`{text}`: unknown fault; one of fri-lose=N, fri-quality=Q, pan-tilt-silent, \
                     pan-tilt-answers, hand-silent, hand-answers, each @TIME"
                ));
            }
        };
        Ok(Self { at, event })
    }
}

/// The faults of a loopback run.
#[derive(Debug, Clone, Default)]
pub struct LoopbackFaults {
    /// Random FRI datagram faults (delay, reordering; loss from the start, which keeps command
    /// mode from ever being entered: entering needs a PERFECT link).
    pub fri: PeerFaults,
    /// FRI datagram loss each way from the mission's start, once command mode is up.
    pub fri_loss: Option<f64>,
    /// Faults at given moments.
    pub scheduled: Vec<ScheduledFault>,
}

/// The simulator's side of the link: each physics step publishes the hand's reading, fires
/// the faults that are due, then runs one FRI controller cycle.
struct PeerCycle {
    fri: ControllerPeer,
    hand: Arc<HandPeer>,
    head: Arc<ModulePeer>,
    schedule: Vec<ScheduledFault>,
    next: usize,
    /// Set once every backend is up: the schedule's zero.
    armed: Arc<std::sync::atomic::AtomicBool>,
    origin: Option<Duration>,
    loss: Option<f64>,
}

impl ArmCycle for PeerCycle {
    fn run_cycle(&mut self, arm: &mut dyn Arm, hand: Option<&HandState>) -> CycleFlow {
        let now = arm.read().map(|s| s.stamp).unwrap_or_default();
        if self.origin.is_none() && self.armed.load(std::sync::atomic::Ordering::Acquire) {
            self.origin = Some(now);
            if self.loss.is_some() {
                self.fri.control().set_loss(self.loss);
            }
        }
        let since = self.origin.map(|o| now.saturating_sub(o));
        while let Some(f) = self
            .schedule
            .get(self.next)
            .filter(|f| since.is_some_and(|t| f.at <= t))
        {
            tracing::warn!(at = ?f.at, event = ?f.event, "loopback: injecting a fault");
            let control = self.fri.control();
            match &f.event {
                FaultEvent::FriLose(n) => control.lose_next(*n),
                FaultEvent::FriQuality(q) => control.force_quality(*q),
                FaultEvent::PanTiltSilent(s) => self.head.set_silent(*s),
                FaultEvent::HandSilent(s) => self.hand.set_silent(*s),
            }
            self.next += 1;
        }
        let reading = hand.cloned().ok_or_else(|| DriverError::ConnectionLost {
            device: "hand",
            reason: "simulated fault".into(),
        });
        if let Err(e) = self.hand.publish_state(reading) {
            tracing::debug!("hand peer: {e}");
        }
        self.fri.cycle(arm);
        CycleFlow::Continue
    }
}

/// A simulation with the real backends in front of it.
pub struct Loopback {
    /// The world, stepped by the run's drive loop.
    pub sim: Simulation,
    /// The robot the skills see: the real backends' handles.
    pub robot: Arc<Robot>,
    arm_loop: Option<ArmLoop>,
    peer_loop: Option<ArmLoop>,
    fri: PeerControl,
    link: rosie_fri::LinkMonitor,
    _hand: Arc<HandPeer>,
    _head: Arc<ModulePeer>,
}

/// Why the loopback robot could not be built.
#[derive(Debug, thiserror::Error)]
pub enum LoopbackError {
    /// A peer could not start.
    #[error("loopback peer: {0}")]
    Peer(String),
    /// A backend did not come up against its peer.
    #[error(transparent)]
    Hardware(#[from] HardwareError),
}

fn peer_error(e: impl std::fmt::Display) -> LoopbackError {
    LoopbackError::Peer(e.to_string())
}

/// The loopback robot on the trial `seed` makes of `scene`.
pub fn loopback(
    scene: &Scene,
    seed: u64,
    log: Option<&rosie_record::Recorder>,
    faults: LoopbackFaults,
) -> Result<Loopback, LoopbackError> {
    let sim = Simulation::new(scene, seed);
    let model = sim.world().believed.clone();
    let local = SocketAddr::from(([127, 0, 0, 1], 0));
    let arm = FriConfig {
        bind: local,
        silence_timeout: Duration::from_secs(10),
        ..FriConfig::default()
    };
    let arm_socket = rosie_fri::FriArm::bind(&arm).map_err(peer_error)?;
    let remote = arm_socket.local_addr().map_err(peer_error)?;
    let mut scheduled = faults.scheduled;
    scheduled.sort_by_key(|f| f.at);
    let fri = ControllerPeer::new(PeerConfig {
        faults: faults.fri,
        ..PeerConfig::lock_step(remote)
    })
    .map_err(peer_error)?;
    let fri_control = fri.control();
    let controller = fri
        .local_addr()
        .ok_or_else(|| peer_error("no FRI peer address"))?;
    let hand = Arc::new(
        HandPeer::bind(
            Arc::new(sim.hand()),
            rosie_hand_link::PeerConfig::new(local),
        )
        .map_err(peer_error)?,
    );
    let head = Arc::new(
        ModulePeer::spawn(
            Arc::new(sim.pan_tilt()),
            rosie_powercube::PeerConfig::default(),
        )
        .map_err(peer_error)?,
    );
    let desc = RobotDescription {
        arm: Some(FriConfig {
            controller: Some(controller),
            ..arm
        }),
        // The wall-clock limits are wider than on the robot, for the same reason as FRI's
        // silence limit: the hand's readings come with the simulation's steps, which pause while
        // perception runs in the drive loop, and a module's answer waits for the world's lock
        // while a lock-step FRI cycle holds it.
        hand: Some(HandDescription {
            controller: hand.local_addr().map_err(peer_error)?,
            bind: Some(local),
            staleness: Some(Duration::from_secs(2)),
        }),
        pan_tilt: Some(PanTiltDescription {
            port: head.slave_path().to_path_buf(),
            pan_module: None,
            tilt_module: None,
            answer_timeout: Some(Duration::from_millis(500)),
        }),
        camera: None,
    };
    let armed = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let peer_loop = sim.run_arm_cycle(PeerCycle {
        fri,
        hand: hand.clone(),
        head: head.clone(),
        schedule: scheduled,
        next: 0,
        armed: armed.clone(),
        origin: None,
        loss: faults.fri_loss,
    });
    let channels = log.map(|rec| RobotChannels::new(rec, &model)).transpose()?;
    let sources = Sources {
        clock: Arc::new(sim.clock()),
        compute: Arc::new(SimCompute(sim.clone())),
        model,
        camera: Some(Arc::new(sim.camera())),
        arm_socket: Some(arm_socket),
        log: channels,
    };
    // The backends connect while the simulation plays the robot: the FRI handshake needs its
    // measurements, the hand link its first readings.
    let connected: Result<Hardware, HardwareError> =
        crate::wall_steps::step_until(&sim, move || hardware::connect(&desc, sources))
            .map_err(|_| peer_error("the backends' start panicked"))?;
    let hw = connected?;
    armed.store(true, std::sync::atomic::Ordering::Release);
    tracing::info!(
        "loopback: FRI in {} mode, hand link and PowerCube bus up",
        fri_control.state().name()
    );
    Ok(Loopback {
        sim,
        robot: hw.robot,
        arm_loop: Some(hw.arm_loop),
        peer_loop: Some(peer_loop),
        fri: fri_control,
        link: hw.link,
        _hand: hand,
        _head: head,
    })
}

impl Loopback {
    /// Stops the arm's loop (it brakes and leaves command mode over FRI, so the simulation
    /// steps meanwhile). Returns the hand and head peers, for the caller to keep until the last
    /// handle on the robot is gone: a backend that outlives its peer talks to a closed port.
    pub fn stop(mut self) -> Peers {
        self.stop_arm_loop();
        Peers {
            _hand: self._hand.clone(),
            _head: self._head.clone(),
        }
    }

    /// Stops the arm's loop while the simulation plays the controller and reports the link,
    /// then takes the peer's cycle out; a second call does nothing.
    fn stop_arm_loop(&mut self) {
        if let Some(arm_loop) = self.arm_loop.take() {
            self.stop_remote(arm_loop);
        }
        if let Some(p) = self.peer_loop.take() {
            let _ = p.stop();
        }
    }

    fn stop_remote(&self, arm_loop: ArmLoop) {
        let control = self.fri.clone();
        let stopped = crate::wall_steps::step_until(&self.sim, move || {
            let stats = arm_loop.stop();
            // Nothing answers from now on: the peer must not wait for it.
            control.release(true);
            stats
        });
        match stopped {
            Ok(Ok(stats)) => tracing::debug!(cycles = stats.cycles, "FRI loop stopped"),
            Ok(Err(e)) => tracing::warn!("FRI loop: {e}"),
            Err(_) => tracing::warn!("FRI loop: the stop panicked"),
        }
        if self.fri.state() == FriState::Command {
            tracing::warn!("FRI peer still in command mode after the remote stopped");
        }
        let (link, peer) = (self.link.report(), self.fri.report());
        tracing::info!(
            "FRI link over the run: {} measurements, {} lost (longest run {}), {} answers \
             lost, {} commands shaped, {} refused; the controller missed {} of {} cycles \
             and entered command mode {} time(s)",
            link.received,
            link.lost,
            link.longest_loss,
            link.answers_lost,
            link.shaped,
            link.rejected,
            peer.missed,
            peer.cycles,
            peer.entered
        );
    }
}

/// The hand and head peers of a stopped loopback robot, alive while this is.
pub struct Peers {
    _hand: Arc<HandPeer>,
    _head: Arc<ModulePeer>,
}

impl Drop for Loopback {
    fn drop(&mut self) {
        self.stop_arm_loop();
    }
}
