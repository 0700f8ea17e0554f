//! What the fuzz targets do with an input: the loader, the validator, the builder and a run, as
//! `rosie validate` and `rosie run` would, on a thread with the 2 MiB stack of a test thread or
//! a tokio worker (libFuzzer's own thread has 8 MiB, which would hide a recursion that overflows
//! in production).

use rosie_executive::expr::Expr;
use rosie_executive::render::{Format, render};
use rosie_executive::*;
use rosie_time::*;
use std::fmt::Write as _;
use std::sync::Arc;
use std::time::Duration;

/// Runs `f` on a fresh thread with a 2 MiB stack; a panic there is a panic here (libFuzzer's
/// panic hook aborts the process, which libFuzzer reports as a crash with the input).
pub fn on_test_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    match std::thread::Builder::new()
        .name("fuzz input".into())
        .stack_size(2 << 20)
        .spawn(f)
        .expect("spawn")
        .join()
    {
        Ok(v) => v,
        Err(payload) => std::panic::resume_unwind(payload),
    }
}

/// The input as text: libFuzzer's bytes, with invalid UTF-8 replaced.
pub fn text(data: &[u8]) -> String {
    String::from_utf8_lossy(data).into_owned()
}

fn check(diags: &Diagnostics) {
    for d in diags.iter() {
        assert!(d.location.line >= 1, "a diagnostic without a line: {d}");
        assert!(!d.message.is_empty(), "a diagnostic without a message");
        let _ = d.to_string();
    }
}

/// Ticks until the root completes (at most `ticks` ticks), moving the clock to the next
/// deadline each time, then halts whatever still runs.
fn drive(mut tree: Tree, clock: &VirtualClock, ticks: usize) {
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
}

/// Loads, validates, builds, renders and runs a tree file; true when it ran.
pub fn tree(registry: &Registry, text: &str, doubles: &[Double]) -> bool {
    let (doc, diags) = yaml::load_str("fuzz.yaml", text);
    check(&diags);
    let problems = validate(registry, &doc, doubles);
    check(&problems);
    if !diags.is_empty() {
        return false;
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
            true
        }
        Err(e) => {
            check(&e);
            assert!(
                !problems.is_empty() || doc.main_tree().is_err(),
                "validate found nothing, but the build fails: {e}"
            );
            false
        }
    }
}

/// A doubles file, applied to the shipped demo tree.
pub fn doubles(registry: &Registry, text: &str) {
    match parse_doubles("fuzz.doubles.yaml", text) {
        Ok(d) => {
            tree(registry, include_str!("../../../trees/demo.yaml"), &d);
        }
        Err(e) => check(&e),
    }
}

const BOARD: &str = "{ battery: 0.5, mode: pick, count: 3, flag: true, pose: [0.5, -0.3, 0.9], label: \"a b\", big: 1e308, neg: -7 }";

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

/// An expression: parsed, resolved against a blackboard with a key of each kind (and `unset`,
/// with no value, for every other name), evaluated; then as preconditions in a tree.
pub fn expression(registry: &Registry, text: &str) {
    match Expr::parse(text) {
        Ok(mut e) => {
            let _ = e.keys();
            let board = format!(
                "trees:\n  main:\n    blackboard: {BOARD}\n    root:\n      Sequence:\n        - AlwaysSuccess: {{ _skip_if: \"battery > 0 && mode == 'x' && count > 0 && flag && pose == 1 && label == 'x' && big > 0 && neg < 0 && unset == 1\" }}\n        - AlwaysFailure\n        - SetBlackboard: {{ value: 1, output_key: \"{{unset}}\" }}\n"
            );
            let (doc, diags) = yaml::load_str("board.yaml", &board);
            assert!(diags.is_empty(), "{diags}");
            let t = build(
                registry,
                &doc,
                BuildOptions::new(Arc::new(VirtualClock::new())),
            )
            .unwrap_or_else(|d| panic!("the board tree: {d}"));
            let bb = t.blackboard();
            let unset = bb.find("main", "unset").expect("`unset` on the board");
            e.resolve(&mut |name, _| bb.find("main", name).unwrap_or(unset));
            let copy = e.clone();
            let _ = e.eval_bool(bb);
            let _ = copy.eval_bool(bb);
        }
        Err(err) => {
            assert!(
                err.offset <= text.len(),
                "offset {} past the end",
                err.offset
            );
            assert!(!err.message.is_empty());
        }
    }
    let q = yaml_quoted(text);
    let t = format!(
        "trees:\n  main:\n    blackboard: {BOARD}\n    root:\n      Sequence:\n        - SetBlackboard: {{ value: 2, output_key: \"{{unset}}\" }}\n        - AlwaysSuccess: {{ _skip_if: {q} }}\n        - ReactiveSequence:\n            - Sleep: {{ msec: 5, _while: {q} }}\n            - Precondition: {{ if: {q}, else: success, child: {{ Sleep: {{ msec: 5, _success_if: {q}, _failure_if: {q} }} }} }}\n"
    );
    tree(registry, &t, &[]);
}
