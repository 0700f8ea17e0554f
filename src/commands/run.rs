//! `rosie run`: run a tree on tokio with the console observer; Ctrl-C halts it and waits for
//! every cleanup.

use super::{Result, registry};
use rosie_executive::{
    BuildOptions, ConsoleObserver, Recorded, Recorder, RunOptions, RunOutcome, Status, TokioClock,
    load, load_doubles, yaml,
};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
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
    let reg = registry();
    let doubles = match args.doubles.as_deref().map(load_doubles).transpose() {
        Ok(d) => d.unwrap_or_default(),
        Err(diags) => {
            eprintln!("{diags}");
            return Ok(ExitCode::FAILURE);
        }
    };
    let mut inputs = Vec::new();
    for i in &args.inputs {
        match parse_input(i) {
            Ok(kv) => inputs.push(kv),
            Err(e) => {
                eprintln!("error: {e}");
                return Ok(ExitCode::from(2));
            }
        }
    }
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?;
    runtime.block_on(async move {
        let clock = Arc::new(TokioClock::new());
        let mut opts = BuildOptions::new(clock);
        opts.tree = args.tree.as_deref();
        opts.doubles = &doubles;
        opts.inputs = inputs;
        let mut tree = match load(&reg, &args.file, opts) {
            Ok(t) => t,
            Err(diags) => {
                eprintln!("{diags}");
                return Ok(ExitCode::FAILURE);
            }
        };
        tree.observe(Box::new(ConsoleObserver));
        let recorder = Recorder::transitions_only(64);
        tree.observe(recorder.observer());
        let run_opts = RunOptions {
            max_tick_period: Duration::from_millis(args.max_tick_ms.max(1)),
            max_ticks: None,
        };
        let stop = async {
            if tokio::signal::ctrl_c().await.is_err() {
                std::future::pending::<()>().await;
            }
            tracing::warn!("interrupted: halting the tree and waiting for cleanup");
        };
        let outcome = rosie_executive::run(&mut tree, &run_opts, stop).await;
        if args.print_blackboard {
            println!(
                "{}",
                serde_json::to_string_pretty(&tree.blackboard().snapshot())?
            );
        }
        Ok(match outcome {
            RunOutcome::Finished(Status::Success) => {
                println!(
                    "{}: success after {} ticks",
                    tree.info().name(),
                    tree.ticks()
                );
                ExitCode::SUCCESS
            }
            RunOutcome::Finished(s) => {
                println!(
                    "{}: {s} after {} ticks; last transitions:",
                    tree.info().name(),
                    tree.ticks()
                );
                for e in recorder.events().iter().rev().take(12).rev() {
                    if let Recorded::Transition {
                        time,
                        node,
                        from,
                        to,
                    } = e
                    {
                        println!(
                            "  {:>9.3}s  {}  {from} -> {to}",
                            time.as_secs_f64(),
                            tree.info().node(*node).path()
                        );
                    }
                }
                ExitCode::FAILURE
            }
            RunOutcome::Stopped | RunOutcome::TickLimit => {
                println!("{}: halted", tree.info().name());
                ExitCode::from(130)
            }
        })
    })
}
