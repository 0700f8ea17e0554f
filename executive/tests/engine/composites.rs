//! The control nodes, tick by tick, on a manual clock.

use crate::harness::*;
use rosie_executive::*;
use rosie_time::*;
use std::sync::Arc;

fn ticks(w: &World, root: &str, n: usize) -> (Vec<Status>, Vec<String>) {
    let mut tree = w.tree(&main_tree(root), Arc::new(VirtualClock::new()));
    let statuses = (0..n).map(|_| tree.tick()).collect();
    (statuses, w.log.events())
}

use Status::{Failure, Running, Skipped, Success};

#[test]
fn sequence_stops_at_the_first_failure_and_starts_over() {
    let w = World::new();
    let (s, log) = ticks(
        &w,
        "Sequence:\n  - Count: { id: a }\n  - Count: { id: b, result: failure }\n  - Count: { id: c }",
        2,
    );
    assert_eq!(s, [Failure, Failure]);
    assert_eq!(log, ["tick a", "tick b", "tick a", "tick b"]);
}

#[test]
fn sequence_resumes_a_running_child_without_reticking_earlier_ones() {
    let w = World::new();
    let (s, log) = ticks(
        &w,
        "Sequence:\n  - Count: { id: a }\n  - Count: { id: b, result: running }",
        3,
    );
    assert_eq!(s, [Running, Running, Running]);
    assert_eq!(log, ["tick a", "tick b", "tick b", "tick b"]);
}

#[test]
fn sequence_with_memory_retries_from_the_failed_child() {
    let w = World::new();
    let (s, log) = ticks(
        &w,
        "SequenceWithMemory:\n  - Count: { id: a }\n  - Count: { id: b, result: failure }",
        2,
    );
    assert_eq!(s, [Failure, Failure]);
    assert_eq!(log, ["tick a", "tick b", "tick b"]);
}

#[test]
fn fallback_stops_at_the_first_success() {
    let w = World::new();
    let (s, log) = ticks(
        &w,
        "Fallback:\n  - Count: { id: a, result: failure }\n  - Count: { id: b }\n  - Count: { id: c }",
        1,
    );
    assert_eq!(s, [Success]);
    assert_eq!(log, ["tick a", "tick b"]);
    let (s, _) = ticks(
        &World::new(),
        "Fallback:\n  - AlwaysFailure\n  - AlwaysFailure",
        1,
    );
    assert_eq!(s, [Failure]);
}

#[test]
fn reactive_sequence_rechecks_earlier_children_every_tick() {
    let w = World::new();
    let (s, log) = ticks(
        &w,
        "ReactiveSequence:\n  - Count: { id: check }\n  - Count: { id: act, result: running }",
        3,
    );
    assert_eq!(s, [Running; 3]);
    assert_eq!(
        log,
        [
            "tick check",
            "tick act",
            "tick check",
            "tick act",
            "tick check",
            "tick act"
        ]
    );
}

#[test]
fn reactive_fallback_halts_the_running_child_when_an_earlier_one_succeeds() {
    let w = World::with_gates(&["done"]);
    w.gate("done", false);
    let mut tree = w.tree(
        &main_tree(
            "ReactiveFallback:\n  - Gate: { id: done }\n  - Count: { id: act, result: running }",
        ),
        Arc::new(VirtualClock::new()),
    );
    assert_eq!(tree.tick(), Running);
    w.gate("done", true);
    assert_eq!(tree.tick(), Success);
    assert_eq!(
        tree.status_of(NodeId::clone(&tree.info().nodes()[2].id)),
        Status::Idle
    );
    assert_eq!(w.log.events(), ["tick act"]);
}

#[test]
fn parallel_thresholds() {
    let cases = [
        // (success_count, failure_count, children results, expected)
        ("-1", "1", ["success", "success", "success"], Success),
        ("-1", "1", ["success", "failure", "running"], Failure),
        ("2", "2", ["success", "failure", "success"], Success),
        ("2", "1", ["running", "success", "success"], Success),
        ("3", "3", ["failure", "success", "success"], Failure),
        ("1", "3", ["running", "running", "running"], Running),
    ];
    for (sc, fc, results, expected) in cases {
        let children: String = results
            .iter()
            .enumerate()
            .map(|(i, r)| format!("    - Count: {{ id: c{i}, result: {r} }}\n"))
            .collect();
        let root = format!(
            "Parallel:\n  success_count: {sc}\n  failure_count: {fc}\n  children:\n{children}"
        );
        let (s, _) = ticks(&World::new(), &root, 1);
        assert_eq!(s[0], expected, "{sc} {fc} {results:?}");
    }
}

#[test]
fn parallel_does_not_retick_finished_children() {
    let w = World::new();
    let (s, log) = ticks(
        &w,
        "Parallel:\n  - Count: { id: done }\n  - Count: { id: busy, result: running }",
        3,
    );
    assert_eq!(s, [Running; 3]);
    assert_eq!(log, ["tick done", "tick busy", "tick busy", "tick busy"]);
}

#[test]
fn parallel_rejects_a_threshold_it_can_never_reach() {
    let w = World::new();
    let p = w.problems(&main_tree(
        "Parallel:\n  success_count: 3\n  children: [AlwaysSuccess, AlwaysSuccess]",
    ));
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(
        p[0].contains("`success_count: 3` does not fit 2 children"),
        "{p:?}"
    );
}

#[test]
fn if_then_else_picks_a_branch_once() {
    let w = World::new();
    let (s, log) = ticks(
        &w,
        "IfThenElse:\n  - Count: { id: cond, result: failure }\n  - Count: { id: then }\n  - Count: { id: else }",
        1,
    );
    assert_eq!(s, [Success]);
    assert_eq!(log, ["tick cond", "tick else"]);
    let (s, _) = ticks(
        &World::new(),
        "IfThenElse:\n  - AlwaysFailure\n  - AlwaysSuccess",
        1,
    );
    assert_eq!(s, [Failure]);
    let w = World::new();
    let (s, log) = ticks(
        &w,
        "IfThenElse:\n  - Count: { id: cond }\n  - Count: { id: then, result: running }",
        3,
    );
    assert_eq!(s, [Running; 3]);
    assert_eq!(log, ["tick cond", "tick then", "tick then", "tick then"]);
}

#[test]
fn while_do_else_switches_branch_when_the_condition_changes() {
    let w = World::with_gates(&["c"]);
    let mut tree = w.tree(
        &main_tree(
            "WhileDoElse:\n  - Gate: { id: c }\n  - Count: { id: do, result: running }\n  - Count: { id: else, result: running }",
        ),
        Arc::new(VirtualClock::new()),
    );
    assert_eq!(tree.tick(), Running);
    w.gate("c", false);
    assert_eq!(tree.tick(), Running);
    w.gate("c", true);
    assert_eq!(tree.tick(), Running);
    assert_eq!(w.log.events(), ["tick do", "tick else", "tick do"]);
}

#[test]
fn switch_runs_the_matching_case_or_the_default() {
    for (mode, expected) in [
        ("pick", "tick p"),
        ("drop", "tick d"),
        ("other", "tick default"),
    ] {
        let w = World::new();
        let yaml = format!(
            "trees:\n  main:\n    blackboard: {{ mode: {mode} }}\n    root:\n      Switch:\n        variable: \"{{mode}}\"\n        cases: [pick, drop]\n        children:\n          - Count: {{ id: p }}\n          - Count: {{ id: d }}\n          - Count: {{ id: default }}\n"
        );
        let mut tree = w.tree(&yaml, Arc::new(VirtualClock::new()));
        assert_eq!(tree.tick(), Success);
        assert_eq!(w.log.events(), [expected]);
    }
    let p = World::new().problems(&main_tree(
        "Switch:\n  variable: 1\n  cases: [1, 2]\n  children: [AlwaysSuccess, AlwaysSuccess]",
    ));
    assert!(
        p[0].contains("Switch with 2 cases needs 3 children"),
        "{p:?}"
    );
}

#[test]
fn skipped_children_are_passed_over_and_all_skipped_is_skipped() {
    let w = World::new();
    let yaml = "trees:\n  main:\n    blackboard: { off: true }\n    root:\n      Sequence:\n        - Count: { id: a, _skip_if: off }\n        - Count: { id: b }\n";
    let mut tree = w.tree(yaml, Arc::new(VirtualClock::new()));
    assert_eq!(tree.tick(), Success);
    assert_eq!(w.log.events(), ["tick b"]);
    let yaml = "trees:\n  main:\n    blackboard: { off: true }\n    root:\n      Fallback:\n        - Count: { id: a, _skip_if: off }\n        - Count: { id: b, _skip_if: \"off == true\" }\n";
    let mut tree = w.tree(yaml, Arc::new(VirtualClock::new()));
    assert_eq!(tree.tick(), Skipped);
}

#[test]
fn success_and_failure_preconditions_replace_the_tick() {
    let w = World::new();
    let yaml = "trees:\n  main:\n    blackboard: { n: 3 }\n    root:\n      Sequence:\n        - Count: { id: a, _success_if: \"n > 2\", result: failure }\n        - Count: { id: b, _failure_if: \"n * 2 == 6\" }\n";
    let mut tree = w.tree(yaml, Arc::new(VirtualClock::new()));
    assert_eq!(tree.tick(), Failure);
    assert!(w.log.events().is_empty());
}
