//! The halt cases BehaviorTree.CPP users report: a halt always reaches the running action, and
//! its cleanup completes before anything else starts.

use crate::harness::*;
use rosie_executive::*;

#[tokio::test(start_paused = true)]
async fn parallel_that_completes_halts_running_children_and_awaits_their_cleanup() {
    let w = World::new();
    let mut tree = w.tree(
        &main_tree(
            "Parallel:
  success_count: 1
  children:
    - Work: { id: a, ms: 10 }
    - Work: { id: b, ms: 1000, cleanup_ms: 50 }",
        ),
        tokio_clock(),
    );
    let rec = record(&mut tree);
    assert_eq!(
        run_to_end(&mut tree).await,
        RunOutcome::Finished(Status::Success)
    );
    assert_eq!(
        w.log.events(),
        ["start a", "start b", "done a", "cleanup b", "cleaned b"]
    );
    assert_eq!(w.log.time_of("cleaned b"), 60);
    let t = transitions(&tree, &rec);
    let b_idle = t
        .iter()
        .position(|e| e == "main/Parallel/1:Work running->idle")
        .unwrap();
    let done = t
        .iter()
        .position(|e| e == "main/Parallel running->success")
        .unwrap();
    assert!(
        b_idle < done,
        "b must be idle before Parallel reports: {t:?}"
    );
}

#[tokio::test(start_paused = true)]
async fn reactive_sequence_halts_running_action_before_any_other_child_starts() {
    let w = World::with_gates(&["ok"]);
    let mut tree = w.tree(
        &main_tree(
            "Fallback:
  - ReactiveSequence:
      - Gate: { id: ok }
      - Work: { id: a, ms: 1000, cleanup_ms: 40 }
  - Work: { id: b, ms: 10 }",
        ),
        tokio_clock(),
    );
    let gates = w.gates.clone();
    tokio::spawn(async move {
        tokio::time::sleep(std::time::Duration::from_millis(100)).await;
        gates["ok"].store(false, std::sync::atomic::Ordering::SeqCst);
    });
    let rec = record(&mut tree);
    // The gate is polled at the tick period, so use a short one.
    let opts = RunOptions {
        max_tick_period: std::time::Duration::from_millis(10),
        max_ticks: None,
    };
    let outcome = run(&mut tree, &opts, std::future::pending()).await;
    assert_eq!(outcome, RunOutcome::Finished(Status::Success));
    assert_eq!(
        w.log.events(),
        ["start a", "cleanup a", "cleaned a", "start b", "done b"]
    );
    assert!(w.log.time_of("start b") >= w.log.time_of("cleaned a"));
    let t = transitions(&tree, &rec);
    let a_idle = t
        .iter()
        .position(|e| e == "main/Fallback/0:ReactiveSequence/1:Work running->idle")
        .unwrap();
    let b_run = t
        .iter()
        .position(|e| e == "main/Fallback/1:Work idle->running")
        .unwrap();
    assert!(a_idle < b_run, "{t:?}");
}

#[tokio::test(start_paused = true)]
async fn timeout_halts_its_child_and_waits_for_its_cleanup() {
    let w = World::new();
    let mut tree = w.tree(
        &main_tree(
            "Timeout:
  msec: 50
  child: { Work: { id: a, ms: 1000, cleanup_ms: 30 } }",
        ),
        tokio_clock(),
    );
    let rec = record(&mut tree);
    assert_eq!(
        run_to_end(&mut tree).await,
        RunOutcome::Finished(Status::Failure)
    );
    assert_eq!(w.log.events(), ["start a", "cleanup a", "cleaned a"]);
    assert_eq!(w.log.time_of("cleanup a"), 50);
    let t = transitions(&tree, &rec);
    let idle = t
        .iter()
        .position(|e| e == "main/Timeout/0:Work running->idle")
        .unwrap();
    let fail = t
        .iter()
        .position(|e| e == "main/Timeout running->failure")
        .unwrap();
    assert!(idle < fail, "{t:?}");
}

#[tokio::test(start_paused = true)]
async fn every_decorator_passes_a_halt_on_to_its_child() {
    let decorators = [
        "Inverter:",
        "ForceSuccess:",
        "ForceFailure:",
        "KeepRunningUntilFailure:",
        "Repeat:\n  num_cycles: 3",
        "RetryUntilSuccessful:\n  num_attempts: 3",
        "Timeout:\n  msec: 5000",
        "Delay:\n  delay_msec: 1",
        "RunOnce:",
        "Precondition:\n  if: \"1 < 2\"",
        "SubTree:\n  tree: inner",
    ];
    for d in decorators {
        let w = World::new();
        let (head, ports) = d.split_once(':').unwrap();
        let body = if head == "SubTree" {
            format!("{head}:{ports}\n")
        } else {
            format!("{head}:{ports}\n  child: {{ Work: {{ id: a, ms: 10000, cleanup_ms: 20 }} }}\n")
        };
        let yaml = format!(
            "{}  inner:\n    root:\n      Work: {{ id: a, ms: 10000, cleanup_ms: 20 }}\n",
            main_tree(&format!("Sequence:\n  - {}", body.replace('\n', "\n    ")))
        );
        let mut tree = w.tree(&yaml, tokio_clock());
        let opts = RunOptions {
            max_tick_period: std::time::Duration::from_millis(10),
            max_ticks: Some(20),
        };
        assert_eq!(
            run(&mut tree, &opts, std::future::pending()).await,
            RunOutcome::TickLimit,
            "{d}"
        );
        assert_eq!(w.log.events(), ["start a", "cleanup a", "cleaned a"], "{d}");
        assert_eq!(tree.status(), Status::Idle, "{d}");
        assert!(
            tree.info()
                .nodes()
                .iter()
                .all(|n| tree.status_of(n.id) == Status::Idle),
            "{d}"
        );
    }
}

#[tokio::test(start_paused = true)]
async fn halting_a_parallel_halts_every_running_branch() {
    let w = World::new();
    let mut tree = w.tree(
        &main_tree(
            "Parallel:
  - Sequence:
      - Work: { id: a, ms: 10000, cleanup_ms: 10 }
  - ForceSuccess:
      child: { Work: { id: b, ms: 10000, cleanup_ms: 30 } }
  - Work: { id: c, ms: 10000 }",
        ),
        tokio_clock(),
    );
    let stop = tokio::time::sleep(std::time::Duration::from_millis(100));
    assert_eq!(
        run(&mut tree, &RunOptions::default(), stop).await,
        RunOutcome::Stopped
    );
    let mut events = w.log.events();
    events.sort();
    let expected = [
        "cleaned a",
        "cleaned b",
        "cleaned c",
        "cleanup a",
        "cleanup b",
        "cleanup c",
        "start a",
        "start b",
        "start c",
    ];
    assert_eq!(events, expected);
    assert_eq!(w.log.time_of("cleaned b"), 130);
}

#[tokio::test(start_paused = true)]
async fn a_cleanup_that_overruns_its_bound_is_dropped_and_reported() {
    let w = World::new();
    let mut tree = w.tree(
        &main_tree(
            "Timeout:
  msec: 10
  child: { Work: { id: slow, ms: 1000, cleanup_ms: 5000 } }",
        ),
        tokio_clock(),
    );
    let rec = record(&mut tree);
    assert_eq!(
        run_to_end(&mut tree).await,
        RunOutcome::Finished(Status::Failure)
    );
    assert_eq!(w.log.events(), ["start slow", "cleanup slow"]);
    let notices: Vec<_> = rec
        .events()
        .into_iter()
        .filter(|e| matches!(e, Recorded::Notice { .. }))
        .collect();
    assert_eq!(notices.len(), 1, "{notices:?}");
    let Recorded::Notice { time, message, .. } = &notices[0] else {
        unreachable!()
    };
    assert_eq!(time.as_millis(), 510);
    assert!(message.contains("within 500ms"), "{message}");
}

#[tokio::test(start_paused = true)]
async fn while_condition_false_interrupts_a_running_node() {
    let w = World::with_gates(&["go"]);
    let mut tree = w.tree(
        &main_tree(
            "Sequence:
  - Work: { id: a, ms: 1000, cleanup_ms: 5, _while: \"flag\" }
  - Count: { id: after }",
        )
        .replace(
            "trees:\n  main:\n",
            "trees:\n  main:\n    blackboard: { flag: true }\n",
        ),
        tokio_clock(),
    );
    // Flip `flag` after 100 ms through a parallel writer would need another tree; set it between
    // ticks instead.
    assert_eq!(tree.tick(), Status::Running);
    tree.set("flag", false).unwrap();
    let outcome = run_to_end(&mut tree).await;
    assert_eq!(outcome, RunOutcome::Finished(Status::Success));
    assert_eq!(
        w.log.events(),
        ["start a", "cleanup a", "cleaned a", "tick after"]
    );
}
