//! The shipped mission trees on the simulated robot, end to end, through the `rosie` binary as a
//! user runs them: each with every noise and error model of its scene on, judged by its exit
//! status and the account `rosie run` prints (what the skills did, and why each failure).
//!
//! The scenes are in `sim/scenes/`; each test says what its scene makes happen. A run that hangs
//! is killed after `PATIENCE` and the test fails.

use std::path::Path;

#[path = "support/run.rs"]
mod run;
use run::{PATIENCE, rosie};
use std::io::Read;

/// Runs `tree` on `scene` with `seed`; the exit status must be `expect_success`'s. Returns what it
/// printed, stdout then stderr.
fn mission(tree: &str, scene: &str, seed: u64, expect_success: bool) -> String {
    assert!(
        Path::new(env!("CARGO_MANIFEST_DIR")).join(scene).exists(),
        "{scene}"
    );
    let seed = seed.to_string();
    let args = ["run", tree, "--scene", scene, "--seed", &seed];
    let out = rosie(&args);
    let text = format!(
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        out.status.success(),
        expect_success,
        "`rosie {}` exited {:?}:\n{text}",
        args.join(" "),
        out.status.code()
    );
    text
}

/// The run count of `kind` in the account.
fn runs(text: &str, kind: &str) -> usize {
    text.lines()
        .find_map(|l| {
            let l = l.trim_start();
            let rest = l.strip_prefix(kind)?.trim_start();
            rest.split_whitespace()
                .next()?
                .strip_suffix("run(s)")
                .or(Some(""))?;
            rest.split(' ').next()?.parse().ok()
        })
        .unwrap_or(0)
}

#[test]
fn pick_and_place_picks_the_cup_and_drops_it() {
    let text = mission("trees/pick_and_place.yaml", "sim/scenes/cup.yaml", 1, true);
    assert!(text.contains("pick_and_place: success"), "{text}");
    for kind in [
        "ClearView",
        "Perceive",
        "PlanGrasp",
        "Approach",
        "Pinch",
        "LiftCheck",
        "Drop",
    ] {
        assert!(runs(&text, kind) >= 1, "{kind} never ran:\n{text}");
    }
}

#[test]
fn a_touch_from_a_miscalibrated_camera_is_backed_off_planned_around_and_grasped() {
    // The camera's mount is off by 2 degrees: the can is seen centimetres from where it is.
    let text = mission(
        "trees/pick_and_place.yaml",
        "sim/scenes/miscalibrated_can.yaml",
        1,
        true,
    );
    assert!(text.contains("touched something at"), "{text}");
    assert!(runs(&text, "Retreat") >= 1, "{text}");
    assert!(runs(&text, "AddContactObstacle") >= 1, "{text}");
    assert!(
        text.contains("PlanGrasp: ") && text.contains("1 contact(s)"),
        "{text}"
    );
    assert!(text.contains("LiftCheck: held"), "{text}");
}

#[test]
fn a_slipping_grasp_is_caught_by_the_lift_check_and_retried_from_a_fresh_look() {
    // The block is described in the scene file, in no library: heavy and slippery, it slides out
    // of the first 10 N pinch; the mission looks again and pinches with 20 N.
    let text = mission(
        "trees/pick_and_place.yaml",
        "sim/scenes/heavy_block.yaml",
        2,
        true,
    );
    assert!(
        text.contains("LiftCheck: the object left the hand"),
        "{text}"
    );
    assert!(text.contains("Pinch: 20 N pinch settled"), "{text}");
    assert!(text.contains("LiftCheck: held"), "{text}");
    assert!(runs(&text, "Perceive") >= 2, "{text}");
}

#[test]
fn transport_carries_the_box_past_the_obstacles() {
    let text = mission("trees/transport.yaml", "sim/scenes/transport.yaml", 1, true);
    assert!(
        text.contains("Drop: let go at (0.60, 0.22, 1.00) m"),
        "{text}"
    );
}

#[test]
fn clear_table_takes_every_object_off_the_table() {
    let text = mission(
        "trees/clear_table.yaml",
        "sim/scenes/three_objects.yaml",
        1,
        true,
    );
    assert!(runs(&text, "Drop") >= 3, "{text}");
    assert!(text.contains("clear_table: success"), "{text}");
}

#[test]
fn a_mission_on_an_empty_table_fails_and_says_why() {
    // The bare table: nothing to pick. Non-zero exit, and the account names the reason.
    let text = mission(
        "trees/pick_and_place.yaml",
        "sim/scenes/empty.yaml",
        1,
        false,
    );
    assert!(text.contains("Perceive: no object on the table"), "{text}");
}

#[test]
fn an_experiment_in_shards_merges_to_the_whole_run_and_repeats_exactly() {
    let dir = std::env::temp_dir().join(format!("rosie-shards-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let out = |name: &str| dir.join(name).to_str().expect("utf-8 path").to_string();
    let run = |extra: &[&str], file: &str| {
        let mut args = vec![
            "experiment",
            "table1",
            "--objects",
            "coffee_filters_small",
            "--seed",
            "7",
            "--out",
        ];
        let path = out(file);
        args.push(&path);
        args.extend_from_slice(extra);
        let o = rosie(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).to_string()
    };
    let whole = run(&[], "whole.jsonl");
    run(&["--shard", "0/2"], "a.jsonl");
    run(&["--shard", "1/2"], "b.jsonl");
    // Every line but its CPU time and where its mission log went: the same seeds give the same
    // trials, wherever they ran.
    let lines = |file: &str| -> Vec<serde_json::Value> {
        let text = std::fs::read_to_string(out(file)).expect("results");
        text.lines()
            .map(|l| {
                let mut v: serde_json::Value = serde_json::from_str(l).expect("a JSON line");
                let record = v.as_object_mut().expect("a record");
                record.remove("cpu_s");
                assert!(record.remove("log").is_some(), "each trial's log is named");
                v
            })
            .collect()
    };
    let mut shards = lines("a.jsonl");
    shards.extend(lines("b.jsonl"));
    shards.sort_by_key(|v| v["index"].as_u64());
    assert_eq!(lines("whole.jsonl").len(), 2);
    assert_eq!(shards, lines("whole.jsonl"));
    let merged = rosie(&["experiment", "merge", &out("a.jsonl"), &out("b.jsonl")]);
    assert!(merged.status.success());
    let table = |t: &str| {
        t.lines()
            .find(|l| l.starts_with("coffee_filters_small"))
            .map(str::to_string)
    };
    assert_eq!(
        table(&String::from_utf8_lossy(&merged.stdout)),
        table(&whole)
    );
    assert!(
        table(&whole).is_some_and(|l| l.contains("2/2") && l.contains("/2 ")),
        "{whole}"
    );
}

/// Ctrl-C while the arm approaches the cup: the tree halts the approach, which holds the arm, the
/// run waits for that cleanup, says it halted and exits 130. (`skills/tests/mission_halt.rs`
/// watches the arm's commands brake from the next cycle.)
#[cfg(unix)]
#[test]
fn ctrl_c_during_the_approach_halts_the_mission_and_exits_130() {
    use std::io::{BufRead, BufReader};
    let mut child = run::command(&[
        "run",
        "trees/pick_and_place.yaml",
        "--scene",
        "sim/scenes/cup.yaml",
        "-v",
    ])
    .spawn()
    .expect("start rosie");
    let pid = i32::try_from(child.id()).expect("a pid");
    let stderr = child.stderr.take().expect("stderr");
    let mut stdout = child.stdout.take().expect("stdout");
    let log = std::thread::spawn(move || {
        let mut seen = Vec::new();
        let mut signalled = false;
        for line in BufReader::new(stderr).lines() {
            let Ok(line) = line else { break };
            if !signalled && line.contains(":Approach idle -> running") {
                // SAFETY: `pid` is the child this test started and has not reaped.
                assert_eq!(unsafe { libc::kill(pid, libc::SIGINT) }, 0, "kill failed");
                signalled = true;
            }
            seen.push(line);
        }
        (signalled, seen)
    });
    let Some(status) = run::exit_within(&mut child, PATIENCE) else {
        let _ = child.kill();
        panic!("rosie did not stop");
    };
    let (signalled, lines) = log.join().expect("log reader");
    let mut out = String::new();
    stdout.read_to_string(&mut out).expect("stdout");
    assert!(
        signalled,
        "the approach never started:\n{}",
        lines.join("\n")
    );
    assert_eq!(status.code(), Some(130), "{out}\n{}", lines.join("\n"));
    assert!(out.contains("pick_and_place: halted"), "{out}");
    // The approach's cleanup ran (it held the arm) before the run ended: the halt reached it
    // while it was running, and nothing ran after it.
    let halted_at = lines
        .iter()
        .position(|l| l.contains(":Approach running -> idle"))
        .unwrap_or_else(|| panic!("the approach was not halted:\n{}", lines.join("\n")));
    assert!(
        !lines[halted_at..]
            .iter()
            .any(|l| l.contains("Pinch idle -> running")),
        "{}",
        lines.join("\n")
    );
}

/// `--set` and `--force` reach every trial's tree: a value the tree refuses shows in the trial's
/// reason; a force the hand cannot give is refused before any trial runs.
#[test]
fn an_experiment_passes_its_settings_to_every_trial() {
    let dir = std::env::temp_dir().join(format!("rosie-settings-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let out = dir.join("set.jsonl");
    let o = rosie(&[
        "experiment",
        "table1",
        "--objects",
        "soup_box",
        "--shard",
        "0/4",
        "--set",
        "relevance=bogus",
        "--out",
        out.to_str().expect("utf-8 path"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).expect("results");
    assert!(text.contains("relevance `bogus`"), "{text}");
    // An invalid force is refused before any trial runs.
    let o = rosie(&[
        "experiment",
        "table1",
        "--force",
        "40",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
}
