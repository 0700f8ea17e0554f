//! `rosie experiment`: the seed experiment on the simulated robot, trial by trial in parallel,
//! results as JSON Lines and the table in the paper's form beside the published column.
//!
//! Each trial is one run of the mission tree on its own simulation (`trial.rs`); its seed draws
//! the object's placement and yaw, the scene's variation (friction, mass, pose, calibration
//! error, finger-sensor offsets and drifts) and every noise stream. Success is judged by the
//! simulator's truth in the harness alone: the object lifted clear of the table and held for
//! 10 s without a break. `--shard K/N` runs every N-th trial from the K-th, so a batch scheduler's
//! array job runs the protocol in slices and `merge` joins them.

mod pool;
mod protocol;
mod table;
mod trial;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use crate::commands::Result;
use crate::output::{errln, outln};

pub use protocol::TABLE1;
use trial::{TrialKind, TrialRecord, TrialSpec};

/// `rosie experiment`'s subcommands.
#[derive(clap::Subcommand, Debug)]
pub enum ExperimentCommand {
    /// Table I: the 15 household objects, the published 59 trials (times `--repeats`).
    Table1(Table1Args),
    /// Clearing 20 seeded tables of 8-12 objects in clutter (`trees/clear_table.yaml`).
    Clutter(Table1Args),
    /// Carrying an object past two tall ones, 20 seeded trials (`trees/transport.yaml`).
    Transport(Table1Args),
    /// Join the JSON Lines of several shards and print the table.
    Merge {
        /// Results files (`--out` of each shard).
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
}

/// The arguments of each experiment.
#[derive(clap::Args, Debug)]
pub struct Table1Args {
    /// The mission tree each trial runs (it reads `attempts`, and `hold_s` for Table I; default:
    /// `trees/pick_and_place.yaml`, `clear_table.yaml`, `transport.yaml`).
    #[arg(long)]
    pub tree: Option<PathBuf>,
    /// Seed of the first trial; trial i runs with seed + i.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Run the whole protocol this many times, with fresh seeds.
    #[arg(long, default_value_t = 1)]
    pub repeats: u32,
    /// Attempts each mission may make, each from a fresh look (default: the tree's own).
    #[arg(long)]
    pub attempts: Option<u32>,
    /// Run only the trials i with i % N == K (`K/N`, 0-based).
    #[arg(long, value_parser = parse_shard)]
    pub shard: Option<(u64, u64)>,
    /// Where the JSON Lines go (default: `<experiment>.jsonl`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads (default: the available cores).
    #[arg(long)]
    pub workers: Option<usize>,
    /// The first pinch's grasp force (N; the tree's `force`, 10 by default): a weaker pinch
    /// drops more objects, to measure the lift check on drops.
    #[arg(long)]
    pub force: Option<f64>,
    /// Set a key of the mission tree for every trial (`--set relevance=printed`; YAML value).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub inputs: Vec<String>,
    /// Only these objects (comma-separated library names), for a quick look.
    #[arg(long, value_delimiter = ',')]
    pub objects: Vec<String>,
    /// The mission logs.
    #[command(flatten)]
    pub logging: crate::mission_log::LogArgs,
}

fn parse_shard(s: &str) -> std::result::Result<(u64, u64), String> {
    let (k, n) = s.split_once('/').ok_or("expected K/N, e.g. 0/4")?;
    let k: u64 = k
        .trim()
        .parse()
        .map_err(|_| format!("shard `{s}`: K is not a number"))?;
    let n: u64 = n
        .trim()
        .parse()
        .map_err(|_| format!("shard `{s}`: N is not a number"))?;
    if n == 0 || k >= n {
        return Err(format!("shard `{s}`: K must be below N, and N above 0"));
    }
    Ok((k, n))
}

/// Runs the subcommand.
pub fn run(cmd: ExperimentCommand) -> Result<ExitCode> {
    match cmd {
        ExperimentCommand::Table1(args) => experiment(Experiment::Table1, args),
        ExperimentCommand::Clutter(args) => experiment(Experiment::Clutter, args),
        ExperimentCommand::Transport(args) => experiment(Experiment::Transport, args),
        ExperimentCommand::Merge { files } => {
            let mut records = Vec::new();
            for f in &files {
                records.extend(read_records(f)?);
            }
            records.sort_by_key(|r| r.index);
            records.dedup_by_key(|r| r.index);
            outln!("{}", table::render(&records))?;
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// The three experiments.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Experiment {
    Table1,
    Clutter,
    Transport,
}

impl Experiment {
    fn name(self) -> &'static str {
        match self {
            Experiment::Table1 => "table1",
            Experiment::Clutter => "clutter",
            Experiment::Transport => "transport",
        }
    }

    fn tree(self) -> &'static str {
        match self {
            Experiment::Table1 => "trees/pick_and_place.yaml",
            Experiment::Clutter => "trees/clear_table.yaml",
            Experiment::Transport => "trees/transport.yaml",
        }
    }
}

/// Seeded scenes of the clutter and transport experiments (the 20).
const SCENES: u32 = 20;

/// Every trial of the protocol, in order: for Table I each object's published trials, for the
/// others 20 scenes; `repeats` times.
fn protocol(which: Experiment, args: &Table1Args) -> std::result::Result<Vec<TrialSpec>, String> {
    let mut inputs = Vec::new();
    for text in &args.inputs {
        let (key, value) = text
            .split_once('=')
            .ok_or_else(|| format!("`--set {text}`: expected KEY=VALUE"))?;
        let value = rosie_executive::yaml::read_value(
            "--set",
            value,
            &rosie_executive::yaml::YamlLimits::default(),
        )
        .map_err(|d| {
            let problems: Vec<String> = d.iter().map(|d| d.to_string()).collect();
            format!("`--set {text}`: {}", problems.join("; "))
        })?;
        inputs.push((key.trim().to_string(), value.to_json()));
    }
    for o in &args.objects {
        if !TABLE1.iter().any(|r| r.object == o) {
            return Err(format!(
                "`{o}` is not a Table-I object (see `rosie sim objects`)"
            ));
        }
    }
    let mut kinds = Vec::new();
    match which {
        Experiment::Table1 => {
            for row in TABLE1 {
                let keep = args.objects.is_empty() || args.objects.iter().any(|o| o == row.object);
                for _ in 0..row.trials {
                    kinds.push(keep.then_some(TrialKind::Table1(row.object)));
                }
            }
        }
        Experiment::Clutter => kinds.extend((0..SCENES).map(|_| Some(TrialKind::Clutter))),
        Experiment::Transport => kinds.extend((0..SCENES).map(|_| Some(TrialKind::Transport))),
    }
    let mut specs = Vec::new();
    let mut index = 0u64;
    for _ in 0..args.repeats {
        for kind in &kinds {
            if let Some(kind) = kind
                && args.shard.is_none_or(|(k, n)| index % n == k)
            {
                specs.push(TrialSpec {
                    index,
                    kind: *kind,
                    seed: args.seed.wrapping_add(index),
                    attempts: args.attempts,
                    force: args.force,
                    inputs: inputs.clone(),
                    log: None,
                });
            }
            index += 1;
        }
    }
    Ok(specs)
}

fn experiment(which: Experiment, args: Table1Args) -> Result<ExitCode> {
    if args.force.is_some_and(|f| !(f > 0.0 && f <= 30.0)) {
        errln!("error: --force: expected a grasp force in (0, 30] N");
        return Ok(ExitCode::from(2));
    }
    if args.repeats == 0 || args.repeats > 1000 {
        errln!("error: --repeats {}: expected 1-1000", args.repeats);
        return Ok(ExitCode::from(2));
    }
    let specs = match protocol(which, &args) {
        Ok(s) => s,
        Err(e) => {
            errln!("error: {e}");
            return Ok(ExitCode::from(2));
        }
    };
    let tree = args
        .tree
        .clone()
        .unwrap_or_else(|| PathBuf::from(which.tree()));
    let out_path = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{}.jsonl", which.name())));
    // Read once, checked whole before a core-hour is spent on it.
    let (doc, problems) = rosie_executive::yaml::load_file(&tree);
    let mut problems = problems;
    if problems.is_empty() {
        problems = rosie_executive::validate(&crate::commands::registry(), &doc, &[]);
    }
    if !problems.is_empty() {
        errln!("{problems}");
        return Ok(ExitCode::FAILURE);
    }
    let mut specs = specs;
    if let Some(base) = args.logging.dir() {
        let stamp = humantime::format_rfc3339_seconds(std::time::SystemTime::now())
            .to_string()
            .replace(':', "-");
        let dir = base.join(format!("{}-{stamp}", which.name()));
        for s in &mut specs {
            s.log = Some((dir.clone(), tree.clone()));
        }
        outln!("mission logs in {}", dir.display())?;
    }
    let workers = args
        .workers
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let started = std::time::Instant::now();
    let records = pool::run_all(&doc, &specs, workers);
    let wall = started.elapsed().as_secs_f64();
    let mut out = std::io::BufWriter::new(std::fs::File::create(&out_path)?);
    for r in &records {
        serde_json::to_writer(&mut out, r)?;
        out.write_all(b"\n")?;
    }
    out.flush()?;
    outln!("{}", table::render(&records))?;
    let cpu: f64 = records.iter().map(|r| r.cpu_s).sum();
    outln!(
        "{} trials in {wall:.1} s on {workers} worker(s); {:.2} CPU s per trial; results in {}",
        records.len(),
        cpu / records.len().max(1) as f64,
        out_path.display()
    )?;
    Ok(ExitCode::SUCCESS)
}

/// Largest results file `merge` reads (bytes): 1 GiB.
const MAX_RESULTS_BYTES: u64 = 1 << 30;

/// The records of a results file; a line that is not a record is an error naming its line.
fn read_records(path: &Path) -> Result<Vec<TrialRecord>> {
    // Sized before it is read: a trial's line is about 500 bytes, so a million trials fit.
    let meta = std::fs::metadata(path).map_err(|e| format!("{}: {e}", path.display()))?;
    if !meta.is_file() {
        return Err(format!("{}: not a regular file", path.display()).into());
    }
    let size = meta.len();
    if size > MAX_RESULTS_BYTES {
        return Err(format!(
            "{}: {size} bytes, more than the {MAX_RESULTS_BYTES} a results file may have",
            path.display()
        )
        .into());
    }
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let r: TrialRecord = serde_json::from_str(line)
            .map_err(|e| format!("{}:{}: not a trial record: {e}", path.display(), i + 1))?;
        out.push(r);
    }
    Ok(out)
}
