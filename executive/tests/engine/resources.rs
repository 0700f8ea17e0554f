//! Nodes that need the robot: a factory asks the build for a typed resource, a build without it
//! fails at load naming the node, and validation needs none.

use rosie_executive::*;
use rosie_time::VirtualClock;
use std::sync::Arc;
use std::sync::atomic::{AtomicU32, Ordering};

/// Stands in for the robot a skill drives.
struct Gripper {
    closes: AtomicU32,
}

/// A registry with a skill-like node that closes the gripper it gets from the build.
fn registry() -> Registry {
    let mut registry = Registry::with_builtins();
    registry
        .register(
            NodeKind::new("close_gripper", Category::Action, "Closes the gripper.")
                .port(PortSpec::input::<f64>("force", "Grip force (N)").default(10.0.into()))
                .sync_action(|cfg| {
                    let gripper: Arc<Gripper> = cfg.resource()?;
                    let _force: Input<f64> = cfg.input("force")?;
                    Ok(move |_: &mut TickCtx<'_>| {
                        gripper.closes.fetch_add(1, Ordering::SeqCst);
                        Ok(Status::Success)
                    })
                }),
        )
        .unwrap();
    registry
}

const TREE: &str = "\
trees:
  main:
    root:
      Sequence:
        - AlwaysSuccess: {}
        - close_gripper: { force: 12.0 }
";

#[test]
fn a_node_asking_for_a_resource_the_build_lacks_fails_at_load_with_its_location() {
    let (doc, problems) = yaml::load_str("pick.yaml", TREE);
    assert!(problems.is_empty(), "{problems}");
    let registry = registry();
    let opts = BuildOptions::new(Arc::new(VirtualClock::new()));
    let Err(err) = build(&registry, &doc, opts) else {
        panic!("a build without the gripper must fail");
    };
    let text = err.to_string();
    assert!(text.contains("pick.yaml:6:11"), "{text}");
    assert!(text.contains("close_gripper"), "{text}");
    assert!(
        text.contains("needs `Gripper`"),
        "names the missing type: {text}"
    );
    assert_eq!(err.0.len(), 1, "{text}");
}

#[test]
fn validation_and_the_tree_plan_need_no_resource() {
    let (doc, _) = yaml::load_str("pick.yaml", TREE);
    let problems = validate(&registry(), &doc, &[]);
    assert!(problems.is_empty(), "{problems}");
    // What `rosie show` draws: checked like a build, no factory called.
    let info = plan(
        &registry(),
        &doc,
        BuildOptions::new(Arc::new(VirtualClock::new())),
    )
    .unwrap_or_else(|d| panic!("{d}"));
    let paths: Vec<String> = info.nodes().iter().map(|n| n.path().to_string()).collect();
    assert_eq!(
        paths,
        [
            "main/Sequence",
            "main/Sequence/0:AlwaysSuccess",
            "main/Sequence/1:close_gripper"
        ]
    );
}

#[test]
fn a_node_given_its_resource_uses_it() {
    let (doc, _) = yaml::load_str("pick.yaml", TREE);
    let gripper = Arc::new(Gripper {
        closes: AtomicU32::new(0),
    });
    let mut opts = BuildOptions::new(Arc::new(VirtualClock::new()));
    opts.resource(gripper.clone());
    let mut tree = build(&registry(), &doc, opts).unwrap_or_else(|d| panic!("{d}"));
    assert_eq!(tree.tick(), Status::Success);
    assert_eq!(gripper.closes.load(Ordering::SeqCst), 1);
}
