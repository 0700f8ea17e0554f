//! The real robot's backends end to end, through the `rosie` binary, against simulated peers
//! that speak each device's real protocol on loopback.
//!
//! - `--backend loopback`: the simulator behind FRI, the hand link and the PowerCube bus, in one
//!   process: whole missions, and the faults a link can have.
//! - `rosie peer ...` in processes of their own, a stand-in libmesasr built here, and
//!   `--robot robot.yaml`: `check-hardware` and a tree on the real robot's code path.

#[path = "support/run.rs"]
mod run;

use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use run::rosie;

fn text(out: &Output) -> String {
    format!(
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

fn pick_and_place(backend: &str, extra: &[&str]) -> (Output, String) {
    let mut args = vec![
        "run",
        "trees/pick_and_place.yaml",
        "--scene",
        "sim/scenes/cup.yaml",
        "--backend",
        backend,
        "--no-log",
    ];
    args.extend_from_slice(extra);
    let out = rosie(&args);
    let t = text(&out);
    (out, t)
}

/// The robot time (s) of the first log line containing `needle`.
fn time_of(text: &str, needle: &str) -> Option<f64> {
    let line = text.lines().find(|l| l.contains(needle))?;
    line.split_whitespace()
        .next()?
        .trim_end_matches('s')
        .parse()
        .ok()
}

#[test]
fn a_pick_and_place_over_the_real_protocols_succeeds_as_in_the_simulator() {
    let (sim, sim_text) = pick_and_place("sim", &[]);
    assert!(sim.status.success(), "{sim_text}");
    let (lb, lb_text) = pick_and_place("loopback", &[]);
    assert!(lb.status.success(), "{lb_text}");
    assert!(lb_text.contains("pick_and_place: success"), "{lb_text}");
    // The same skills ran once each, and nothing on the links went wrong.
    for skill in [
        "LookAt",
        "Perceive",
        "PlanGrasp",
        "Approach",
        "Pinch",
        "LiftCheck",
        "Drop",
    ] {
        let once = format!("{skill:<20} 1 run(s)");
        assert!(sim_text.contains(&once), "sim: {skill}\n{sim_text}");
        assert!(lb_text.contains(&once), "loopback: {skill}\n{lb_text}");
    }
    assert!(lb_text.contains("loopback: FRI in CMD mode"), "{lb_text}");
    assert!(lb_text.contains(" 0 lost (longest run 0)"), "{lb_text}");
    assert!(!lb_text.contains("WARN"), "{lb_text}");
}

#[test]
fn five_percent_fri_loss_each_way_is_ridden_through() {
    let (out, t) = pick_and_place("loopback", &["--fri-loss", "0.05"]);
    assert!(out.status.success(), "{t}");
    let line = t
        .lines()
        .find(|l| l.contains("FRI link over the run"))
        .expect(&t);
    let lost: u64 = line
        .split(" measurements, ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .expect(line);
    assert!(lost > 100, "{line}");
    assert!(!t.contains("FRI remote stopping the arm"), "{t}");
    assert!(!t.contains("faulted"), "{t}");
}

#[test]
fn twenty_fri_losses_in_a_row_stop_the_arm_and_fail_the_skill_with_the_reason() {
    let (out, t) = pick_and_place("loopback", &["--fault", "fri-lose=20@4s"]);
    // The skill that was moving the arm fails, saying why; the tree then recovers the arm and
    // carries on (its retries are the tree's business).
    let failed = t
        .lines()
        .find(|l| l.contains("Approach failed"))
        .unwrap_or_else(|| panic!("{t}"));
    assert!(
        failed.contains("20 FRI measurement datagrams lost in a row"),
        "{failed}"
    );
    assert!(t.contains("FRI remote stopping the arm"), "{t}");
    // Stopped by braking within the limits: neither side reports a limit.
    assert!(!t.contains("outside the limit"), "{t}");
    // Recovered (command mode entered again once the link was PERFECT) and finished.
    assert!(out.status.success(), "{t}");
}

#[test]
fn an_unacceptable_fri_quality_leaves_command_mode_and_keeps_it_left() {
    let (out, t) = pick_and_place("loopback", &["--fault", "fri-quality=UNACCEPTABLE@4s"]);
    assert!(!out.status.success(), "{t}");
    assert!(
        t.contains("FRI link quality fell to UNACCEPTABLE in command mode"),
        "{t}"
    );
    // Entering again needs PERFECT: every recovery is refused, with the reason.
    assert!(t.contains("did not enter command mode"), "{t}");
    assert!(t.contains("quality UNACCEPTABLE"), "{t}");
}

#[test]
fn a_pan_tilt_that_stops_answering_fails_the_look_within_its_timeout() {
    let (out, t) = pick_and_place("loopback", &["--fault", "pan-tilt-silent@0s"]);
    assert!(!out.status.success(), "{t}");
    let line = t
        .lines()
        .find(|l| l.contains("LookAt failed: turning the head:"))
        .unwrap_or_else(|| panic!("{t}"));
    // The driver's answer timeout (500 ms of wall time in loopback) or LookAt's own (10 s of
    // robot time, which runs faster than the wall while the simulation steps on), whichever
    // comes first.
    assert!(
        line.contains("pan-tilt: timed out after 500ms waiting for an answer from the pan module")
            || line.contains("not there after 10.0 s"),
        "{line}"
    );
    // LookAt starts as ClearView, the step before it, reports the view clear.
    let at = time_of(&t, "LookAt failed").expect(&t);
    let started = time_of(&t, "ClearView: arm and hand out of the camera's view").expect(&t);
    assert!(
        at - started <= 10.05,
        "failed {at} s, LookAt began at {started} s\n{t}"
    );
}

#[test]
fn fault_options_are_checked() {
    for (args, says) in [
        (vec!["--fault", "fri-lose=x@1s"], "not a count"),
        (vec!["--fault", "fly@1s"], "unknown fault"),
        (vec!["--fault", "fri-lose=3"], "expected WHAT@TIME"),
        (vec!["--fri-loss", "2"], "not a probability"),
    ] {
        let (out, t) = pick_and_place("loopback", &args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {t}");
        assert!(t.contains(says), "{args:?}: {t}");
    }
    let (out, t) = pick_and_place("sim", &["--fault", "fri-lose=3@1s"]);
    assert_eq!(out.status.code(), Some(2), "{t}");
    assert!(t.contains("are for `--backend loopback`"), "{t}");
}

/// A free local port (the test binds, reads and releases it).
fn free_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0")
        .and_then(|s| s.local_addr())
        .expect("a free port")
        .port()
}

/// A `rosie peer ...` process, stopped with SIGINT when dropped.
struct Peer(Child);

impl Peer {
    fn start(args: &[&str]) -> Self {
        let child = Command::new(env!("CARGO_BIN_EXE_rosie"))
            .arg("peer")
            .args(args)
            .args(["--seconds", "120"])
            .env("NO_COLOR", "1")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start a peer");
        Self(child)
    }
}

impl Drop for Peer {
    fn drop(&mut self) {
        // SAFETY: signalling our own child by its pid.
        unsafe {
            libc::kill(self.0.id() as libc::pid_t, libc::SIGINT);
        }
        let end = Instant::now() + Duration::from_secs(10);
        while Instant::now() < end {
            if let Ok(Some(_)) = self.0.try_wait() {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// The stand-in libmesasr (drivers/sr4000/tests/standin), compiled with the system C compiler.
fn standin_library(dir: &Path) -> PathBuf {
    let source =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("drivers/sr4000/tests/standin/mesasr_standin.c");
    let out = dir.join("libmesasr.so");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let status = Command::new(&cc)
        .args(["-shared", "-fPIC", "-O1", "-o"])
        .arg(&out)
        .arg(&source)
        .status()
        .unwrap_or_else(|e| panic!("the C compiler `{cc}` is needed for the stand-in: {e}"));
    assert!(status.success(), "{cc} failed on {}", source.display());
    out
}

fn wait_for(path: &Path) {
    let end = Instant::now() + Duration::from_secs(30);
    while !path.exists() {
        assert!(Instant::now() < end, "{} never appeared", path.display());
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn check_hardware_and_a_tree_on_the_robot_path_against_peer_processes() {
    let dir = tempfile::tempdir().expect("temp dir");
    let library = standin_library(dir.path());
    let (arm, krc, hand) = (free_port(), free_port(), free_port());
    let link = dir.path().join("pan-tilt");
    let robot = dir.path().join("robot.yaml");
    std::fs::write(
        &robot,
        format!(
            // Wall-clock limits for a loaded CI machine, where a peer process may not be
            // scheduled for a while: wider than the robot's defaults.
            "arm:\n  bind: 127.0.0.1:{arm}\n  controller: 127.0.0.1:{krc}\n  handshake_timeout: 3s\n  \
             silence_timeout: 2s\n\
             hand:\n  controller: 127.0.0.1:{hand}\n  staleness: 2s\n\
             pan_tilt:\n  port: {}\n  answer_timeout: 1s\n\
             camera:\n  address: 192.168.1.42\n  library: {}\n",
            link.display(),
            library.display()
        ),
    )
    .expect("write robot.yaml");
    let robot = robot.to_str().expect("utf-8 path");
    {
        let _fri = Peer::start(&[
            "fri",
            "--remote",
            &format!("127.0.0.1:{arm}"),
            "--bind",
            &format!("127.0.0.1:{krc}"),
            "--lock-step",
        ]);
        let _hand = Peer::start(&["hand", "--bind", &format!("127.0.0.1:{hand}")]);
        let _head = Peer::start(&["pan-tilt", "--link", link.to_str().expect("utf-8")]);
        wait_for(&link);
        let out = rosie(&["check-hardware", robot]);
        let t = text(&out);
        assert!(out.status.success(), "{t}");
        for device in ["arm", "hand", "pan_tilt", "camera"] {
            assert!(
                t.lines()
                    .any(|l| l.starts_with(device) && l.contains("answers:")),
                "{device}\n{t}"
            );
        }
        assert!(
            t.contains("state MON, quality PERFECT, control JNT_IMP, drives on"),
            "{t}"
        );
        assert!(
            t.contains("pan module 12") && t.contains("tilt module 11"),
            "{t}"
        );
        assert!(t.contains("176 x 144"), "{t}");
        // A tree on the real robot's path: FRI into command mode, the head, the camera, the arm.
        let tree = dir.path().join("look.yaml");
        std::fs::write(
            &tree,
            "main: look\ntrees:\n  look:\n    blackboard:\n      obstacles: []\n    root:\n      \
             Sequence:\n        children:\n          - LookAt: { pan: 0.3, tilt: 0.85 }\n          \
             - Perceive: { view: \"{view}\" }\n          - ClearView: { view: \"{view}\", \
             obstacles: \"{obstacles}\" }\n",
        )
        .expect("write the tree");
        let out = rosie(&[
            "run",
            tree.to_str().expect("utf-8"),
            "--robot",
            robot,
            "--no-log",
        ]);
        let t = text(&out);
        assert!(out.status.success(), "{t}");
        assert!(t.contains("LookAt: head at pan 0.30 rad"), "{t}");
        assert!(t.contains("look: success"), "{t}");
    }
    // The peers are gone: every device fails, each saying what it waited for.
    let out = rosie(&["check-hardware", robot]);
    let t = text(&out);
    assert_eq!(out.status.code(), Some(1), "{t}");
    assert!(
        t.contains("arm       FAILED") && t.contains("no FRI measurement datagram"),
        "{t}"
    );
    assert!(t.contains("hand      FAILED"), "{t}");
    assert!(t.contains("pan_tilt  FAILED"), "{t}");
    assert!(
        t.contains("camera    answers"),
        "the stand-in library has no peer: {t}"
    );
}

#[test]
fn a_robot_description_is_checked_with_its_location() {
    let dir = tempfile::tempdir().expect("temp dir");
    let robot = dir.path().join("robot.yaml");
    std::fs::write(
        &robot,
        "arm:\n  bind: 127.0.0.1:49938\n  silence_timout: 100ms\n",
    )
    .expect("write");
    let out = rosie(&["check-hardware", robot.to_str().expect("utf-8")]);
    let t = text(&out);
    assert_eq!(out.status.code(), Some(1), "{t}");
    assert!(t.contains("robot.yaml:3:"), "{t}");
    assert!(t.contains("silence_timout"), "{t}");
    // A mission needs every device, and the controller named.
    std::fs::write(&robot, "arm:\n  bind: 127.0.0.1:0\n").expect("write");
    let out = rosie(&[
        "run",
        "trees/pick_and_place.yaml",
        "--robot",
        robot.to_str().expect("utf-8"),
        "--no-log",
    ]);
    let t = text(&out);
    assert_eq!(out.status.code(), Some(1), "{t}");
    assert!(t.contains("no `camera:` section"), "{t}");
}
