//! Running a tree to completion on tokio: event-driven ticks, a maximum tick period, halts that
//! wait for cleanup, and a stop signal (Ctrl-C) that halts the tree and lets every cleanup finish.
//!
//! The stop is looked at on every path of the loop, the immediate re-tick of a loop between runs
//! included: a `Repeat { num_cycles: -1 }` over an instant child re-ticks forever without ever
//! waiting, and a stop seen only while waiting would never be seen. There it costs one poll of
//! the stop future per iteration.

use crate::status::Status;
use crate::tree::Tree;
use std::future::Future;
use std::pin::Pin;
use std::task::Poll;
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
///
/// `stop` is polled between any two ticks; once it completes the tree is halted, every cleanup
/// is awaited (each within its bound), and the run returns [`RunOutcome::Stopped`]. Any future
/// will do: a signal, a channel, a deadline.
pub async fn run<S: Future<Output = ()>>(
    tree: &mut Tree,
    opts: &RunOptions,
    stop: S,
) -> RunOutcome {
    tokio::pin!(stop);
    let clock = tree.clock().clone();
    let wake = tree.wake.clone();
    loop {
        // Before every tick, the first included: the re-tick path below never waits, so no
        // `select!` would see the stop there.
        if stopped(&mut stop).await {
            tree.halt_and_wait().await;
            return RunOutcome::Stopped;
        }
        if opts.max_ticks.is_some_and(|m| tree.ticks() >= m) {
            tree.halt_and_wait().await;
            return RunOutcome::TickLimit;
        }
        let tick_time = clock.now();
        let status = tree.tick();
        if tree.has_pending_halts() {
            // Cleanups are bounded, and run to their end: a cleanup cut short would leave an arm
            // moving. A stop that comes meanwhile is seen by the check before the next tick
            // (the caller's own handling of a second signal does not wait for this).
            tree.settle_halts().await;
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

/// Has `stop` completed? Polls it once, with the task's own context, so a stop that is not yet
/// done still wakes the runner when it is.
async fn stopped<S: Future<Output = ()>>(stop: &mut Pin<&mut S>) -> bool {
    std::future::poll_fn(|cx| Poll::Ready(stop.as_mut().poll(cx).is_ready())).await
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{BuildOptions, Double, Recorded, Recorder, Registry, build, yaml};
    use rosie_time::{Clock, TokioClock};
    use std::sync::Arc;

    /// A `Repeat` forever over an instant child, beside a double whose halt takes 500 ms; stopped
    /// by a channel that the loop alone never waits on. On tokio's paused clock, so the cleanup's
    /// 500 ms pass at once and exactly.
    async fn stop_an_endless_loop() -> Stopped {
        let text = "trees:\n  main:\n    root:\n      Parallel:\n        - Repeat: { num_cycles: -1, child: AlwaysSuccess }\n        - Sleep: { msec: 3600000, name: arm }\n";
        let (doc, problems) = yaml::load_str("loop.yaml", text);
        assert!(problems.is_empty(), "{problems}");
        let doubles = [
            Double::new("arm", &[Status::Running], Duration::from_millis(10))
                .halt_time(Duration::from_millis(500)),
        ];
        let clock = Arc::new(TokioClock::new());
        let mut opts = BuildOptions::new(clock.clone());
        opts.doubles = &doubles;
        let mut tree = build(&Registry::with_builtins(), &doc, opts).expect("builds");
        let recorder = Recorder::transitions_only(1 << 20);
        tree.observe(recorder.observer());
        let (tx, rx) = tokio::sync::oneshot::channel::<()>();
        let stop_time = Arc::new(std::sync::Mutex::new(Duration::ZERO));
        let stopper = {
            let (clock, stop_time) = (clock.clone(), stop_time.clone());
            tokio::spawn(async move {
                // Let the loop run a while first: it re-ticks without waiting all along.
                for _ in 0..200 {
                    tokio::task::yield_now().await;
                }
                *stop_time.lock().unwrap() = Clock::now(&*clock);
                let _ = tx.send(());
            })
        };
        let opts = RunOptions::default();
        let outcome = run(&mut tree, &opts, async {
            let _ = rx.await;
        })
        .await;
        stopper.await.unwrap();
        let id_of = |kind: &str| {
            let node = tree.info().nodes().iter().find(|n| n.kind == kind);
            node.expect("in the tree").id
        };
        Stopped {
            outcome,
            events: recorder.events(),
            instant: id_of("AlwaysSuccess"),
            arm: id_of("Sleep"),
            stopped_at: *stop_time.lock().unwrap(),
            end: Clock::now(&*clock),
        }
    }

    struct Stopped {
        outcome: RunOutcome,
        events: Vec<Recorded>,
        /// The loop's instant child and the double beside it.
        instant: crate::NodeId,
        arm: crate::NodeId,
        /// Clock times of the stop and of the run's end.
        stopped_at: Duration,
        end: Duration,
    }

    #[test]
    fn a_stop_ends_an_endless_loop_over_an_instant_child_and_waits_for_the_cleanup() {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let rt = tokio::runtime::Builder::new_current_thread()
                .enable_time()
                .start_paused(true)
                .build()
                .unwrap();
            let _ = tx.send(rt.block_on(stop_an_endless_loop()));
        });
        // Bounded: a runner that ignores the stop spins forever instead of failing.
        let r = rx
            .recv_timeout(Duration::from_secs(60))
            .expect("the run ends after the stop (it spun on instead)");
        assert_eq!(r.outcome, RunOutcome::Stopped);
        let iterations = r
            .events
            .iter()
            .filter(|e| {
                matches!(e, Recorded::Transition { node, to: Status::Success, .. }
                    if *node == r.instant)
            })
            .count();
        assert!(iterations > 10, "the loop ran ({iterations} iterations)");
        // The double's halt took its 500 ms on the tree's clock, and the run waited for it.
        let arm_stopped: Vec<Duration> = r
            .events
            .iter()
            .filter_map(|e| match e {
                Recorded::Transition {
                    time,
                    node,
                    from: Status::Running,
                    to: Status::Idle,
                } if *node == r.arm => Some(*time),
                _ => None,
            })
            .collect();
        let cleaned_up = r.stopped_at + Duration::from_millis(500);
        assert_eq!(arm_stopped, vec![cleaned_up], "{:?}", r.events);
        assert!(r.end >= cleaned_up);
    }
}
