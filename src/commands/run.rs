//! `rosie run`: run a tree on tokio with the console observer; SIGINT (Ctrl-C), SIGTERM and
//! SIGHUP halt it and wait for every cleanup, then exit 130, 143 or 129 (128 + the signal's
//! number, what a shell shows for a process the signal killed). A second signal during the
//! cleanup exits at once, and so does a signal that comes before the tree runs (while the file
//! loads: nothing has moved yet).
//!
//! The handlers are installed before the tree is built: until a handler exists the signal's
//! default disposition applies, and it kills the process with no halt and no cleanup (an arm
//! left moving). `tokio::signal::ctrl_c()` installs its handler only when first polled, which a
//! tree that loops before its first wait never did.

use super::{Result, registry};
use crate::backend::{Backend, simulated};
use crate::mission_log::{MissionLog, RunSettings};
use crate::output::{errln, outln};
use crate::stop_flag::{StopSignal, StopSignals};
use rosie_executive::{
    BuildOptions, ConsoleObserver, Recorded, Recorder, RunOptions, RunOutcome, Status, load,
    load_doubles, yaml,
};
use rosie_sim::Scene;
use rosie_time::{Clock, TokioClock};
use std::cell::Cell;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// `rosie run`'s arguments.
#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// Tree file.
    pub file: PathBuf,
    /// Which tree (default: the file's main tree).
    #[arg(long)]
    pub tree: Option<String>,
    /// Replace nodes by scripted doubles (YAML file).
    #[arg(long)]
    pub doubles: Option<PathBuf>,
    /// Set a key of the main tree: `--set drop_pose=[0.5,-0.3,0.9]` (value in YAML).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub inputs: Vec<String>,
    /// Longest time between ticks, in milliseconds.
    #[arg(long, default_value_t = 100)]
    pub max_tick_ms: u64,
    /// Print the final blackboard as JSON.
    #[arg(long)]
    pub print_blackboard: bool,
    /// The robot the skills drive: `sim` (the built-in simulator) or `none` (built-in nodes and
    /// doubles only).
    #[arg(long, value_enum, default_value_t = Backend::Sim)]
    pub backend: Backend,
    /// Scene of the simulated robot (YAML; default: the bare table).
    #[arg(long, value_name = "FILE")]
    pub scene: Option<PathBuf>,
    /// Seed of the simulator's trial (the scene's variation) and noise (default 1).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Drive the real robot described in this file (robot.yaml: arm, hand, pan_tilt, camera)
    /// instead of a `--backend`.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["scene", "seed"])]
    pub robot: Option<PathBuf>,
    /// `--backend loopback`: a fault at a moment of robot time, such as `fri-lose=20@2.5s`,
    /// `fri-quality=UNACCEPTABLE@3s`, `pan-tilt-silent@0s`, `hand-silent@2s` (repeatable).
    #[cfg(all(feature = "fri", feature = "hand-link", feature = "powercube"))]
    #[arg(long = "fault", value_name = "FAULT@TIME")]
    pub faults: Vec<crate::backend::loopback::ScheduledFault>,
    /// `--backend loopback`: probability that an FRI datagram is lost, each way, from the
    /// mission's start (command mode is entered before: entering needs a PERFECT link).
    #[cfg(all(feature = "fri", feature = "hand-link", feature = "powercube"))]
    #[arg(long, default_value_t = 0.0)]
    pub fri_loss: f64,
    /// The mission log.
    #[command(flatten)]
    pub logging: crate::mission_log::LogArgs,
    /// The live view.
    #[cfg(feature = "live")]
    #[command(flatten)]
    pub live: crate::mission_log::LiveArgs,
}

/// `key=value` with the value read as YAML (`3`, `pick`, `[0.5, 0, 1]`).
fn parse_input(text: &str) -> std::result::Result<(String, yaml::YamlValue), String> {
    let (key, value) = text
        .split_once('=')
        .ok_or_else(|| format!("`--set {text}`: expected KEY=VALUE"))?;
    let value = yaml::read_value("--set", value, &yaml::YamlLimits::default()).map_err(|d| {
        let problems: Vec<String> = d.iter().map(|d| d.to_string()).collect();
        format!("`--set {text}`: {}", problems.join("; "))
    })?;
    Ok((key.trim().to_string(), value))
}

pub fn run(args: RunArgs) -> Result<ExitCode> {
    // In the simulator the tree, the devices and the world's steps share one thread: one
    // deterministic schedule on the virtual clock (the same scene and seed give the same
    // transitions, step for step). On a real robot the tree runs beside tokio's workers.
    let on_hardware = args.robot.is_some();
    let runtime = match args.backend {
        _ if on_hardware => tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()?,
        Backend::Sim => tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()?,
        #[cfg(all(feature = "fri", feature = "hand-link", feature = "powercube"))]
        Backend::Loopback => tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()?,
        Backend::None => tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()?,
    };
    // First of all, before anything can run: see the module doc. A watcher on a worker thread
    // takes every signal: before the tree runs (while loading) one exits at once, since nothing
    // ran that needs cleaning up; once it runs, the first halts the tree and a second exits.
    let mut signals = {
        let _in_runtime = runtime.enter();
        StopSignals::install()?
    };
    let running = Arc::new(AtomicBool::new(false));
    let (first_tx, first_rx) = tokio::sync::oneshot::channel::<StopSignal>();
    {
        let running = running.clone();
        runtime.spawn(async move {
            let first = signals.next().await;
            if !running.load(Ordering::SeqCst) {
                let _ = writeln!(
                    std::io::stderr(),
                    "interrupted ({}) before the tree ran: exiting",
                    first.name()
                );
                std::process::exit(first.exit_code().into());
            }
            // Logged here, when it comes: the runner sees it before its next tick, which may
            // wait for a cleanup the tree itself started.
            tracing::warn!(
                "interrupted ({}): halting the tree and waiting for cleanup; again to exit at once",
                first.name()
            );
            let _ = first_tx.send(first);
            let again = signals.next().await;
            // Not `eprintln!`: it panics when stderr is closed, and the exit must happen.
            let _ = writeln!(
                std::io::stderr(),
                "interrupted again: exiting without waiting for cleanup"
            );
            std::process::exit(again.exit_code().into());
        });
    }
    let reg = registry();
    let doubles = match args.doubles.as_deref().map(load_doubles).transpose() {
        Ok(d) => d.unwrap_or_default(),
        Err(diags) => {
            errln!("{diags}");
            return Ok(ExitCode::FAILURE);
        }
    };
    let mut inputs = Vec::new();
    for i in &args.inputs {
        match parse_input(i) {
            Ok(kv) => inputs.push(kv),
            Err(e) => {
                errln!("error: {e}");
                return Ok(ExitCode::from(2));
            }
        }
    }
    let simulating = !on_hardware && args.backend.simulates();
    if !simulating {
        let sim_only = [
            ("--scene", args.scene.is_some()),
            ("--seed", args.seed.is_some()),
        ];
        if let Some((flag, _)) = sim_only.iter().find(|(_, given)| *given) {
            errln!("error: `{flag}` is for `--backend sim` or `loopback`");
            return Ok(ExitCode::from(2));
        }
    }
    #[cfg(all(feature = "fri", feature = "hand-link", feature = "powercube"))]
    if (args.backend != Backend::Loopback || on_hardware)
        && (!args.faults.is_empty() || args.fri_loss != 0.0)
    {
        errln!("error: `--fault` and `--fri-loss` are for `--backend loopback`");
        return Ok(ExitCode::from(2));
    }
    #[cfg(feature = "live")]
    let live = if args.live.live {
        if args.logging.no_log {
            errln!("error: `--live` serves the mission log's channels: drop `--no-log`");
            return Ok(ExitCode::from(2));
        }
        let Some((host, port)) = args
            .live
            .live_addr
            .rsplit_once(':')
            .and_then(|(h, p)| Some((h, p.parse::<u16>().ok()?)))
        else {
            errln!(
                "error: `--live-addr {}`: expected HOST:PORT",
                args.live.live_addr
            );
            return Ok(ExitCode::from(2));
        };
        match rosie_record::Live::start(host, port) {
            Ok(l) => {
                errln!(
                    "live: ws://{host}:{} (Foxglove: Open connection, Foxglove WebSocket)",
                    l.port()
                );
                Some(l)
            }
            Err(e) => {
                errln!("error: {e}");
                return Ok(ExitCode::FAILURE);
            }
        }
    } else {
        None
    };
    #[cfg(feature = "live")]
    let live = live.as_ref();
    let mut log = if let Some(dir) = args.logging.dir() {
        let settings = RunSettings {
            command: "run",
            tree_file: &args.file,
            scene_file: args.scene.as_deref(),
            backend: if on_hardware {
                "robot"
            } else {
                args.backend.name()
            },
            seed: simulating.then(|| args.seed.unwrap_or(1)),
        };
        #[allow(unused_mut)]
        let mut config = rosie_record::RecorderConfig::default();
        #[cfg(feature = "live")]
        {
            config.live = live.map(rosie_record::Live::sink);
        }
        match MissionLog::start_with(dir, None, &settings, config) {
            Ok(l) => Some(l),
            Err(e) => {
                errln!("error: mission log: {e} (`--no-log` runs without one)");
                return Ok(ExitCode::FAILURE);
            }
        }
    } else {
        None
    };
    let simulated = if let Some(path) = &args.robot {
        let desc = match crate::robot_description::RobotDescription::load(path) {
            Ok(d) => d,
            Err(e) => {
                errln!("error: {e}");
                return Ok(ExitCode::FAILURE);
            }
        };
        let built = {
            let _in_runtime = runtime.enter();
            robot_on_hardware(&desc, log.as_ref().map(MissionLog::recorder))
        };
        match built {
            Ok(r) => {
                // From here a signal must not end the process at once: the arm is in command
                // mode and its loop must brake it and leave (the signal halts the tree as soon
                // as it runs, or the build's drop stops the arm if the tree does not load).
                running.store(true, Ordering::SeqCst);
                Some(r)
            }
            Err(e) => {
                errln!("error: {e}");
                return Ok(ExitCode::FAILURE);
            }
        }
    } else if simulating {
        let scene = match &args.scene {
            Some(path) => Scene::load(path),
            None => Scene::from_yaml("objects: []\n", "the bare table"),
        };
        let scene = match scene {
            Ok(s) => s,
            Err(e) => {
                errln!("error: {e}");
                return Ok(ExitCode::FAILURE);
            }
        };
        let seed = args.seed.unwrap_or(1);
        let rec = log.as_ref().map(MissionLog::recorder);
        match args.backend {
            #[cfg(all(feature = "fri", feature = "hand-link", feature = "powercube"))]
            Backend::Loopback => {
                if !(0.0..=1.0).contains(&args.fri_loss) {
                    errln!(
                        "error: --fri-loss {} is not a probability in [0, 1]",
                        args.fri_loss
                    );
                    return Ok(ExitCode::from(2));
                }
                let faults = crate::backend::loopback::LoopbackFaults {
                    fri: rosie_fri::peer::PeerFaults {
                        seed,
                        ..Default::default()
                    },
                    fri_loss: (args.fri_loss > 0.0).then_some(args.fri_loss),
                    scheduled: args.faults.clone(),
                };
                match crate::backend::loopback::loopback(&scene, seed, rec, faults) {
                    Ok(l) => Some(RunRobot::Loopback(l)),
                    Err(e) => {
                        errln!("error: {e}");
                        return Ok(ExitCode::FAILURE);
                    }
                }
            }
            _ => Some(RunRobot::Sim(simulated(&scene, seed, rec)?)),
        }
    } else {
        None
    };
    runtime.block_on(async move {
        // One clock for the run: the simulator's virtual one, or real time.
        let clock: Arc<dyn Clock> = match &simulated {
            Some(s) => s.robot().clock.clone(),
            None => Arc::new(TokioClock::new()),
        };
        crate::log_time::set_run_clock(clock.clone());
        if let Some(log) = &mut log {
            log.take_lines(clock.clone())?;
        }
        let mut opts = BuildOptions::new(clock);
        opts.tree = args.tree.as_deref();
        opts.doubles = &doubles;
        opts.inputs = inputs;
        if let Some(s) = &simulated {
            opts.resource(s.robot().clone());
        }
        let simulated_robot = simulated.as_ref().is_some_and(|s| s.simulation().is_some());
        let mut tree = match load(&reg, &args.file, opts) {
            Ok(t) => t,
            Err(diags) => {
                errln!("{diags}");
                return Ok(ExitCode::FAILURE);
            }
        };
        tree.observe(Box::new(ConsoleObserver));
        if let Some(log) = &log {
            tree.observe(Box::new(log.tree_observer()?));
        }
        let account = crate::account::Account::default();
        tree.observe(account.observer());
        let recorder = Recorder::transitions_only(64);
        tree.observe(recorder.observer());
        let run_opts = RunOptions {
            max_tick_period: Duration::from_millis(args.max_tick_ms.max(1)),
            max_ticks: None,
        };
        let received = Cell::new(None);
        let stop = {
            let received = &received;
            async move {
                let Ok(signal) = first_rx.await else {
                    return std::future::pending().await;
                };
                received.set(Some(signal));
            }
        };
        #[cfg(feature = "live")]
        let pace = live.map(|_| args.live.live_pace);
        #[cfg(not(feature = "live"))]
        let pace = None;
        #[cfg(feature = "live")]
        if let Some(l) = live
            && args.live.live_wait
        {
            errln!("live: waiting for a client to subscribe (at most a minute)");
            if !l.wait_for_subscriber(Duration::from_secs(60)) {
                errln!("live: no client came; running anyway");
            }
        }
        // The head and the frame tree, sampled into the log beside the tree (dropped with the
        // runtime when the run ends).
        if let Some(s) = &simulated
            && let Some(robot_log) = s.robot().log.clone()
        {
            tokio::spawn(robot_log.watch(s.robot().clone()));
        }
        running.store(true, Ordering::SeqCst);
        let run = rosie_executive::run(&mut tree, &run_opts, stop);
        let outcome = match simulated.as_ref().and_then(RunRobot::simulation) {
            // The world steps while the tree waits on its devices and timers.
            Some(sim) => sim
                .drive_paced(run, Duration::MAX, pace)
                .await
                .unwrap_or(RunOutcome::TickLimit),
            None => run.await,
        };
        // The arm brakes and holds where it is once its loop ends; what `finish` returns lives
        // until the tree (and its handles on the robot) is gone.
        let _peers = simulated.map(RunRobot::finish);
        if let Some(log) = log {
            let mut record = BTreeMap::new();
            let (status, code) = match &outcome {
                RunOutcome::Finished(s) => (s.to_string(), None),
                RunOutcome::Stopped | RunOutcome::TickLimit => (
                    "halted".to_string(),
                    received.get().map(|s| s.name().to_string()),
                ),
            };
            record.insert("status".to_string(), status);
            if let Some(signal) = code {
                record.insert("signal".to_string(), signal);
            }
            record.insert("ticks".to_string(), tree.ticks().to_string());
            match log.finish(record) {
                Ok(done) if done.dropped.is_empty() => {
                    errln!(
                        "mission log: {} ({} messages)",
                        done.path.display(),
                        done.messages
                    );
                }
                Ok(done) => {
                    let dropped: u64 = done.dropped.iter().map(|(_, n)| n).sum();
                    errln!(
                        "mission log: {} ({} messages, {dropped} dropped: the writer fell behind)",
                        done.path.display(),
                        done.messages
                    );
                }
                Err(e) => errln!("warning: mission log: {e}"),
            }
        }
        if args.print_blackboard {
            outln!(
                "{}",
                serde_json::to_string_pretty(&tree.blackboard().snapshot())?
            )?;
        }
        if simulated_robot {
            outln!("what happened:\n{}", account.render().trim_end())?;
        }
        let code = match outcome {
            RunOutcome::Finished(Status::Success) => {
                outln!(
                    "{}: success after {} ticks",
                    tree.info().name(),
                    tree.ticks()
                )?;
                ExitCode::SUCCESS
            }
            RunOutcome::Finished(s) => {
                outln!(
                    "{}: {s} after {} ticks; last transitions:",
                    tree.info().name(),
                    tree.ticks()
                )?;
                for e in recorder.events().iter().rev().take(12).rev() {
                    if let Recorded::Transition {
                        time,
                        node,
                        from,
                        to,
                    } = e
                    {
                        outln!(
                            "  {:>9.3}s  {}  {from} -> {to}",
                            time.as_secs_f64(),
                            tree.info().node(*node).path()
                        )?;
                    }
                }
                ExitCode::FAILURE
            }
            RunOutcome::Stopped | RunOutcome::TickLimit => {
                outln!("{}: halted", tree.info().name())?;
                ExitCode::from(received.get().map_or(130, StopSignal::exit_code))
            }
        };
        // The tree's handles on the robot first, then the peers its backends talked to.
        drop(tree);
        drop(_peers);
        Ok(code)
    })
}

/// The robot a run drives.
enum RunRobot {
    /// The simulator, devices and all.
    Sim(crate::backend::Simulated),
    /// The simulator behind the real backends on loopback.
    #[cfg(all(feature = "fri", feature = "hand-link", feature = "powercube"))]
    Loopback(crate::backend::loopback::Loopback),
    /// The real robot.
    Hardware(crate::backend::hardware::Hardware),
}

impl RunRobot {
    fn robot(&self) -> &Arc<rosie_skills::Robot> {
        match self {
            RunRobot::Sim(s) => &s.robot,
            #[cfg(all(feature = "fri", feature = "hand-link", feature = "powercube"))]
            RunRobot::Loopback(l) => &l.robot,
            RunRobot::Hardware(h) => &h.robot,
        }
    }

    /// The simulation whose drive loop runs the tree, if any.
    fn simulation(&self) -> Option<&rosie_sim::Simulation> {
        match self {
            RunRobot::Sim(s) => Some(&s.sim),
            #[cfg(all(feature = "fri", feature = "hand-link", feature = "powercube"))]
            RunRobot::Loopback(l) => Some(&l.sim),
            RunRobot::Hardware(_) => None,
        }
    }

    /// Stops the arm's loop; returns what must outlive the robot's handles (the loopback
    /// peers).
    fn finish(self) -> Option<Box<dyn std::any::Any>> {
        let stopped = match self {
            RunRobot::Sim(s) => s.arm_loop.stop(),
            #[cfg(all(feature = "fri", feature = "hand-link", feature = "powercube"))]
            RunRobot::Loopback(l) => return Some(Box::new(l.stop())),
            RunRobot::Hardware(h) => {
                let stopped = h.arm_loop.stop();
                #[cfg(feature = "fri")]
                tracing::info!(link = ?h.link.report(), "FRI link over the run");
                stopped
            }
        };
        match stopped {
            Ok(stats) => tracing::debug!(cycles = stats.cycles, "arm loop stopped"),
            Err(e) => tracing::warn!("arm loop: {e}"),
        }
        None
    }
}

/// The real robot of `desc`, on tokio's clock, perception on the blocking pool.
fn robot_on_hardware(
    desc: &crate::robot_description::RobotDescription,
    log: Option<&rosie_record::Recorder>,
) -> std::result::Result<RunRobot, crate::backend::hardware::HardwareError> {
    use crate::backend::hardware::{RobotChannels, Sources, connect};
    let model = rosie_drivers::frames::RobotModel::default();
    let channels = log.map(|rec| RobotChannels::new(rec, &model)).transpose()?;
    let sources = Sources {
        clock: Arc::new(TokioClock::new()),
        compute: Arc::new(rosie_skills::compute::BlockingCompute),
        model,
        camera: None,
        arm_socket: None,
        log: channels,
    };
    connect(desc, sources).map(RunRobot::Hardware)
}
