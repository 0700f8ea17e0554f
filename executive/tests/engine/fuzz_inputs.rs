//! What a fuzzed input is put through, shared by the seeded text fuzzer (`text_fuzz.rs`, in CI)
//! and the libFuzzer targets (`tests/fuzz/`, which include this file by path): the loader, the
//! validator, the builder, the renderer and a run, as `rosie validate` and `rosie run` would.

use rosie_executive::expr::Expr;
use rosie_executive::render::{Format, render};
use rosie_executive::*;
use rosie_time::*;
use std::fmt::Write as _;
use std::sync::Arc;
use std::time::Duration;

/// Every diagnostic has a line and a message, and formats.
pub fn check_diagnostics(diags: &Diagnostics) {
    for d in diags.iter() {
        assert!(d.location.line >= 1, "a diagnostic without a line: {d}");
        assert!(!d.message.is_empty(), "a diagnostic without a message");
        let _ = d.to_string();
    }
}

/// Ticks until the root completes (at most `ticks` ticks), moving the clock to the next
/// deadline each time, then halts whatever still runs.
pub fn drive(mut tree: Tree, clock: &VirtualClock, ticks: usize) {
    for _ in 0..ticks {
        if tree.tick() != Status::Running {
            break;
        }
        match clock.next_deadline() {
            Some(d) => clock.advance_to(d),
            None => clock.advance(Duration::from_millis(1)),
        }
    }
    tree.halt();
    drop(tree);
}

/// How far [`load_validate_build`] got.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reached {
    /// The loader found problems.
    NotLoaded,
    /// Validation or the build refused it.
    Invalid,
    /// It was built, rendered and run.
    Ran,
}

/// Loads, validates and builds `text`, renders the tree and runs it. A build may fail only where
/// validation found a problem, the file has no main tree, or `refusal_expected` says a factory's
/// own refusal (which validation cannot foresee) explains it.
pub fn load_validate_build(
    registry: &Registry,
    text: &str,
    doubles: &[Double],
    refusal_expected: fn(&Diagnostics) -> bool,
) -> Reached {
    let (doc, diags) = yaml::load_str("fuzz.yaml", text);
    check_diagnostics(&diags);
    let problems = validate(registry, &doc, doubles);
    check_diagnostics(&problems);
    if !diags.is_empty() {
        return Reached::NotLoaded;
    }
    let clock = VirtualClock::new();
    let mut opts = BuildOptions::new(Arc::new(clock.clone()));
    opts.doubles = doubles;
    match build(registry, &doc, opts) {
        Ok(tree) => {
            for format in [Format::Text, Format::Dot, Format::Mermaid] {
                let _ = render(tree.info(), format);
            }
            drive(tree, &clock, 40);
            Reached::Ran
        }
        Err(e) => {
            check_diagnostics(&e);
            assert!(
                !problems.is_empty() || doc.main_tree().is_err() || refusal_expected(&e),
                "validate found nothing, but the build fails: {e}"
            );
            Reached::Invalid
        }
    }
}

/// The blackboard expressions are evaluated on: one key of each kind of value, and `unset`,
/// which has no value yet (every name the board does not have is resolved to it).
pub const BOARD: &str = "{ battery: 0.5, mode: pick, count: 3, flag: true, pose: [0.5, -0.3, 0.9], label: \"a b\", big: 1e308, neg: -7 }";
/// The keys of [`BOARD`], and `unset`.
pub const BOARD_KEYS: [&str; 9] = [
    "battery", "mode", "count", "flag", "pose", "label", "big", "neg", "unset",
];

/// A tree holding [`BOARD`] and an expression that reads every key.
pub fn board_tree() -> String {
    format!(
        "trees:\n  main:\n    blackboard: {BOARD}\n    root:\n      Sequence:\n        - AlwaysSuccess: {{ _skip_if: \"battery > 0 && mode == 'x' && count > 0 && flag && pose == 1 && label == 'x' && big > 0 && neg < 0 && unset == 1\" }}\n        - AlwaysFailure\n        - SetBlackboard: {{ value: 1, output_key: \"{{unset}}\" }}\n"
    )
}

/// `text` as a YAML double-quoted scalar.
pub fn yaml_quoted(text: &str) -> String {
    let mut out = String::from("\"");
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            c if (c as u32) < 0x20 || c == '\u{7f}' || ('\u{80}'..='\u{9f}').contains(&c) => {
                let _ = write!(out, "\\x{:02x}", c as u32);
            }
            '\u{feff}' | '\u{fffe}' | '\u{ffff}' => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// An expression: parsed, its keys listed, resolved against [`board_tree`]'s blackboard,
/// evaluated, cloned and dropped; then, as users write them, as preconditions in a tree file.
/// Says whether it parsed and how far the tree got.
pub fn exercise_expression(registry: &Registry, text: &str) -> (bool, Reached) {
    let parsed = match Expr::parse(text) {
        Ok(mut e) => {
            let _ = e.keys();
            let (doc, diags) = yaml::load_str("board.yaml", &board_tree());
            assert!(diags.is_empty(), "{diags}");
            let tree = build(
                registry,
                &doc,
                BuildOptions::new(Arc::new(VirtualClock::new())),
            )
            .unwrap_or_else(|d| panic!("the board tree: {d}"));
            let bb = tree.blackboard();
            let slot = |name: &str| bb.find("main", name);
            let unset = slot("unset").expect("the board has `unset`");
            for k in BOARD_KEYS {
                assert!(slot(k).is_some(), "the board has no `{k}`");
            }
            e.resolve(&mut |name, _| slot(name).unwrap_or(unset));
            let copy = e.clone();
            let _ = e.eval_bool(bb);
            let _ = copy.eval_bool(bb);
            drop(copy);
            let _ = e.text();
            true
        }
        Err(err) => {
            assert!(
                err.offset <= text.len(),
                "offset {} past the end",
                err.offset
            );
            assert!(!err.message.is_empty());
            false
        }
    };
    let q = yaml_quoted(text);
    let tree = format!(
        "trees:\n  main:\n    blackboard: {BOARD}\n    root:\n      Sequence:\n        - SetBlackboard: {{ value: 2, output_key: \"{{unset}}\" }}\n        - AlwaysSuccess: {{ _skip_if: {q} }}\n        - ReactiveSequence:\n            - Sleep: {{ msec: 5, _while: {q} }}\n            - Precondition: {{ if: {q}, else: success, child: {{ Sleep: {{ msec: 5, _success_if: {q}, _failure_if: {q} }} }} }}\n"
    );
    (parsed, load_validate_build(registry, &tree, &[], |_| false))
}
