//! Ports, the typed blackboard, subtree scopes and what observers see of them.

use crate::harness::*;
use rosie_executive::*;
use rosie_time::*;
use std::sync::Arc;

fn manual() -> Arc<dyn Clock> {
    Arc::new(VirtualClock::new())
}

#[test]
fn literals_and_references_flow_through_ports() {
    let w = World::new();
    let yaml = "trees:\n  main:\n    blackboard: { x: 1.5 }\n    root:\n      Sequence:\n        - Double: { value: \"{x}\", out: \"{y}\" }\n        - Double: { value: {y}, out: {z} }\n        - Double: { value: 4, out: \"{w}\" }\n";
    let mut t = w.tree(yaml, manual());
    let rec = record(&mut t);
    assert_eq!(t.tick(), Status::Success);
    let bb = t.blackboard();
    let get = |k: &str| *bb.get_as::<f64>(bb.find("main", k).unwrap()).unwrap();
    assert_eq!((get("y"), get("z"), get("w")), (3.0, 6.0, 8.0));
    let writes: Vec<(String, serde_json::Value)> = rec
        .events()
        .into_iter()
        .filter_map(|e| match e {
            Recorded::Write {
                key, value, node, ..
            } => {
                assert!(node.is_some());
                Some((key, value))
            }
            _ => None,
        })
        .collect();
    assert_eq!(
        writes,
        [
            ("main:y".to_string(), serde_json::json!(3.0)),
            ("main:z".to_string(), serde_json::json!(6.0)),
            ("main:w".to_string(), serde_json::json!(8.0)),
        ]
    );
}

#[test]
fn set_blackboard_converts_its_literal_to_the_keys_type() {
    let w = World::new();
    let yaml = main_tree(
        "Sequence:\n  - SetBlackboard: { value: 2, output_key: \"{v}\" }\n  - Double: { value: \"{v}\", out: \"{r}\" }",
    );
    let mut t = w.tree(&yaml, manual());
    assert_eq!(t.tick(), Status::Success);
    let bb = t.blackboard();
    assert_eq!(bb.get_as::<f64>(bb.find("main", "r").unwrap()), Ok(&4.0));
    assert_eq!(bb.key(bb.find("main", "v").unwrap()).type_name, "f64");
}

#[test]
fn subtrees_have_their_own_scope_with_explicit_remapping() {
    let w = World::new();
    let yaml = "trees:
  main:
    blackboard: { a: 1.0 }
    root:
      Sequence:
        - SubTree: { tree: twice, input: \"{a}\", result: \"{b}\" }
        - SubTree: { tree: twice, input: 10, result: \"{c}\" }
  twice:
    root:
      Sequence:
        - Double: { value: \"{input}\", out: \"{tmp}\" }
        - Double: { value: \"{tmp}\", out: \"{result}\" }
";
    let mut t = w.tree(yaml, manual());
    assert_eq!(t.tick(), Status::Success);
    let bb = t.blackboard();
    let get = |scope: &str, k: &str| *bb.get_as::<f64>(bb.find(scope, k).unwrap()).unwrap();
    assert_eq!(get("main", "b"), 4.0);
    assert_eq!(get("main", "c"), 40.0);
    // `tmp` is private to each instance.
    assert_eq!(get("main/Sequence/0:twice", "tmp"), 2.0);
    assert_eq!(get("main/Sequence/1:twice", "tmp"), 20.0);
    assert!(bb.find("main", "tmp").is_none());
}

#[test]
fn autoremap_shares_every_unlisted_key_with_the_caller() {
    let w = World::new();
    let yaml = "trees:
  main:
    blackboard: { value: 2.0 }
    root:
      Sequence:
        - SubTree: { tree: inner, _autoremap: true }
        - Double: { value: \"{out}\", out: \"{final}\" }
  inner:
    root:
      Double: { value: \"{value}\", out: \"{out}\" }
";
    let mut t = w.tree(yaml, manual());
    assert_eq!(t.tick(), Status::Success);
    let bb = t.blackboard();
    assert_eq!(
        bb.get_as::<f64>(bb.find("main", "final").unwrap()),
        Ok(&8.0)
    );
}

#[test]
fn inputs_from_outside_are_typed() {
    let w = World::new();
    let yaml = "trees:\n  main:\n    blackboard: { x: 1.0 }\n    root:\n      Double: { value: \"{x}\", out: \"{y}\" }\n";
    let mut t = w.tree(yaml, manual());
    assert_eq!(t.set("x", 5.0), Ok(()));
    assert!(matches!(
        t.set("x", "text".to_string()),
        Err(SetError::Type { .. })
    ));
    assert!(matches!(t.set("nope", 1.0), Err(SetError::NoKey { .. })));
    t.tick();
    let bb = t.blackboard();
    assert_eq!(bb.get_as::<f64>(bb.find("main", "y").unwrap()), Ok(&10.0));

    let (doc, _) = yaml::load_str("t.yaml", yaml);
    let mut opts = BuildOptions::new(manual());
    opts.inputs = vec![("x".into(), yaml::YamlValue::plain("3"))];
    let mut t = build(&w.registry, &doc, opts).unwrap();
    t.tick();
    let bb = t.blackboard();
    assert_eq!(bb.get_as::<f64>(bb.find("main", "y").unwrap()), Ok(&6.0));
}

#[test]
fn a_node_error_fails_the_node_and_reaches_the_observers() {
    let w = World::new();
    // `x` is written by SetBlackboard only after Double reads it: the static check passes (a
    // writer exists), the read at run time fails with a clear error.
    let yaml = main_tree(
        "Sequence:\n  - Double: { value: \"{x}\", out: \"{y}\" }\n  - SetBlackboard: { value: 1.0, output_key: \"{x}\" }",
    );
    let mut t = w.tree(&yaml, manual());
    let rec = record(&mut t);
    assert_eq!(t.tick(), Status::Failure);
    let messages: Vec<String> = rec
        .events()
        .into_iter()
        .filter_map(|e| match e {
            Recorded::Notice { message, .. } => Some(message),
            _ => None,
        })
        .collect();
    assert_eq!(
        messages,
        ["input `value`: blackboard key `x` has no value yet"]
    );
}
