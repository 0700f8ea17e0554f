//! Load-time validation: every mistake in a file at once, each with where, what and a fix.

use crate::harness::*;
use rosie_executive::{BuildOptions, build, yaml};
use rosie_time::{Clock, VirtualClock};

#[test]
fn reports_every_mistake_with_location_path_and_suggestion() {
    let w = World::new();
    let yaml = "\
trees:
  main:
    root:
      Sequence:
        - Cout: { id: a }
        - Count: { idd: b }
        - Double: { value: \"{missing}\", out: \"{y}\" }
        - Sleep: { msec: soon }
        - Timeout:
            msec: 10
        - SubTree: { tree: mian }
        - Precondition: { if: \"x >\", child: AlwaysSuccess }
";
    let p = w.problems(yaml);
    let expected = [
        "test.yaml:5:11: unknown node kind `Cout` (in main/Sequence/0:Cout); expected a registered node kind (`rosie schema` lists them); did you mean `Count`?",
        "test.yaml:6:11: `Count` is missing its required port `id` (in main/Sequence/1:Count); expected `id: <String>` (Name in the log)",
        "test.yaml:6:20: unknown port `idd` of `Count` (in main/Sequence/1:Count); expected one of `id`, `result`; did you mean `id`?",
        "test.yaml:7:28: key `{missing}` is read here but nothing writes it (in main/Sequence/2:Double); expected an output port connected to `{missing}`, a `blackboard:` value, or an input (`--set missing=...`)",
        "test.yaml:8:26: `soon` is not a valid value for port `msec` of `Sleep`: invalid type: string \"soon\", expected u64 (in main/Sequence/3:Sleep); expected a u64 (Duration in milliseconds)",
        "test.yaml:9:11: `Timeout` takes exactly one child, it has 0 (in main/Sequence/4:Timeout)",
        "test.yaml:11:28: no tree named `mian` (in main/Sequence/5:mian); expected the name of a tree under `trees:`; did you mean `main`?",
        "test.yaml:12:35: in expression `x >`: expected a value, found the end of the expression (in main/Sequence/6:Precondition); expected an expression like `battery > 0.2 && mode == 'pick'`",
    ];
    for (got, want) in p.iter().zip(expected.iter()) {
        assert_eq!(got, want);
    }
    assert_eq!(p.len(), expected.len(), "{p:#?}");
}

#[test]
fn yaml_syntax_errors_and_structure_errors_have_locations() {
    let w = World::new();
    let p = w.problems("trees:\n  main:\n    root:\n      Sequence: [a, b\n");
    assert_eq!(p.len(), 1, "{p:?}");
    assert_eq!(
        p[0],
        "test.yaml:5:1: YAML syntax error: while parsing a flow sequence, expected ',' or ']'; \
         the collection opened at line 4, column 17 is not closed"
    );

    let p = w.problems("tres:\n  main:\n    root: AlwaysSuccess\n");
    assert!(
        p[0].starts_with("test.yaml:1:1: unknown top-level key `tres`"),
        "{p:?}"
    );
    assert!(p[0].ends_with("did you mean `trees`?"), "{p:?}");

    let p = w.problems(
        "trees:\n  main:\n    root:\n      Sequence:\n        - Sleep:\n          msec: 10\n",
    );
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(
        p[0].contains("a node is a mapping with one key, its kind; this one has 2"),
        "{p:?}"
    );

    let p = w.problems("trees:\n  main:\n    root:\n      Sequence:\n        - Sleep: { msec: 1 }\n          AlwaysSuccess: ~\n");
    assert!(p[0].contains("indent the ports under `Sleep:`"), "{p:?}");
}

#[test]
fn blackboard_types_must_agree() {
    let w = World::new();
    let p = w.problems(&main_tree(
        "Sequence:\n  - Double: { value: 1, out: \"{k}\" }\n  - IsTrue: { value: \"{k}\" }",
    ));
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(
        p[0].contains("key `{k}` is used as a bool here, but as a f64 by port `out` of `Double` at test.yaml:5:36"),
        "{p:?}"
    );
}

#[test]
fn subtree_cycles_and_bad_remaps_are_found() {
    let w = World::new();
    let p = w.problems(
        "trees:\n  main:\n    root: { SubTree: { tree: a } }\n  a:\n    root: { SubTree: { tree: b, inpt: 1 } }\n  b:\n    root:\n      Sequence:\n        - Double: { value: \"{input}\", out: \"{o}\" }\n        - SubTree: { tree: a }\n",
    );
    assert!(
        p.iter().any(|e| e.contains("subtree cycle: a -> b -> a")),
        "{p:?}"
    );
    assert!(
        p.iter().any(
            |e| e.contains("tree `b` has no key `inpt`") && e.contains("did you mean `input`?")
        ),
        "{p:?}"
    );
}

#[test]
fn outputs_need_keys_and_literal_ports_need_literals() {
    let w = World::new();
    let p = w.problems(&main_tree("Sequence:\n  - Double: { value: 1, out: 2 }\n  - RunOnce: { then_skip: \"{k}\", child: AlwaysSuccess }"));
    assert!(
        p[0].contains("output port `out` of `Double` needs a blackboard key"),
        "{p:?}"
    );
    assert!(
        p[1].contains("port `then_skip` of `RunOnce` must be a literal"),
        "{p:?}"
    );
}

#[test]
fn a_good_file_has_no_problems_and_library_trees_may_take_inputs() {
    let w = World::new();
    let yaml = "main: run\ntrees:\n  run:\n    blackboard: { v: 1.0 }\n    root: { SubTree: { tree: lib, value: \"{v}\" } }\n  lib:\n    root: { Double: { value: \"{value}\", out: \"{o}\" } }\n  unused_library:\n    root: { Double: { value: \"{given_by_caller}\", out: \"{o}\" } }\n";
    assert_eq!(w.problems(yaml), Vec::<String>::new());
}

#[test]
fn includes_are_relative_to_the_including_file_and_report_their_own_locations() {
    let dir = std::env::temp_dir().join(format!("rosie-include-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("lib")).unwrap();
    std::fs::write(
        dir.join("mission.yaml"),
        "include: [lib/grasp.yaml, lib/common.yaml]\nmain: mission\ntrees:\n  mission:\n    root:\n      Sequence:\n        - SubTree: { tree: grasp }\n        - SubTree: { tree: wait }\n",
    )
    .unwrap();
    // grasp.yaml includes common.yaml too: a diamond is read once.
    std::fs::write(
        dir.join("lib/grasp.yaml"),
        "include: common.yaml\ntrees:\n  grasp:\n    root: { Count: { id: g } }\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("lib/common.yaml"),
        "trees:\n  wait:\n    root: { Sleep: { msec: 1 } }\n",
    )
    .unwrap();
    let w = World::new();
    let (doc, diags) = rosie_executive::yaml::load_file(&dir.join("mission.yaml"));
    assert!(diags.is_empty(), "{diags}");
    assert_eq!(
        doc.trees
            .iter()
            .map(|t| t.name.as_str())
            .collect::<Vec<_>>(),
        ["wait", "grasp", "mission"]
    );
    assert!(rosie_executive::validate(&w.registry, &doc, &[]).is_empty());

    std::fs::write(
        dir.join("lib/common.yaml"),
        "include: missing.yaml\ntrees:\n  wait:\n    root: { Slep: { msec: 1 } }\n  grasp:\n    root: AlwaysSuccess\n",
    )
    .unwrap();
    let (doc, mut diags) = rosie_executive::yaml::load_file(&dir.join("mission.yaml"));
    diags
        .0
        .extend(rosie_executive::validate(&w.registry, &doc, &[]).0);
    let text = diags.to_string();
    let common = dir.join("lib/common.yaml").display().to_string();
    assert!(
        text.contains(&format!(
            "{common}:1:10: cannot read `{}`",
            dir.join("lib/missing.yaml").display()
        )),
        "{text}"
    );
    // common.yaml is read first (grasp.yaml includes it before its own trees).
    let grasp = dir.join("lib/grasp.yaml").display().to_string();
    assert!(
        text.contains(&format!(
            "{grasp}:3:3: tree `grasp` is defined twice (first at {common}:5:3)"
        )),
        "{text}"
    );
    assert!(
        text.contains(&format!("{common}:4:13: unknown node kind `Slep`")),
        "{text}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn node_paths_run_through_unknown_kinds_names_and_subtrees() {
    let w = World::new();
    let yaml = "\
trees:
  main:
    root:
      Sequence:
        - Sequnce:
            - Sleep: { msec: x }
            - Sleep: { msec: 1, name: nap, bogus: 2 }
        - Sleep: { msec: y }
        - SubTree: { tree: t, name: call }
  t:
    root:
      Sequence: [ Sleep: { msec: z }, SubTree: { tree: t } ]
";
    let paths: Vec<String> = w
        .problems(yaml)
        .iter()
        .map(|p| {
            let start = p.find("(in ").expect("every problem names its node") + 4;
            p[start..start + p[start..].find(')').unwrap()].to_string()
        })
        .collect();
    assert_eq!(
        paths,
        [
            "main/Sequence/0:Sequnce",
            "main/Sequence/0:Sequnce/0:Sleep",
            "main/Sequence/0:Sequnce/nap",
            "main/Sequence/1:Sleep",
            "main/Sequence/call/Sequence/0:Sleep",
            "main/Sequence/call/Sequence/1:t",
        ]
    );
    assert!(
        w.problems(yaml)[5].contains("subtree cycle: t -> t"),
        "{:?}",
        w.problems(yaml)
    );
}

#[test]
fn a_remap_must_name_a_key_the_subtree_uses_even_through_autoremap() {
    let w = World::new();
    let p = w.problems(
        "\
trees:
  main:
    blackboard: { v: 1 }
    root:
      Sequence:
        - SubTree: { tree: a, k: \"{v}\", unused: \"{v}\", lit: 3 }
        - Sleep: { msec: \"{out}\" }
  a:
    root: { SubTree: { tree: b, _autoremap: true, j: \"{k}\" } }
  b:
    root:
      Sequence:
        - Sleep: { msec: \"{k}\" }
        - Sleep: { msec: \"{lit}\" }
        - SetBlackboard: { value: 2, output_key: \"{out}\" }
",
    );
    assert_eq!(
        p,
        [
            "test.yaml:6:41: tree `a` has no key `unused` (in main/Sequence/0:a); \
             expected one of its keys: k, lit, out",
            // `out` is written in `a`'s scope (through `b`'s auto-remap), not in main's.
            "test.yaml:7:26: key `{out}` is read here but nothing writes it \
             (in main/Sequence/1:Sleep); expected an output port connected to `{out}`, a \
             `blackboard:` value, or an input (`--set out=...`)",
            "test.yaml:9:51: tree `b` has no key `j` (in main/Sequence/0:a/b); \
             expected one of its keys: k, lit, out; did you mean `k`?",
        ]
    );
}

#[test]
fn suggestions_among_equally_close_keys_are_the_same_every_time() {
    let w = World::new();
    let yaml = "\
trees:
  main:
    root: { SubTree: { tree: t, q: 1 } }
  t:
    blackboard: { f: 1, e: 1, d: 1, c: 1, b: 1, a: 1 }
    root:
      Sequence:
        - Sleep: { msec: \"{f}\" }
        - Sleep: { msec: \"{e}\" }
        - Sleep: { msec: \"{d}\" }
        - Sleep: { msec: \"{c}\" }
        - Sleep: { msec: \"{b}\" }
        - Sleep: { msec: \"{a}\" }
";
    let p = w.problems(yaml);
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(p[0].ends_with("did you mean `a`?"), "{p:?}");
}

#[test]
fn a_type_copied_between_keys_conflicts_clearly() {
    let w = World::new();
    let p = w.problems(
        "\
trees:
  main:
    blackboard: { x: 5 }
    root:
      Sequence:
        - Sleep: { msec: \"{x}\" }
        - SetBlackboard: { value: \"{x}\", output_key: \"{y}\" }
        - SetBlackboard: { value: \"{y}\", output_key: \"{z}\" }
        - RetryUntilSuccessful: { num_attempts: \"{z}\", child: AlwaysSuccess }
",
    );
    assert_eq!(
        p,
        [
            "test.yaml:8:11: key `{y}` is used as a Count here, but holds a u64 \
          (in main/Sequence/2:SetBlackboard); expected one type per blackboard key"
        ]
    );
}

#[test]
fn building_a_tree_without_root_is_an_error_not_a_panic() {
    let w = World::new();
    let (doc, diags) = yaml::load_str("test.yaml", "trees:\n  main:\n    roottput_: x\n");
    assert!(!diags.is_empty());
    let clock: std::sync::Arc<dyn Clock> = std::sync::Arc::new(VirtualClock::new());
    let err = match build(&w.registry, &doc, BuildOptions::new(clock)) {
        Ok(_) => panic!("a tree without root must not build"),
        Err(e) => e,
    };
    assert_eq!(
        err.iter().map(ToString::to_string).collect::<Vec<_>>(),
        ["test.yaml:2:3: tree `main` has no `root`; expected `root:` with the tree's top node"]
    );
}

#[test]
fn text_too_long_for_a_kind_is_cut_in_the_message() {
    let w = World::new();
    let long = "word ".repeat(40);
    let p = w.problems(&format!(
        "trees:\n  main:\n    root:\n      Sequence:\n        - \"{long}\"\n"
    ));
    assert_eq!(p.len(), 1, "{p:?}");
    let kind = format!("`{}...`", &long[..64]);
    assert!(p[0].contains(&kind), "{p:?}");
}
