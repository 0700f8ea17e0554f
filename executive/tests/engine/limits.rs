//! Limits: every input past one is a located error that names the limit, never a stack
//! overflow, a hang or an allocation without end; and a tree at the limits works, on the 2 MiB
//! stack every test (and tokio worker) thread has.

use crate::harness::World;
use rosie_executive::render::{Format, render};
use rosie_executive::*;
use rosie_time::*;
use std::sync::Arc;

/// Runs `f` on a thread with a 2 MiB stack (the default for test threads and tokio workers):
/// an overflow aborts the test.
fn on_small_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(f)
        .unwrap()
        .join()
        .unwrap()
}

fn problems(yaml: String) -> Vec<String> {
    on_small_stack(move || World::new().problems(&yaml))
}

#[test]
fn deeply_nested_flow_sequences_are_a_nesting_error() {
    let mut yaml = String::from("trees:\n  main:\n    root: ");
    for _ in 0..7_000 {
        yaml.push_str("{Sequence: [");
    }
    yaml.push_str("AlwaysSuccess");
    for _ in 0..7_000 {
        yaml.push_str("]}");
    }
    let p = problems(yaml);
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(p[0].contains("limit on nesting"), "{p:?}");
}

#[test]
fn a_port_value_nested_fifty_thousand_deep_is_a_nesting_error() {
    let block = format!(
        "trees:\n  main:\n    blackboard:\n      v:\n        {}x\n    root: AlwaysSuccess\n",
        "- ".repeat(50_000)
    );
    let p = problems(block);
    assert!(
        p[0].contains("test.yaml:5:") && p[0].contains("limit on nesting"),
        "{p:?}"
    );
    let flow = format!(
        "trees:\n  main:\n    blackboard:\n      v: {}x{}\n    root: AlwaysSuccess\n",
        "[".repeat(50_000),
        "]".repeat(50_000)
    );
    let p = problems(flow);
    assert!(p[0].contains("limit on nesting"), "{p:?}");
}

#[test]
fn nested_parentheses_and_long_sums_in_expressions_are_errors() {
    let parens = format!("{}x{}", "(".repeat(10_000), ")".repeat(10_000));
    let sum = format!("{} > 0", vec!["x"; 30_000].join(" + "));
    for expr in [parens, sum] {
        let yaml = format!(
            "trees:\n  main:\n    blackboard: {{ x: 1 }}\n    root:\n      AlwaysSuccess: {{ _skip_if: \"{expr}\" }}\n"
        );
        let p = problems(yaml);
        assert_eq!(p.len(), 1, "{p:?}");
        assert!(p[0].contains("nests deeper than"), "{}", &p[0][..200]);
    }
}

/// A chain of `depth` nodes: `Inverter`s around a leaf, every 100th level a `SubTree` call into
/// the next tree (one file nests at most the YAML limit).
fn deep_tree(depth: usize) -> String {
    let mut roots: Vec<String> = Vec::new();
    let (mut root, mut open) = (String::new(), 0);
    for level in 1..depth {
        if level % 100 == 0 {
            root.push_str(&format!("{{SubTree: {{tree: t{}}}}}", roots.len() + 1));
            root.push_str(&"}}".repeat(open));
            roots.push(std::mem::take(&mut root));
            open = 0;
        } else {
            root.push_str("{Inverter: {child: ");
            open += 1;
        }
    }
    root.push_str("AlwaysSuccess");
    root.push_str(&"}}".repeat(open));
    roots.push(root);
    let mut yaml = String::from("main: t0\ntrees:\n");
    for (i, r) in roots.iter().enumerate() {
        yaml.push_str(&format!("  t{i}:\n    root: {r}\n"));
    }
    yaml
}

#[test]
fn a_tree_deeper_than_the_limit_is_an_error() {
    let limit = Limits::default().max_tree_depth;
    let p = problems(deep_tree(limit + 1));
    assert!(p.iter().any(|p| p.contains("limit on tree depth")), "{p:?}");
}

#[test]
fn a_tree_at_the_depth_limit_ticks_halts_renders_and_drops_on_a_small_stack() {
    let limit = Limits::default().max_tree_depth;
    on_small_stack(move || {
        let yaml = deep_tree(limit);
        let w = World::new();
        let (doc, diags) = yaml::load_str("deep.yaml", &yaml);
        assert!(diags.is_empty(), "{diags}");
        let v = validate(&w.registry, &doc, &[]);
        assert!(v.is_empty(), "{v}");
        let mut tree = build(
            &w.registry,
            &doc,
            BuildOptions::new(Arc::new(VirtualClock::new())),
        )
        .unwrap_or_else(|d| panic!("{d}"));
        assert_eq!(tree.info().len(), limit);
        let inverters = limit - 1 - (limit - 1) / 100;
        let expected = if inverters % 2 == 0 {
            Status::Success
        } else {
            Status::Failure
        };
        assert_eq!(tree.tick(), expected);
        tree.halt();
        assert!(render(tree.info(), Format::Text).lines().count() >= limit);
        drop(tree);
    });
}

#[test]
fn a_tree_that_expands_past_the_node_limit_is_an_error_that_names_it() {
    let limits = Limits {
        max_nodes: 1000,
        ..Limits::default()
    };
    let mut yaml = String::from("trees:\n");
    for i in 0..12 {
        yaml.push_str(&format!(
            "  t{i}: {{ root: {{ Sequence: [ SubTree: {{ tree: t{} }}, SubTree: {{ tree: t{} }} ] }} }}\n",
            i + 1,
            i + 1
        ));
    }
    yaml.push_str("  t12: { root: AlwaysSuccess }\nmain: t0\n");
    let w = World::new();
    let (doc, diags) = yaml::load_str("wide.yaml", &yaml);
    assert!(diags.is_empty(), "{diags}");
    let p = validate_with(&w.registry, &doc, &[], &limits);
    assert!(
        p.iter().any(|d| d
            .message
            .contains("expands to more than 1000 node instances")),
        "{p}"
    );
    let mut opts = BuildOptions::new(Arc::new(VirtualClock::new()));
    opts.limits = limits;
    assert!(build(&w.registry, &doc, opts).is_err());
}

#[test]
fn a_two_megabyte_line_with_non_ascii_text_loads_and_columns_stay_right() {
    let text = "é".repeat(1 << 20);
    let yaml = format!(
        "trees:\n  main:\n    description: \"{text}\"\n    root: {{ Slep: {{ msec: 1 }} }}\n"
    );
    let p = problems(yaml);
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(
        p[0].starts_with("test.yaml:4:13: unknown node kind `Slep`"),
        "{p:?}"
    );
    let line = format!("    root: {{ Sequence: [ Sleep: {{ msec: \"{text}\" }}, Slep ] }}");
    let column = line[..line.find("Slep").unwrap()].chars().count() + 1;
    let p = problems(format!("trees:\n  main:\n{line}\n"));
    assert_eq!(
        p.len(),
        2,
        "{}",
        p.iter().map(|p| &p[..60]).collect::<Vec<_>>().join("\n")
    );
    assert!(
        p[1].starts_with(&format!("test.yaml:3:{column}: unknown node kind `Slep`")),
        "{}",
        &p[1][..60]
    );
}

#[test]
fn an_alias_bomb_is_an_error_that_names_the_limit() {
    let mut yaml = String::from("x0: &x0 [a, a, a, a, a, a, a, a, a, a]\n");
    for i in 1..10 {
        let p = format!("*x{}", i - 1);
        yaml.push_str(&format!("x{i}: &x{i} [{}]\n", vec![p; 10].join(", ")));
    }
    yaml.push_str("trees:\n  main:\n    blackboard: { v: *x9 }\n    root: AlwaysSuccess\n");
    let p = problems(yaml);
    assert!(p[0].contains("limit on alias expansion"), "{p:?}");
}

#[test]
fn a_double_that_matches_no_node_fails_validation() {
    let w = World::new();
    let (doc, _) = yaml::load_str(
        "t.yaml",
        "trees:\n  main:\n    root: { Sleep: { msec: 1, name: nap } }\n",
    );
    let doubles = parse_doubles("d.yaml", "doubles:\n  - match: \"**/naap\"\n").unwrap();
    let p = validate(&w.registry, &doc, &doubles);
    assert_eq!(p.len(), 1, "{p}");
    assert!(
        p.to_string().contains("double `**/naap` matches no node"),
        "{p}"
    );
    let ok = parse_doubles("d.yaml", "doubles:\n  - match: \"**/nap\"\n").unwrap();
    assert!(validate(&w.registry, &doc, &ok).is_empty());
}

#[test]
fn a_chain_of_includes_deeper_than_the_limit_is_an_error() {
    let dir = std::env::temp_dir().join(format!("rosie-include-chain-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for i in 0..40 {
        let text = format!(
            "include: [f{}.yaml]\ntrees:\n  t{i}:\n    root: AlwaysSuccess\n",
            i + 1
        );
        std::fs::write(dir.join(format!("f{i}.yaml")), text).unwrap();
    }
    std::fs::write(
        dir.join("f40.yaml"),
        "trees:\n  t40:\n    root: AlwaysSuccess\n",
    )
    .unwrap();
    let (_, diags) = on_small_stack({
        let top = dir.join("f0.yaml");
        move || yaml::load_file(&top)
    });
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(diags.len(), 1, "{diags}");
    assert!(
        diags
            .to_string()
            .contains("includes nest deeper than 32 files"),
        "{diags}"
    );
}
