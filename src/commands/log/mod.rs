//! `rosie log`: read a mission log from the terminal.
//!
//! `info` prints what a log holds (channels and their counts, the span, the run's settings, its
//! outcome and what the writer dropped); `timeline` the tree's decisions in time order; `tree
//! --at T` its statuses at one moment; `explain` why a run failed; `recover` rewrites a log cut
//! off by a killed process into a valid, indexed file.

mod explain;
mod render;
mod timeline;
mod tree_log;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, UNIX_EPOCH};

use super::Result;
use crate::output::{errln, outln};
use rosie_record::{RecordError, read_summary, recover};

/// `rosie log`'s subcommands.
#[derive(clap::Subcommand, Debug)]
pub enum LogCommand {
    /// What a mission log holds: channels, message counts, span, run settings, outcome, drops.
    Info {
        /// The MCAP file.
        file: PathBuf,
    },
    /// The tree's decisions in time order: transitions (failures marked), blackboard values where
    /// they changed, errors, touches.
    Timeline {
        /// The MCAP file.
        file: PathBuf,
        /// From this run-clock time (s).
        #[arg(long, default_value_t = 0.0)]
        from: f64,
        /// Up to this run-clock time (s).
        #[arg(long, default_value_t = f64::INFINITY)]
        to: f64,
        /// Include the log lines.
        #[arg(long)]
        lines: bool,
    },
    /// The tree with every node's status at a moment.
    Tree {
        /// The MCAP file.
        file: PathBuf,
        /// Run-clock time (s).
        #[arg(long)]
        at: f64,
    },
    /// Why the run failed: the chain from the root's failure to the leaf that caused it, its
    /// error, the values it read, what the fingers and the skills reported just before.
    Explain {
        /// The MCAP file.
        file: PathBuf,
    },
    /// The 3-D scene at a moment as a PNG: the camera's last frame, the table, the Gaussians,
    /// the grasp candidates and the chosen hand's points.
    Render {
        /// The MCAP file.
        file: PathBuf,
        /// Run-clock time (s).
        #[arg(long)]
        at: f64,
        /// The picture to write.
        out: PathBuf,
    },
    /// Rewrite a log cut off by a killed process into a valid, indexed file.
    Recover {
        /// The cut MCAP file.
        file: PathBuf,
        /// Where the rewritten file goes (default: beside it, `NAME.recovered.mcap`).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// Load the tree's part of a log, or say why not.
fn load(file: &Path) -> Option<tree_log::TreeLog> {
    match tree_log::TreeLog::load(file) {
        Ok(l) => Some(l),
        Err(e) => {
            errln!("error: {e}");
            None
        }
    }
}

pub fn run(cmd: LogCommand) -> Result<ExitCode> {
    match cmd {
        LogCommand::Info { file } => info(&file),
        LogCommand::Timeline {
            file,
            from,
            to,
            lines,
        } => Ok(match load(&file) {
            Some(log) => {
                outln!("{}", timeline::render(&log, from, to, lines).trim_end())?;
                ExitCode::SUCCESS
            }
            None => ExitCode::FAILURE,
        }),
        LogCommand::Tree { file, at } => Ok(match load(&file) {
            Some(log) => {
                outln!("{}", timeline::tree_at(&log, at).trim_end())?;
                ExitCode::SUCCESS
            }
            None => ExitCode::FAILURE,
        }),
        LogCommand::Render { file, at, out } => Ok(match render::render(&file, at, &out) {
            Ok(what) => {
                outln!("{}: {what}", out.display())?;
                ExitCode::SUCCESS
            }
            Err(e) => {
                errln!("error: {e}");
                ExitCode::FAILURE
            }
        }),
        LogCommand::Explain { file } => Ok(match load(&file) {
            Some(log) => {
                outln!("{}", explain::explain(&log).trim_end())?;
                ExitCode::SUCCESS
            }
            None => ExitCode::FAILURE,
        }),
        LogCommand::Recover { file, out } => {
            let out = out.unwrap_or_else(|| recovered_name(&file));
            match recover(&file, &out) {
                Ok(r) => {
                    outln!(
                        "{}: {} messages kept{}",
                        r.path.display(),
                        r.messages,
                        r.last_time
                            .map(|t| format!(", up to {}", wall(t)))
                            .unwrap_or_default()
                    )?;
                    match r.stopped {
                        Some(why) => outln!("the input stopped: {why}")?,
                        None => outln!("the input was complete")?,
                    }
                    Ok(ExitCode::SUCCESS)
                }
                Err(e) => {
                    errln!("error: {e}");
                    Ok(ExitCode::FAILURE)
                }
            }
        }
    }
}

fn recovered_name(file: &Path) -> PathBuf {
    let stem = file
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "log".into());
    file.with_file_name(format!("{stem}.recovered.mcap"))
}

/// A message time (ns since 1970) as an RFC 3339 time.
fn wall(ns: u64) -> String {
    humantime::format_rfc3339_millis(UNIX_EPOCH + Duration::from_nanos(ns)).to_string()
}

fn info(file: &Path) -> Result<ExitCode> {
    let s = match read_summary(file) {
        Ok(s) => s,
        Err(e @ RecordError::NoSummary { .. }) => {
            errln!("error: {e}");
            return Ok(ExitCode::FAILURE);
        }
        Err(e) => {
            errln!("error: {e}");
            return Ok(ExitCode::FAILURE);
        }
    };
    outln!("file: {} ({} bytes)", file.display(), s.bytes)?;
    if let Some((start, end)) = s.span {
        outln!(
            "span: {:.3} s, {} .. {}",
            (end.saturating_sub(start)) as f64 * 1e-9,
            wall(start),
            wall(end)
        )?;
    }
    if let Some(run) = s.metadata.get("rosie.run") {
        let line: Vec<String> = run.iter().map(|(k, v)| format!("{k}={v}")).collect();
        outln!("run: {}", line.join(" "))?;
    }
    match s.metadata.get("rosie.outcome") {
        Some(o) => {
            let line: Vec<String> = o.iter().map(|(k, v)| format!("{k}={v}")).collect();
            outln!("outcome: {}", line.join(" "))?;
        }
        None => outln!("outcome: not recorded (the run did not finish)")?,
    }
    if let Some(rec) = s.metadata.get("rosie.recording") {
        let dropped = rec.get("dropped").map(String::as_str).unwrap_or("?");
        outln!("dropped by the writer: {dropped}")?;
        for (k, v) in rec {
            if let Some(topic) = k.strip_prefix("dropped ")
                && v != "0"
            {
                outln!("  {topic}: {v}")?;
            }
        }
    }
    outln!("channels:")?;
    let width = s.channels.iter().map(|c| c.topic.len()).max().unwrap_or(0);
    for c in &s.channels {
        outln!(
            "  {:<width$}  {:>8}  {} ({})",
            c.topic,
            c.messages,
            c.schema,
            c.encoding
        )?;
    }
    if !s.attachments.is_empty() {
        outln!("attachments:")?;
        for (name, media, size) in &s.attachments {
            outln!("  {name}  {media}  {size} bytes")?;
        }
    }
    Ok(ExitCode::SUCCESS)
}
