//! Trials in parallel: one worker thread per core, each trial on its own simulator and its own
//! single-threaded runtime (so a trial is the same run whichever worker takes it), every trial
//! built from the one tree file read at the start (an edit during a run changes nothing), a
//! progress bar on stderr, and the records in the protocol's order.

use rosie_executive::yaml::Document;
use std::io::{IsTerminal, Write};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use super::trial::{TrialRecord, TrialSpec, run_trial};

/// Runs every trial of `specs` on `workers` threads; the records in `specs`' order.
pub fn run_all(tree: &Document, specs: &[TrialSpec], workers: usize) -> Vec<TrialRecord> {
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let succeeded = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<TrialRecord>>> = Mutex::new(vec![None; specs.len()]);
    let bar = std::io::stderr().is_terminal();
    let started = std::time::Instant::now();
    std::thread::scope(|scope| {
        for _ in 0..workers.clamp(1, specs.len().max(1)) {
            scope.spawn(|| {
                // The skills log every step; thousands of trials' lines would bury the table:
                // they go only into each trial's mission log.
                let _quiet = tracing::subscriber::set_default(crate::mission_log::trial_lines());
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(spec) = specs.get(k) else { break };
                    let record = run_trial(tree, spec);
                    if record.success {
                        succeeded.fetch_add(1, Ordering::Relaxed);
                    }
                    results.lock().unwrap_or_else(|e| e.into_inner())[k] = Some(record);
                    let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                    progress(
                        bar,
                        n,
                        specs.len(),
                        succeeded.load(Ordering::Relaxed),
                        started,
                    );
                }
            });
        }
    });
    if bar {
        let _ = writeln!(std::io::stderr());
    }
    results
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
        .into_iter()
        .flatten()
        .collect()
}

/// `[=======>     ] 23/59  19 held  41 s`
fn progress(bar: bool, done: usize, total: usize, ok: usize, started: std::time::Instant) {
    let mut err = std::io::stderr().lock();
    if bar {
        const WIDTH: usize = 30;
        let filled = WIDTH * done / total.max(1);
        let _ = write!(
            err,
            "\r[{}{}] {done}/{total}  {ok} held  {:.0} s ",
            "=".repeat(filled),
            " ".repeat(WIDTH - filled),
            started.elapsed().as_secs_f64()
        );
    } else if done.is_multiple_of(10) || done == total {
        let _ = writeln!(err, "{done}/{total} trials, {ok} held");
    }
}
