//! The decorators, including exact loop counts and time on the clock.

use crate::harness::*;
use Status::{Failure, Running, Skipped, Success};
use rosie_executive::*;
use rosie_time::*;
use std::sync::Arc;
use std::time::Duration;

fn tree(w: &World, root: &str) -> (Tree, VirtualClock) {
    let clock = VirtualClock::new();
    (w.tree(&main_tree(root), Arc::new(clock.clone())), clock)
}

/// Ticks until the root completes (at most `limit` ticks); the statuses of every tick.
fn until_done(t: &mut Tree, limit: usize) -> Vec<Status> {
    let mut out = Vec::new();
    for _ in 0..limit {
        let s = t.tick();
        out.push(s);
        if s != Running {
            break;
        }
    }
    out
}

#[test]
fn status_mapping_decorators() {
    for (dec, child, expected) in [
        ("Inverter", "AlwaysSuccess", Failure),
        ("Inverter", "AlwaysFailure", Success),
        ("ForceSuccess", "AlwaysFailure", Success),
        ("ForceFailure", "AlwaysSuccess", Failure),
        ("KeepRunningUntilFailure", "AlwaysSuccess", Running),
        ("KeepRunningUntilFailure", "AlwaysFailure", Failure),
    ] {
        let (mut t, _) = tree(&World::new(), &format!("{dec}:\n  child: {child}"));
        assert_eq!(t.tick(), expected, "{dec} {child}");
    }
    let (mut t, _) = tree(
        &World::new(),
        "Inverter:\n  child: { Count: { id: x, result: running } }",
    );
    assert_eq!(t.tick(), Running);
}

#[test]
fn retry_until_successful_counts_attempts_exactly() {
    let w = World::new();
    let (mut t, _) = tree(
        &w,
        "RetryUntilSuccessful:\n  num_attempts: 3\n  child: { Count: { id: try, result: failure } }",
    );
    assert_eq!(until_done(&mut t, 10), [Running, Running, Failure]);
    assert_eq!(w.log.count("tick try"), 3);
    // A second run counts from zero again.
    assert_eq!(until_done(&mut t, 10), [Running, Running, Failure]);
    assert_eq!(w.log.count("tick try"), 6);

    let w = World::new();
    let doubles = [Double::new(
        "**/attempt",
        &[Failure, Success],
        Duration::ZERO,
    )];
    let mut t = w
        .try_tree(
            &main_tree("RetryUntilSuccessful:\n  num_attempts: 5\n  child: { Count: { id: x, name: attempt } }"),
            Arc::new(VirtualClock::new()),
            &doubles,
        )
        .unwrap();
    let rec = record(&mut t);
    assert_eq!(until_done(&mut t, 10), [Running, Success]);
    let starts = transitions(&t, &rec)
        .iter()
        .filter(|e| {
            e.as_str() == "main/RetryUntilSuccessful/attempt idle->failure"
                || e.as_str() == "main/RetryUntilSuccessful/attempt idle->success"
        })
        .count();
    assert_eq!(starts, 2);
}

#[test]
fn repeat_runs_the_child_exactly_n_times_one_run_per_tick() {
    let w = World::new();
    let (mut t, _) = tree(
        &w,
        "Repeat:\n  num_cycles: 4\n  child: { Count: { id: r } }",
    );
    assert_eq!(until_done(&mut t, 10), [Running, Running, Running, Success]);
    assert!(t.wants_retick() || t.status() == Success);
    assert_eq!(w.log.count("tick r"), 4);
    let w = World::new();
    let (mut t, _) = tree(
        &w,
        "Repeat:\n  num_cycles: 4\n  child: { Count: { id: r, result: failure } }",
    );
    assert_eq!(until_done(&mut t, 10), [Failure]);
    let w = World::new();
    let (mut t, _) = tree(
        &w,
        "Repeat:\n  num_cycles: -1\n  child: { Count: { id: r } }",
    );
    assert_eq!(
        until_done(&mut t, 50).len(),
        50,
        "an endless repeat keeps running, one run per tick"
    );
    let (mut t, _) = tree(
        &World::new(),
        "Repeat:\n  num_cycles: 0\n  child: { Count: { id: r } }",
    );
    assert_eq!(t.tick(), Success);
}

#[test]
fn timeout_and_delay_and_sleep_follow_the_clock() {
    let w = World::new();
    let (mut t, clock) = tree(
        &w,
        "Timeout:\n  msec: 100\n  child: { Count: { id: c, result: running } }",
    );
    assert_eq!(t.tick(), Running);
    clock.advance(Duration::from_millis(99));
    assert_eq!(t.tick(), Running);
    clock.advance(Duration::from_millis(1));
    assert_eq!(t.tick(), Failure);
    assert_eq!(w.log.count("tick c"), 2);

    let w = World::new();
    let (mut t, clock) = tree(
        &w,
        "Delay:\n  delay_msec: 50\n  child: { Count: { id: c } }",
    );
    assert_eq!(t.tick(), Running);
    assert_eq!(
        clock.next_deadline(),
        Some(Duration::from_millis(50)),
        "the delay waits on the clock"
    );
    clock.advance(Duration::from_millis(50));
    assert_eq!(t.tick(), Success);
    assert_eq!(w.log.events(), ["tick c"]);

    let (mut t, clock) = tree(&World::new(), "Sleep: { msec: 20 }");
    assert_eq!(t.tick(), Running);
    clock.advance(Duration::from_millis(20));
    assert_eq!(t.tick(), Success);
}

#[test]
fn run_once_runs_once_then_skips_or_repeats() {
    let w = World::new();
    let (mut t, _) = tree(
        &w,
        "RunOnce:\n  child: { Count: { id: once, result: failure } }",
    );
    assert_eq!(t.tick(), Failure);
    assert_eq!(t.tick(), Skipped);
    assert_eq!(w.log.count("tick once"), 1);
    let (mut t, _) = tree(
        &World::new(),
        "RunOnce:\n  then_skip: false\n  child: AlwaysFailure",
    );
    assert_eq!(t.tick(), Failure);
    assert_eq!(t.tick(), Failure);
}

#[test]
fn precondition_checks_when_it_starts() {
    let w = World::new();
    let yaml = "trees:\n  main:\n    blackboard: { battery: 0.1 }\n    root:\n      Precondition:\n        if: \"battery > 0.2\"\n        else: skipped\n        child: { Count: { id: go } }\n";
    let mut t = w.tree(yaml, Arc::new(VirtualClock::new()));
    assert_eq!(t.tick(), Skipped);
    t.set("battery", 0.9).unwrap();
    assert_eq!(t.tick(), Success);
    assert_eq!(w.log.events(), ["tick go"]);
}

#[test]
fn leaves() {
    for (leaf, expected) in [("AlwaysSuccess", Success), ("AlwaysFailure", Failure)] {
        let (mut t, _) = tree(&World::new(), leaf);
        assert_eq!(t.tick(), expected);
    }
}
