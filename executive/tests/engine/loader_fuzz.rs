//! No input makes the loader panic or hang: mutated tree files are loaded, validated and (when
//! valid) built and ticked.

use crate::harness::*;
use proptest::prelude::*;
use rosie_executive::*;
use rosie_time::*;
use std::sync::Arc;

const SEED: &str = "\
include: []
main: main
trees:
  main:
    blackboard: { x: 1.5, mode: pick }
    root:
      Sequence:
        name: top
        children:
          - Double: { value: \"{x}\", out: \"{y}\" }
          - Switch:
              variable: \"{mode}\"
              cases: [pick, drop]
              children: [AlwaysSuccess, AlwaysFailure, AlwaysSuccess]
          - Parallel:
              success_count: -1
              children:
                - Count: { id: a, _skip_if: \"x > 2\" }
                - Sleep: { msec: 1 }
          - SubTree: { tree: sub, v: \"{y}\" }
  sub:
    root:
      RetryUntilSuccessful:
        num_attempts: 2
        child: { IsTrue: { value: \"{flag}\", _while: \"v > 0 && true\" } }
    blackboard: { flag: true }
";

#[derive(Debug, Clone)]
enum Edit {
    Delete(usize, usize),
    Insert(usize, String),
    SwapLines(usize, usize),
    Duplicate(usize, usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    let tokens = prop::sample::select(vec![
        "{",
        "}",
        "[",
        "]",
        ":",
        "- ",
        "\n",
        "  ",
        "\"",
        "'",
        "{x}",
        "~",
        "-1",
        "1e400",
        "Sequence",
        "SubTree: { tree: main }",
        "_while: \"(\"",
        "child:",
        "children:",
        "&a",
        "*a",
        "!tag",
        "\t",
        "\u{0}",
        "é",
        "99999999999999999999",
    ]);
    prop_oneof![
        (any::<usize>(), 1usize..40).prop_map(|(a, n)| Edit::Delete(a, n)),
        (any::<usize>(), tokens).prop_map(|(a, t)| Edit::Insert(a, t.to_string())),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Edit::SwapLines(a, b)),
        (any::<usize>(), 1usize..60).prop_map(|(a, n)| Edit::Duplicate(a, n)),
    ]
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for e in edits {
        let len = s.len().max(1);
        match e {
            Edit::Delete(a, n) => {
                let a = a % len;
                let b = (a + n).min(s.len());
                s.drain(a.min(s.len())..b);
            }
            Edit::Insert(a, t) => {
                let a = a % (s.len() + 1);
                s.splice(a..a, t.chars());
            }
            Edit::SwapLines(a, b) => {
                let text: String = s.iter().collect();
                let mut lines: Vec<&str> = text.lines().collect();
                if !lines.is_empty() {
                    let (a, b) = (a % lines.len(), b % lines.len());
                    lines.swap(a, b);
                }
                s = lines.join("\n").chars().collect();
            }
            Edit::Duplicate(a, n) => {
                let a = a % len;
                let b = (a + n).min(s.len());
                let piece: Vec<char> = s[a.min(s.len())..b].to_vec();
                s.splice(b..b, piece);
            }
        }
    }
    s.into_iter().collect()
}

proptest! {
    // PROPTEST_CASES=100000 for a long run.
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(2000),
        ..ProptestConfig::default()
    })]

    #[test]
    fn mutated_trees_never_panic(edits in prop::collection::vec(edit(), 1..6)) {
        let text = apply(SEED, &edits);
        let w = World::new();
        let (doc, diags) = yaml::load_str("fuzz.yaml", &text);
        let problems = validate(&w.registry, &doc, &[]);
        for d in diags.iter().chain(problems.iter()) {
            prop_assert!(d.location.line >= 1, "{d}");
            prop_assert!(!d.message.is_empty());
        }
        if diags.is_empty()
            && let Ok(mut tree) = build(&w.registry, &doc, BuildOptions::new(Arc::new(VirtualClock::new()))) {
                for _ in 0..20 {
                    if tree.tick() != Status::Running { break; }
                }
            }
    }
}

#[test]
fn the_seed_tree_is_valid() {
    let w = World::new();
    assert_eq!(w.problems(SEED), Vec::<String>::new());
}
