//! Every `rosie run` records a mission log, read back here with the `mcap` crate's reader and
//! Foxglove's message types (not the recorder's own code): every channel present, the schemas
//! Foxglove's, one message of each decoded; and a run killed with SIGKILL mid-mission leaves a
//! file that `rosie log recover` turns into a valid one, missing at most the last second.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use foxglove::Decode;
use foxglove::messages::{FrameTransform, Log, PointCloud, SceneUpdate};

fn rosie(args: &[&str], log_dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rosie"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("RUST_LOG")
        .env("ROSIE_LOG_DIR", log_dir)
        .stdin(Stdio::null())
        .output()
        .expect("run rosie")
}

fn only_file(dir: &Path) -> PathBuf {
    let files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
        .collect();
    assert_eq!(files.len(), 1, "{files:?}");
    files[0].clone()
}

#[test]
fn a_simulated_mission_is_recorded_with_foxglove_schemas() {
    let dir = tempfile::tempdir().unwrap();
    let out = rosie(
        &[
            "run",
            "trees/pick_and_place.yaml",
            "--scene",
            "sim/scenes/cup.yaml",
            "--seed",
            "3",
        ],
        dir.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let path = only_file(dir.path());
    let bytes = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    let stats = summary.stats.as_ref().expect("statistics");
    let mut schemas = BTreeMap::new();
    let mut counts = BTreeMap::new();
    for c in summary.channels.values() {
        schemas.insert(
            c.topic.clone(),
            c.schema
                .as_ref()
                .map(|s| s.name.clone())
                .unwrap_or_default(),
        );
        counts.insert(
            c.topic.clone(),
            stats
                .channel_message_counts
                .get(&c.id)
                .copied()
                .unwrap_or(0),
        );
    }
    let expected = [
        ("/arm/state", "rosie.ArmState"),
        ("/hand/torques", "rosie.FingerTorques"),
        ("/camera/points", "foxglove.PointCloud"),
        ("/perception/scene", "foxglove.SceneUpdate"),
        ("/grasp/scene", "foxglove.SceneUpdate"),
        ("/tf", "foxglove.FrameTransform"),
        ("/perception/result", "rosie.PerceptionResult"),
        ("/grasp/planning", "rosie.GraspPlanning"),
        ("/head/state", "rosie.HeadState"),
        ("/log", "foxglove.Log"),
        ("/tree/structure", "rosie.TreeStructure"),
        ("/tree/transitions", "rosie.Transition"),
        ("/tree/writes", "rosie.BlackboardWrite"),
        ("/tree/notices", "rosie.Notice"),
        ("/tree/outcome", "rosie.Outcome"),
    ];
    for (topic, schema) in expected {
        assert_eq!(
            schemas.get(topic).map(String::as_str),
            Some(schema),
            "{topic}"
        );
        if topic != "/tree/notices" {
            assert!(counts[topic] > 0, "{topic}: no message");
        }
    }
    // 500 Hz: one arm sample per 2 ms cycle of the mission's robot time.
    let span_s = (stats.message_end_time - stats.message_start_time) as f64 * 1e-9;
    let arm = counts["/arm/state"] as f64;
    assert!(
        arm > 0.9 * 500.0 * (span_s - 1.0),
        "{arm} samples in {span_s} s"
    );

    // One message of each channel decodes with Foxglove's types or as JSON.
    let mut decoded = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        if decoded.contains_key(&m.channel.topic) {
            continue;
        }
        let what = match m.channel.schema.as_ref().unwrap().name.as_str() {
            "foxglove.PointCloud" => {
                let p = PointCloud::decode(&m.data[..]).unwrap();
                assert_eq!(p.frame_id, "camera");
                assert_eq!(p.point_stride, 20);
                assert_eq!(p.data.len() % 20, 0);
                assert!(p.data.len() > 20 * 1000, "a frame of points");
                format!("{} points", p.data.len() / 20)
            }
            "foxglove.SceneUpdate" => {
                let s = SceneUpdate::decode(&m.data[..]).unwrap();
                assert!(!s.entities.is_empty());
                assert!(s.entities.iter().all(|e| e.frame_id == "robot_base"));
                format!("{} entities", s.entities.len())
            }
            "foxglove.FrameTransform" => {
                let t = FrameTransform::decode(&m.data[..]).unwrap();
                assert_eq!(t.parent_frame_id, "robot_base");
                t.child_frame_id
            }
            "foxglove.Log" => Log::decode(&m.data[..]).unwrap().message,
            _ => {
                assert_eq!(m.channel.message_encoding, "json");
                let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
                v.to_string()
            }
        };
        decoded.insert(m.channel.topic.clone(), what);
    }
    for (topic, _) in expected {
        if topic != "/tree/notices" {
            assert!(decoded.contains_key(topic), "{topic}");
        }
    }
    // The tree file and the scene are attached as they were, and the run's settings are there.
    let tree =
        std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("trees/pick_and_place.yaml"))
            .unwrap();
    let index = summary
        .attachment_indexes
        .iter()
        .find(|a| a.name.ends_with("pick_and_place.yaml"))
        .expect("the tree attached");
    let attached = mcap::read::attachment(&bytes, index).unwrap();
    assert_eq!(&attached.data[..], &tree[..]);
    // Every message the run published is in the file: per channel, what the writer counted as
    // published equals what the file holds, and none was dropped.
    let recording = summary
        .metadata_indexes
        .iter()
        .map(|i| mcap::read::metadata(&bytes, i).unwrap())
        .find(|m| m.name == "rosie.recording")
        .expect("the recording's counts");
    for (topic, n) in &counts {
        assert_eq!(
            recording.metadata[&format!("published {topic}")],
            n.to_string(),
            "{topic}"
        );
        assert_eq!(
            recording.metadata[&format!("dropped {topic}")],
            "0",
            "{topic}"
        );
    }
    let info = rosie(&["log", "info", path.to_str().unwrap()], dir.path());
    let text = String::from_utf8_lossy(&info.stdout);
    assert!(info.status.success(), "{text}");
    assert!(
        text.contains("seed=3") && text.contains("status=success"),
        "{text}"
    );
    assert!(text.contains("dropped by the writer: 0"), "{text}");

    // The 3-D scene at 3 s as a picture: a 960 x 720 PNG of what was seen and chosen.
    let png = dir.path().join("scene.png");
    let render = rosie(
        &[
            "log",
            "render",
            path.to_str().unwrap(),
            "--at",
            "3",
            png.to_str().unwrap(),
        ],
        dir.path(),
    );
    let said = String::from_utf8_lossy(&render.stdout);
    assert!(render.status.success(), "{said}");
    assert!(
        said.contains("1 Gaussians") && said.contains("chosen hand"),
        "{said}"
    );
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(u32::from_be_bytes(bytes[16..20].try_into().unwrap()), 960);
    assert_eq!(u32::from_be_bytes(bytes[20..24].try_into().unwrap()), 720);

    // Replayed with the same code, perception and planning give what the run recorded; with a
    // stricter confidence threshold, perception differs and says how.
    let replay = rosie(&["replay", path.to_str().unwrap()], dir.path());
    let text = String::from_utf8_lossy(&replay.stdout);
    assert!(replay.status.success(), "{text}");
    let last = text.lines().last().unwrap_or_default();
    assert!(last.ends_with(", 0 differ"), "{text}");
    assert!(
        !last.starts_with("0 frame") && !last.contains("; 0 plan"),
        "{text}"
    );
    assert!(
        text.contains("perception: same") && text.contains("plan: same"),
        "{text}"
    );
    let strict = dir.path().join("strict.yaml");
    std::fs::write(&strict, "min_confidence: 0.9\n").unwrap();
    let replay = rosie(
        &[
            "replay",
            path.to_str().unwrap(),
            "--perception",
            strict.to_str().unwrap(),
        ],
        dir.path(),
    );
    let text = String::from_utf8_lossy(&replay.stdout);
    assert!(text.contains("perception: DIFFERS"), "{text}");
}

/// A tree that runs for as long as it is let, in real time: a transition every 20 ms.
const FOREVER: &str = "trees:\n  main:\n    root:\n      Repeat:\n        num_cycles: -1\n        child: { Sleep: { msec: 20 } }\n";

/// `rosie run` of [`FOREVER`] in real time, its logs into `logs`.
fn run_forever(dir: &Path, logs: &Path) -> std::process::Child {
    let tree = dir.join("forever.yaml");
    std::fs::write(&tree, FOREVER).unwrap();
    Command::new(env!("CARGO_BIN_EXE_rosie"))
        .args(["run", tree.to_str().unwrap(), "--backend", "none"])
        .env_remove("RUST_LOG")
        .env("ROSIE_LOG_DIR", logs)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

/// Until a file appears in `logs` (at most 30 s).
fn wait_for_a_log(logs: &Path) {
    let spawned = Instant::now();
    while std::fs::read_dir(logs).map_or(true, |mut d| d.next().is_none()) {
        assert!(
            spawned.elapsed() < Duration::from_secs(30),
            "no log appeared"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[cfg(unix)]
#[test]
fn a_killed_run_is_recovered_but_for_its_last_second() {
    let dir = tempfile::tempdir().unwrap();
    let logs = dir.path().join("logs");
    let mut child = run_forever(dir.path(), &logs);
    // The log's clock starts when the file is made: time the run from there.
    wait_for_a_log(&logs);
    let started = Instant::now();
    std::thread::sleep(Duration::from_millis(3000));
    let ran = started.elapsed();
    child.kill().unwrap(); // SIGKILL: no handler runs, nothing is finished.
    child.wait().unwrap();
    let cut = only_file(&logs);
    let info = rosie(&["log", "info", cut.to_str().unwrap()], dir.path());
    assert!(!info.status.success());
    assert!(
        String::from_utf8_lossy(&info.stderr).contains("rosie log recover"),
        "{}",
        String::from_utf8_lossy(&info.stderr)
    );
    let fixed = dir.path().join("fixed.mcap");
    let r = rosie(
        &[
            "log",
            "recover",
            cut.to_str().unwrap(),
            "--out",
            fixed.to_str().unwrap(),
        ],
        dir.path(),
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let bytes = std::fs::read(&fixed).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a valid file");
    let stats = summary.stats.unwrap();
    // The run's first message is the tree's structure, at its clock's zero; its last recovered
    // transition is less than a second before the kill (the process's start-up, before its
    // clock began, counts against the run, not the log).
    let times: Vec<u64> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic == "/tree/transitions")
        .map(|m| m.log_time)
        .collect();
    assert!(!times.is_empty());
    let covered = Duration::from_nanos(stats.message_end_time - stats.message_start_time);
    assert!(
        covered + Duration::from_secs(1) >= ran,
        "the recovered log covers {covered:?} of a run killed after {ran:?}"
    );
}

/// A mission that fails (nothing on the table) is explained from its log: the failing leaf, its
/// error, the values it wrote, and the chain down from the root; the timeline marks the failures
/// and `log tree --at` gives every node's status.
#[test]
fn a_failed_mission_is_explained_from_its_log() {
    let dir = tempfile::tempdir().unwrap();
    let out = rosie(
        &[
            "run",
            "trees/pick_and_place.yaml",
            "--scene",
            "sim/scenes/empty.yaml",
        ],
        dir.path(),
    );
    assert!(!out.status.success());
    let file = only_file(dir.path());
    let file = file.to_str().unwrap();
    let explain = rosie(&["log", "explain", file], dir.path());
    let text = String::from_utf8_lossy(&explain.stdout);
    assert!(explain.status.success(), "{text}");
    let first = text.lines().next().unwrap_or_default();
    assert!(first.contains("Perceive (Perceive) failed at"), "{text}");
    assert!(
        text.contains("because: Perceive: no object on the table"),
        "{text}"
    );
    assert!(text.contains("view = {"), "{text}");
    assert!(text.contains("the chain, from the root down:"), "{text}");
    let timeline = rosie(&["log", "timeline", file], dir.path());
    let t = String::from_utf8_lossy(&timeline.stdout);
    assert!(
        t.contains("FAIL ") && t.contains("ERROR ") && t.contains("outcome: failure"),
        "{t}"
    );
    let tree = rosie(&["log", "tree", file, "--at", "0.02"], dir.path());
    let t = String::from_utf8_lossy(&tree.stdout);
    assert!(t.contains("2:Perceive (Perceive)  running"), "{t}");
}

/// Whatever file `rosie log` is pointed at, it says what is wrong and exits 1.
#[test]
fn log_commands_refuse_files_that_are_not_logs() {
    let dir = tempfile::tempdir().unwrap();
    let junk = dir.path().join("junk.mcap");
    std::fs::write(
        &junk,
        b"\x89MCAP0\r\n\x06\xff\xff\xff\xff\xff\xff\xff\x7fgarbage",
    )
    .unwrap();
    let missing = dir.path().join("missing.mcap");
    for file in [&junk, &missing] {
        for cmd in [
            &["log", "info"][..],
            &["log", "timeline"],
            &["log", "explain"],
        ] {
            let mut args = cmd.to_vec();
            args.push(file.to_str().unwrap());
            let out = rosie(&args, dir.path());
            assert_eq!(out.status.code(), Some(1), "{args:?}");
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(err.starts_with("error: "), "{args:?}: {err}");
            assert!(!err.contains("panicked"), "{err}");
        }
    }
}

/// Ctrl-C halts the tree and the log is finished cleanly: a summary, the outcome `halted` with
/// the signal, nothing to recover.
#[cfg(unix)]
#[test]
fn ctrl_c_finishes_the_log_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let logs = dir.path().join("logs");
    let mut child = run_forever(dir.path(), &logs);
    wait_for_a_log(&logs);
    std::thread::sleep(Duration::from_millis(500));
    let pid = i32::try_from(child.id()).unwrap();
    // SAFETY: `kill` with a valid pid and signal number has no memory effects.
    assert_eq!(unsafe { libc::kill(pid, libc::SIGINT) }, 0);
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    let file = only_file(&logs);
    let info = rosie(&["log", "info", file.to_str().unwrap()], dir.path());
    let text = String::from_utf8_lossy(&info.stdout);
    assert!(info.status.success(), "{text}");
    assert!(
        text.contains("status=halted") && text.contains("signal=SIGINT"),
        "{text}"
    );
}

/// The transitions in a simulated mission's log are exactly the console observer's, in order:
/// `-v` prints each one as it happens (`path from -> to`), the log records the same run.
#[test]
fn the_logged_transitions_are_the_observers_sequence() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_rosie"))
        .args([
            "run",
            "trees/pick_and_place.yaml",
            "--scene",
            "sim/scenes/cup.yaml",
            "-v",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("RUST_LOG")
        .env("NO_COLOR", "1")
        .env("ROSIE_LOG_DIR", dir.path())
        .output()
        .unwrap();
    assert!(out.status.success());
    // Without colour codes, should any be left.
    let plain: String = {
        let text = String::from_utf8_lossy(&out.stderr);
        let mut s = String::with_capacity(text.len());
        let mut chars = text.chars();
        while let Some(c) = chars.next() {
            if c == '\u{1b}' {
                for d in chars.by_ref() {
                    if d.is_ascii_alphabetic() {
                        break;
                    }
                }
            } else {
                s.push(c);
            }
        }
        s
    };
    let printed: Vec<String> = plain
        .lines()
        .filter(|l| l.contains(" DEBUG ") && l.contains(" -> ") && l.contains(" node="))
        .filter_map(|l| {
            let rest = l.split_once(" DEBUG ")?.1;
            let (left, right) = rest.split_once(" -> ")?;
            let (path, from) = left.rsplit_once(' ')?;
            let to = right.split_whitespace().next()?;
            Some(format!("{path} {from}->{to}"))
        })
        .collect();
    let bytes = std::fs::read(only_file(dir.path())).unwrap();
    let logged: Vec<String> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic == "/tree/transitions")
        .map(|m| {
            let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            format!(
                "{} {}->{}",
                v["path"].as_str().unwrap(),
                v["from"].as_str().unwrap(),
                v["to"].as_str().unwrap()
            )
        })
        .collect();
    assert!(printed.len() > 20, "{plain}");
    assert_eq!(logged, printed);
}
