//! The `rosie` command line as a user meets it: validate, show, schema and run.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn rosie() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rosie"));
    // Mission logs into the temporary directory, not the checkout.
    c.env(
        "ROSIE_LOG_DIR",
        std::env::temp_dir().join("rosie-test-logs"),
    );
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c.env_remove("RUST_LOG");
    c
}

fn run(args: &[&str]) -> Output {
    rosie().args(args).output().expect("rosie runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn temp_file(name: &str, contents: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rosie-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, contents).unwrap();
    p
}

#[test]
fn validate_accepts_the_shipped_trees() {
    for entry in std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("trees")).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if !name.ends_with(".yaml") || name.ends_with(".doubles.yaml") {
            continue;
        }
        let out = run(&["validate", path.to_str().unwrap()]);
        assert!(out.status.success(), "{name}: {}", text(&out.stderr));
        assert!(
            text(&out.stdout).contains(": ok ("),
            "{}",
            text(&out.stdout)
        );
    }
}

#[test]
fn validate_reports_every_mistake_with_its_location_and_fails() {
    let bad = temp_file(
        "bad.yaml",
        "trees:\n  main:\n    root:\n      Sequence:\n        - Slep: { msec: 1 }\n        - Sleep: { msc: 3 }\n        - Timeout: { msec: soon, child: AlwaysSuccess }\n        - Precondition: { if: \"battery >\", child: AlwaysSuccess }\n",
    );
    let out = run(&["validate", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    let f = bad.display().to_string();
    for expected in [
        format!("{f}:5:11: unknown node kind `Slep`"),
        format!("{f}:6:11: `Sleep` is missing its required port `msec`"),
        format!("{f}:6:20: unknown port `msc` of `Sleep`"),
        format!("{f}:7:28: `soon` is not a valid value for port `msec` of `Timeout`"),
        format!("{f}:8:41: in expression `battery >`"),
    ] {
        assert!(err.contains(&expected), "missing `{expected}` in:\n{err}");
    }
    assert!(err.contains("did you mean `Sleep`?"), "{err}");
    assert!(err.contains("did you mean `msec`?"), "{err}");
    assert!(err.trim_end().ends_with("5 problems found"), "{err}");
}

#[test]
fn validate_fails_on_a_file_it_cannot_read() {
    let out = run(&["validate", "trees/no-such-file.yaml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("cannot read `trees/no-such-file.yaml`"));
}

#[test]
fn show_prints_text_dot_and_mermaid() {
    let out = run(&["show", "trees/demo.yaml"]);
    assert!(out.status.success());
    let t = text(&out.stdout);
    assert!(
        t.starts_with("Sequence \"mission\"\n  Precondition  [if=battery > 0.2]\n"),
        "{t}"
    );
    assert!(
        t.contains("      Sequence\n        Sleep \"perceive\"  [msec=100]\n"),
        "{t}"
    );
    let dot = text(&run(&["show", "trees/demo.yaml", "--format", "dot"]).stdout);
    assert!(dot.starts_with("digraph \"demo\" {"), "{dot}");
    assert!(dot.contains("n0 -> n1;"), "{dot}");
    let mermaid = text(
        &run(&[
            "show",
            "trees/demo.yaml",
            "--format",
            "mermaid",
            "--tree",
            "attempt",
        ])
        .stdout,
    );
    assert!(
        mermaid.starts_with("flowchart TD\n  n0[\"Sequence\"]"),
        "{mermaid}"
    );
}

#[test]
fn the_shipped_schema_is_the_generated_one() {
    let out = run(&["schema"]);
    assert!(out.status.success());
    let generated: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let shipped_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("trees/rosie.schema.json");
    let shipped: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&shipped_path).unwrap()).unwrap();
    assert!(
        generated == shipped,
        "trees/rosie.schema.json is stale: run `cargo run -- schema > trees/rosie.schema.json`"
    );
    let kinds = &generated["definitions"]["node"]["anyOf"][1]["properties"];
    for k in [
        "Sequence",
        "ReactiveSequence",
        "Parallel",
        "RetryUntilSuccessful",
        "SubTree",
        // The robot skills: in the schema without a robot.
        "ClearView",
        "LookAt",
        "Perceive",
        "SelectTarget",
        "PlanGrasp",
        "Approach",
        "Retreat",
        "AddContactObstacle",
        "Pinch",
        "LiftCheck",
        "Drop",
    ] {
        assert!(kinds.get(k).is_some(), "{k} missing from the schema");
    }
}

#[test]
fn run_finishes_the_demo_with_its_doubles() {
    let out = run(&[
        "run",
        "trees/demo.yaml",
        "--doubles",
        "trees/demo.doubles.yaml",
        "--print-blackboard",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(stdout.contains("demo: success after"), "{stdout}");
    assert!(
        stdout.contains("\"demo:placed_at\": [\n    0.5,\n    -0.3,\n    0.9\n  ]"),
        "{stdout}"
    );
}

#[test]
fn run_reports_a_failure_with_the_transitions_that_led_to_it() {
    let doubles = temp_file(
        "fail.doubles.yaml",
        "doubles:\n  - match: \"**/approach\"\n    statuses: [failure]\n    delay_ms: 5\n",
    );
    let out = run(&[
        "run",
        "trees/demo.yaml",
        "--doubles",
        doubles.to_str().unwrap(),
        "--set",
        "attempts=2",
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(stdout.contains("demo: failure after"), "{stdout}");
    assert!(
        stdout.contains("demo/mission/pick  running -> failure"),
        "{stdout}"
    );
}

#[test]
fn run_rejects_bad_inputs_clearly() {
    let out = run(&["run", "trees/demo.yaml", "--set", "atempts=2"]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("input `atempts` is not a key of tree `demo`; did you mean `attempts`?"),
        "{err}"
    );
    let out = run(&["run", "trees/demo.yaml", "--set", "attempts"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("expected KEY=VALUE"));
}

#[test]
fn ctrl_c_halts_the_tree_and_exits_130() {
    let tree = temp_file(
        "long.yaml",
        "trees:\n  main:\n    root:\n      Sequence:\n        - Sleep: { msec: 60000, name: long }\n        - AlwaysSuccess\n",
    );
    let mut child = rosie()
        .args(["run", "--backend", "none", tree.to_str().unwrap(), "-v"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the tree runs (its first transition is logged), then interrupt it.
    let mut stderr = child.stderr.take().unwrap();
    let mut seen = Vec::new();
    let mut buf = [0u8; 4096];
    use std::io::Read;
    while !text(&seen).contains("idle -> running") {
        let n = stderr.read(&mut buf).unwrap();
        assert!(n > 0, "rosie ended early: {}", text(&seen));
        seen.extend_from_slice(&buf[..n]);
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let status = child.wait().unwrap();
    let mut rest = String::new();
    stderr.read_to_string(&mut rest).unwrap();
    assert_eq!(status.code(), Some(130), "{rest}");
    assert!(
        rest.contains("main/Sequence/long running -> idle"),
        "{rest}"
    );
}

#[test]
fn a_simulated_frame_saved_by_rosie_sim_is_perceived_by_rosie_perceive() {
    let dir = std::env::temp_dir().join(format!("rosie-cli-perceive-{}", std::process::id()));
    let out = run(&[
        "sim",
        "frame",
        "--object",
        "can_of_peas",
        "--format",
        "pcd",
        "--out",
        dir.to_str().unwrap(),
        "--name",
        "peas",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let cloud = dir.join("peas.pcd");
    let clusters = dir.join("clusters.ply");
    // The camera pose comes from the file's VIEWPOINT, written by the simulator.
    let out = run(&[
        "perceive",
        cloud.to_str().unwrap(),
        "--clusters",
        clusters.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let result: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let objects = result["objects"].as_array().unwrap();
    assert_eq!(objects.len(), 1, "{result}");
    let mean: Vec<f64> = objects[0]["mean"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    // The default scene puts the can at (0.62, -0.05) on the table; the camera mount is off by
    // about a degree, which moves the estimate by a centimetre or two.
    assert!(
        (mean[0] - 0.62).abs() < 0.04 && (mean[1] + 0.05).abs() < 0.04,
        "{mean:?}"
    );
    assert!(std::fs::metadata(&clusters).unwrap().len() > 0);
    let broken = temp_file("broken.pcd", "VERSION 0.7\nFIELDS x y\nWIDTH 2\n");
    let out = run(&[
        "perceive",
        broken.to_str().unwrap(),
        "--pan-tilt",
        "0",
        "0.9",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("broken.pcd"),
        "{}",
        text(&out.stderr)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_negative_count_given_through_a_key_is_a_located_error_not_an_endless_retry() {
    let f = temp_file(
        "count.yaml",
        "trees:\n  main:\n    blackboard: { n: 2 }\n    root:\n      RetryUntilSuccessful: { num_attempts: \"{n}\", child: AlwaysFailure }\n",
    );
    let out = run(&["run", f.to_str().unwrap(), "--set", "n=-5"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("--set:1:1: value of `n` is not a Count: `-5` is not a count"),
        "{}",
        text(&out.stderr)
    );
    let out = run(&["run", f.to_str().unwrap(), "--set", "n=2"]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "two failed attempts fail the tree"
    );
}

/// `rosie validate` and `rosie show` agree: no file of the tests' corpus validates and then fails
/// the checks `run` makes before it builds (`show` checks the main tree as `run` does, without
/// building a node; that a checked tree also builds is `executive/tests/engine/corpus.rs`).
#[test]
fn validate_and_show_agree_on_every_corpus_file() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus/trees");
    let mut checked = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let file = path.to_str().unwrap();
        let validated = run(&["validate", file]).status.success();
        let shown = run(&["show", file]);
        let no_main = text(&shown.stderr).contains("no main tree");
        if validated && !no_main {
            assert!(
                shown.status.success(),
                "{file} validates but does not build: {}",
                text(&shown.stderr)
            );
        }
        checked += 1;
    }
    assert!(checked >= 20);
}

#[test]
fn run_on_the_simulated_robot_takes_robot_time_and_stamps_the_log_with_it() {
    let tree = temp_file(
        "wait.yaml",
        "trees:\n  main:\n    root:\n      Sequence:\n        - Delay:\n            delay_msec: 30000\n            child: { AlwaysSuccess: {} }\n        - AlwaysSuccess: {}\n",
    );
    let out = run(&[
        "run",
        "--backend",
        "sim",
        "--seed",
        "4",
        tree.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("main: success"),
        "{}",
        text(&out.stdout)
    );
    // 30 s on the simulator's clock, whatever the wall clock took: the log says robot time.
    let log = text(&out.stderr);
    assert!(
        log.lines()
            .any(|l| l.contains("30.000s") && l.contains("tree finished: success")),
        "{log}"
    );
    let scene = run(&[
        "run",
        "--backend",
        "none",
        "--scene",
        "sim/scenes/cup.yaml",
        tree.to_str().unwrap(),
    ]);
    assert_eq!(
        scene.status.code(),
        Some(2),
        "a scene without the simulator"
    );
    assert!(text(&scene.stderr).contains("`--scene` is for `--backend sim`"));
    let seed = run(&[
        "run",
        "--backend",
        "none",
        "--seed",
        "3",
        tree.to_str().unwrap(),
    ]);
    assert_eq!(seed.status.code(), Some(2), "a seed without the simulator");
    assert!(text(&seed.stderr).contains("`--seed` is for `--backend sim`"));
    let missing = run(&[
        "run",
        "--backend",
        "sim",
        "--scene",
        "no/such/scene.yaml",
        tree.to_str().unwrap(),
    ]);
    assert_eq!(missing.status.code(), Some(1));
    assert!(
        text(&missing.stderr).contains("no/such/scene.yaml"),
        "{}",
        text(&missing.stderr)
    );
}
