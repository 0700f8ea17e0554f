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
    if args
        .world
        .seconds
        .is_some_and(|s| !(s.is_finite() && s > 0.0))
    {
        errln!("error: --seconds must be > 0");
        return Ok(ExitCode::from(2));
    }
    let stop = StopFlag::install()?;
    let sim = world(&args.world)?;
    let config = PeerConfig {
        remote: args.remote,
        bind: args.bind,
        pacing: if args.lock_step {
            PeerPacing::LockStep(Duration::from_secs(10))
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
    let limit = args.world.seconds.map(Duration::from_secs_f64);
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
    let steps = if args.lock_step {
        let mut steps = crate::wall_steps::WallSteps::default();
        while !stop.is_set() && limit.is_none_or(|l| started.elapsed() < l) {
            sim.step();
            steps.steps += 1;
        }
        steps
    } else {
        step_in_real_time(&sim, stop.flag(), limit)
    };
    let _ = reporter.join();
    let report = control.report();
    outln!(
        "{}",
        serde_json::json!({
            "steps": steps.steps,
            "overruns": steps.overruns,
            "peer": report,
        })
    )?;
    Ok(ExitCode::SUCCESS)
}
