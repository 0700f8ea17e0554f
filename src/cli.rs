//! The command line.

use crate::commands::sim::SimCommand;
use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// Behaviour-tree task executive for a mobile manipulator.
#[derive(Parser, Debug)]
#[command(name = "rosie", version, about)]
pub struct Cli {
    /// More output: -v logs every status change and blackboard write, -vv everything.
    #[arg(short, long, action = clap::ArgAction::Count, global = true)]
    pub verbose: u8,
    #[command(subcommand)]
    pub command: Command,
}

/// Output format of `rosie show`.
#[derive(ValueEnum, Clone, Copy, Debug)]
pub enum ShowFormat {
    /// Indented text.
    Text,
    /// Graphviz dot (`rosie show t.yaml --format dot | dot -Tsvg > t.svg`).
    Dot,
    /// Mermaid flowchart.
    Mermaid,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Check tree files: every problem, as `file:line:column: ...`; exit code 1 if any.
    Validate {
        /// Tree files.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Test doubles to check against the trees.
        #[arg(long)]
        doubles: Option<PathBuf>,
    },
    /// Print a tree as indented text, Graphviz dot or mermaid.
    Show {
        /// Tree file.
        file: PathBuf,
        /// Which tree (default: the file's main tree).
        #[arg(long)]
        tree: Option<String>,
        /// Output format.
        #[arg(long, value_enum, default_value = "text")]
        format: ShowFormat,
    },
    /// Print the JSON Schema of tree files, for editors (yaml-language-server).
    Schema,
    /// Run a tree until its root finishes; SIGINT (Ctrl-C), SIGTERM or SIGHUP halts it and waits
    /// for every cleanup (exit 130, 143, 129).
    Run(crate::commands::run::RunArgs),
    /// Run perception and grasp planning again on a mission log's recorded frames and plans, with
    /// the current code, and say where the results differ from the recording.
    Replay(crate::commands::replay::ReplayArgs),
    /// Read a mission log (MCAP): what it holds, or rewrite one a killed process cut off.
    #[command(subcommand)]
    Log(crate::commands::log::LogCommand),
    /// Run perception on a point-cloud file (PCD or PLY): the table plane and the objects as
    /// Gaussians, printed as JSON.
    Perceive(crate::commands::perceive::PerceiveArgs),
    /// Look at the simulated world: camera frames, scene pictures, a scripted pinch.
    #[command(subcommand)]
    Sim(SimCommand),
    /// Run the seed experiment on the simulated robot: trials in parallel, JSON Lines, the
    /// table beside the published one.
    #[command(subcommand)]
    Experiment(crate::experiment::ExperimentCommand),
    /// Play a device's side of its real protocol (FRI, the hand link, the PowerCube bus) with
    /// the simulator behind it, for the real backends to talk to without a robot.
    #[command(subcommand)]
    Peer(crate::commands::peer::PeerCommand),
    /// Which of the devices a robot description names answer, and with what: the arm watched
    /// in monitor mode, the hand pinged, the head's modules read, one camera frame. Moves
    /// nothing; exit 1 if any device did not answer.
    CheckHardware(crate::commands::check_hardware::CheckHardwareArgs),
    /// Measure the arm's 500 Hz loop over FRI on loopback: the remote side with the motion
    /// controller against the simulated controller in real time; lateness percentiles and
    /// missed cycles.
    LoopJitter(crate::commands::loop_jitter::LoopJitterArgs),
}

/// `RUST_LOG` wins; otherwise the level follows `-v`.
pub fn init_logging(verbose: u8) {
    let default = match verbose {
        0 => "info",
        1 => "debug",
        _ => "trace",
    };
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(default));
    use tracing_subscriber::layer::SubscriberExt;
    use tracing_subscriber::util::SubscriberInitExt;
    let console = tracing_subscriber::fmt::layer()
        .with_target(false)
        .with_timer(crate::log_time::RunClockTime::new())
        .with_writer(std::io::stderr)
        // A closed stderr must not panic the logger (it reports its own write errors by
        // `eprint!`, which panics then).
        .log_internal_errors(false);
    let _ = tracing_subscriber::registry()
        .with(filter)
        .with(console)
        // The same lines into the running mission's log (`foxglove.Log` on `/log`).
        .with(crate::mission_log::log_layer())
        .try_init();
}
