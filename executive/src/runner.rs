//! Running a tree to completion on tokio: event-driven ticks, a maximum tick period, halts that
//! wait for cleanup, and a stop signal (Ctrl-C) that halts the tree and lets every cleanup finish.

use crate::status::Status;
use crate::tree::Tree;
use std::future::Future;
use std::time::Duration;

/// How to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Longest time between two ticks while nothing wakes the tree (polled conditions and
    /// actions are re-ticked at least this often).
    pub max_tick_period: Duration,
    /// Stop (halting the tree) after this many ticks.
    pub max_ticks: Option<u64>,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            max_tick_period: Duration::from_millis(100),
            max_ticks: None,
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunOutcome {
    /// The root finished with this status.
    Finished(Status),
    /// The stop signal came; the tree was halted and every cleanup finished (or timed out).
    Stopped,
    /// `max_ticks` was reached; the tree was halted.
    TickLimit,
}

/// Ticks `tree` until its root finishes or `stop` completes.
///
/// A tick happens when a future the tree polls is ready (an action finished, a timer expired),
/// when a loop asked for the next tick, or `max_tick_period` after the previous tick, whichever
/// comes first. After a tick that halted an action whose cleanup continues, the runner awaits
/// that cleanup before the next tick.
pub async fn run<S: Future<Output = ()>>(
    tree: &mut Tree,
    opts: &RunOptions,
    stop: S,
) -> RunOutcome {
    tokio::pin!(stop);
    let clock = tree.clock().clone();
    let wake = tree.wake.clone();
    loop {
        if opts.max_ticks.is_some_and(|m| tree.ticks() >= m) {
            tree.halt_and_wait().await;
            return RunOutcome::TickLimit;
        }
        let tick_time = clock.now();
        let status = tree.tick();
        if tree.has_pending_halts() {
            // Cleanups are bounded; a stop that comes meanwhile is seen right after.
            tree.settle_halts().await;
            if stopped(&mut stop).await {
                tree.halt_and_wait().await;
                return RunOutcome::Stopped;
            }
            continue;
        }
        if status != Status::Running {
            return RunOutcome::Finished(status);
        }
        if tree.wants_retick() || tree.is_woken() {
            tokio::task::yield_now().await;
            continue;
        }
        let next = clock.sleep_until(tick_time + opts.max_tick_period);
        tokio::select! {
            biased;
            _ = &mut stop => {
                tree.halt_and_wait().await;
                return RunOutcome::Stopped;
            }
            _ = wake.notify.notified() => {}
            _ = next => {}
        }
    }
}

/// Has `stop` completed? (Polls it once.)
async fn stopped<S: Future<Output = ()>>(stop: &mut std::pin::Pin<&mut S>) -> bool {
    tokio::select! {
        biased;
        _ = stop.as_mut() => true,
        _ = std::future::ready(()) => false,
    }
}
