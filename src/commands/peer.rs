//! `rosie peer ...`: the robot's side of each hardware protocol, with the simulator behind it,
//! so the real backends can be run and checked on a machine with no robot.
//!
//! Each peer runs one simulation of the bare table (or `--scene`) in real time and speaks the
//! device's real protocol on loopback (or any address): `rosie run --robot robot.yaml` and
//! `rosie check-hardware robot.yaml` then talk to it exactly as to the robot. SIGINT or SIGTERM
//! ends a peer cleanly.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use rosie_fri::ControllerPeer;
use rosie_fri::peer::{PeerConfig, PeerFaults, PeerPacing};
use rosie_sim::{Scene, Simulation};

use super::Result;
use crate::output::{errln, outln};
use crate::stop_flag::StopFlag;
use crate::wall_steps::step_in_real_time;

/// The peers.
#[derive(clap::Subcommand, Debug)]
pub enum PeerCommand {
    /// The KUKA controller's side of FRI 1.x at 500 Hz, the simulated LWR-4 behind it.
    Fri(FriPeerArgs),
    /// The hand controller's side of the hand link (UDP), the simulated DLR-HIT hand behind it.
    Hand(HandPeerArgs),
    /// Two PowerCube modules on a pseudo-terminal, the simulated PW-070 head behind them.
    PanTilt(PanTiltPeerArgs),
}

/// `rosie peer hand`.
#[derive(clap::Args, Debug)]
pub struct HandPeerArgs {
    /// The controller's address (robot.yaml's `hand.controller`).
    #[arg(long, default_value = "127.0.0.1:50020")]
    pub bind: SocketAddr,
    /// Readings per second.
    #[arg(long, default_value_t = 500.0)]
    pub rate: f64,
    /// Fraction of datagrams dropped, each way.
    #[arg(long, default_value_t = 0.0)]
    pub loss: f64,
    /// The simulation behind it.
    #[command(flatten)]
    pub world: PeerWorld,
}

/// `rosie peer pan-tilt`.
#[derive(clap::Args, Debug)]
pub struct PanTiltPeerArgs {
    /// Also make this path a symlink to the pseudo-terminal (robot.yaml's `pan_tilt.port`).
    #[arg(long)]
    pub link: Option<PathBuf>,
    /// The simulation behind it.
    #[command(flatten)]
    pub world: PeerWorld,
}

/// What every peer's simulation is.
#[derive(clap::Args, Debug)]
pub struct PeerWorld {
    /// The scene behind the peer (default: the bare table).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Seed of the simulation and of the injected faults.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Stop after this many seconds (default: until SIGINT or SIGTERM).
    #[arg(long)]
    pub seconds: Option<f64>,
}

/// `rosie peer fri`.
#[derive(clap::Args, Debug)]
pub struct FriPeerArgs {
    /// Where the remote side listens (FRI's default remote port is 49938).
    #[arg(long, default_value = "127.0.0.1:49938")]
    pub remote: SocketAddr,
    /// The peer's own address.
    #[arg(long, default_value = "127.0.0.1:49937")]
    pub bind: SocketAddr,
    /// Probability that a datagram is lost, each way.
    #[arg(long, default_value_t = 0.0)]
    pub loss: f64,
    /// Probability that a measurement is sent late, by `--delay-ms`.
    #[arg(long, default_value_t = 0.0)]
    pub delay: f64,
    /// How late a delayed measurement is (ms).
    #[arg(long, default_value_t = 1.0)]
    pub delay_ms: f64,
    /// Probability that a measurement is sent after the next one.
    #[arg(long, default_value_t = 0.0)]
    pub reorder: f64,
    /// Wait for every answer (the robot's time stops while the remote is slow) instead of
    /// giving each cycle its 2 ms.
    #[arg(long)]
    pub lock_step: bool,
    /// The simulation behind it.
    #[command(flatten)]
    pub world: PeerWorld,
}

/// Runs a peer command.
pub fn run(cmd: PeerCommand) -> Result<ExitCode> {
    match cmd {
        PeerCommand::Fri(args) => fri(args),
        PeerCommand::Hand(args) => hand(args),
        PeerCommand::PanTilt(args) => pan_tilt(args),
    }
}

fn world(w: &PeerWorld) -> Result<Simulation> {
    let scene = match &w.scene {
        Some(path) => Scene::load(path)?,
        None => Scene::from_yaml("objects: []\n", "the bare table")?,
    };
    Ok(Simulation::new(&scene, w.seed))
}

/// The peer's faults from the command line, checked.
fn fri_faults(args: &FriPeerArgs) -> std::result::Result<PeerFaults, String> {
    if !(args.delay_ms.is_finite() && (0.0..=1000.0).contains(&args.delay_ms)) {
        return Err(format!("--delay-ms {} must be 0-1000", args.delay_ms));
    }
    let faults = PeerFaults {
        delay: args.delay,
        delay_by: Duration::from_secs_f64(args.delay_ms / 1e3),
        reorder: args.reorder,
        ..PeerFaults::loss(args.loss, args.world.seed)
    };
    faults.check()?;
    Ok(faults)
}

fn fri(args: FriPeerArgs) -> Result<ExitCode> {
    let faults = match fri_faults(&args) {
        Ok(f) => f,
        Err(e) => {
            errln!("error: {e}");
            return Ok(ExitCode::from(2));
        }
    };
    let Some(Stand { limit, stop, sim }) = stand(&args.world)? else {
        return Ok(ExitCode::from(2));
    };
    let config = PeerConfig {
        remote: args.remote,
        bind: args.bind,
        pacing: if args.lock_step {
            // Generous for a loaded machine, short enough that a remote which went away
            // (a `check-hardware` that ended) stalls the robot once, briefly.
            PeerPacing::LockStep(Duration::from_secs(1))
        } else {
            // A KRC gives the remote its cycle; the rest of the 2 ms is the physics step's.
            PeerPacing::RealTime(Duration::from_micros(1600))
        },
        faults,
        ..PeerConfig::lock_step(args.remote)
    };
    let peer = ControllerPeer::new(config)?;
    let control = peer.control();
    let _cycle = sim.run_arm_cycle(peer);
    errln!(
        "FRI peer on {} sending to {} at 500 Hz ({}); Ctrl-C to stop",
        args.bind,
        args.remote,
        if args.lock_step {
            "lock-step"
        } else {
            "real time"
        }
    );
    let started = Instant::now();
    let reporter = {
        let control = control.clone();
        let stop = stop.clone();
        std::thread::spawn(move || {
            let mut next = Duration::from_secs(1);
            while !stop.is_set() && limit.is_none_or(|l| started.elapsed() < l) {
                std::thread::sleep(Duration::from_millis(50));
                if started.elapsed() >= next {
                    next += Duration::from_secs(1);
                    let r = control.report();
                    errln!(
                        "{:>5.0} s  {} {}  answered {}  missed {}  entered {}  left {}",
                        started.elapsed().as_secs_f64(),
                        control.state().name(),
                        control.quality().name(),
                        r.answered,
                        r.missed,
                        r.entered,
                        r.left
                    );
                }
            }
        })
    };
    // Lock-step or not, the robot keeps wall time (a step every 2 ms); lock-step only lets
    // a slow answer hold the step back instead of counting it missed.
    let steps = step_in_real_time(&sim, stop.flag(), limit);
    let _ = reporter.join();
    report(steps, serde_json::to_value(control.report())?)?;
    Ok(ExitCode::SUCCESS)
}

/// What every peer runs on: its time limit, the signal flag, its simulation.
struct Stand {
    limit: Option<Duration>,
    stop: StopFlag,
    sim: Simulation,
}

/// The peer's stand, or `None` after saying why the arguments are wrong.
fn stand(w: &PeerWorld) -> Result<Option<Stand>> {
    let limit = match seconds(w) {
        Ok(l) => l,
        Err(e) => {
            errln!("error: {e}");
            return Ok(None);
        }
    };
    let stop = StopFlag::install()?;
    Ok(Some(Stand {
        limit,
        stop,
        sim: world(w)?,
    }))
}

/// The peer's last word: the steps it ran and its counters, as JSON on stdout.
fn report(steps: crate::wall_steps::WallSteps, peer: serde_json::Value) -> Result<()> {
    outln!(
        "{}",
        serde_json::json!({
            "steps": steps.steps,
            "overruns": steps.overruns,
            "peer": peer,
        })
    )?;
    Ok(())
}

fn seconds(w: &PeerWorld) -> std::result::Result<Option<Duration>, String> {
    match w.seconds {
        None => Ok(None),
        Some(s) if s > 0.0 => Duration::try_from_secs_f64(s)
            .map(Some)
            .map_err(|e| format!("--seconds {s}: {e}")),
        Some(s) => Err(format!("--seconds {s} must be > 0")),
    }
}

fn hand(args: HandPeerArgs) -> Result<ExitCode> {
    let Some(Stand { limit, stop, sim }) = stand(&args.world)? else {
        return Ok(ExitCode::from(2));
    };
    let peer = rosie_hand_link::HandPeer::bind(
        std::sync::Arc::new(sim.hand()),
        rosie_hand_link::PeerConfig {
            drop_fraction: args.loss,
            seed: args.world.seed,
            ..rosie_hand_link::PeerConfig::new(args.bind)
        },
    )?;
    peer.start_publisher(args.rate)?;
    errln!(
        "hand peer on {} ({} readings/s once a remote has sent a command); Ctrl-C to stop",
        peer.local_addr()?,
        args.rate
    );
    let steps = step_in_real_time(&sim, stop.flag(), limit);
    peer.stop_publisher();
    report(steps, format!("{:?}", peer.stats()).into())?;
    Ok(ExitCode::SUCCESS)
}

fn pan_tilt(args: PanTiltPeerArgs) -> Result<ExitCode> {
    let Some(Stand { limit, stop, sim }) = stand(&args.world)? else {
        return Ok(ExitCode::from(2));
    };
    let peer = rosie_powercube::ModulePeer::spawn(
        std::sync::Arc::new(sim.pan_tilt()),
        rosie_powercube::PeerConfig {
            symlink: args.link.clone(),
            ..rosie_powercube::PeerConfig::default()
        },
    )?;
    errln!(
        "PowerCube modules on {}{}; Ctrl-C to stop",
        peer.slave_path().display(),
        args.link
            .as_ref()
            .map(|l| format!(" (and {})", l.display()))
            .unwrap_or_default()
    );
    let steps = step_in_real_time(&sim, stop.flag(), limit);
    report(steps, format!("{:?}", peer.stats()).into())?;
    Ok(ExitCode::SUCCESS)
}
