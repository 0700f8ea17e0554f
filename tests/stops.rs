//! Stopping `rosie` from outside: `rosie run` on SIGINT, SIGTERM and SIGHUP halts the tree, waits
//! for every cleanup and exits 130, 143 or 129, even while a loop spins without ever waiting; and
//! every command ends quietly, with exit 0, when the reader closes its stdout.
//!
//! Every wait on the child is bounded: a child that hangs is killed and the test fails.
#![cfg(unix)]

use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long any child may take before it is killed and the test fails.
const PATIENCE: Duration = Duration::from_secs(30);

#[path = "support/run.rs"]
mod run;
use run::exit_within;

/// `rosie` from the checkout, mission logs into the temporary directory, no `RUST_LOG`; each
/// test sets the child's stdio itself.
fn rosie() -> Command {
    run::command(&[])
}

fn temp_file(test: &str, name: &str, contents: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rosie-stops-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, contents).unwrap();
    p
}

/// A `Repeat` forever over an instant action, which re-ticks without ever waiting, beside `arm`,
/// a double whose halt takes `halt_ms`. With `sleep_first`, a `Sleep` comes before both, so the
/// run has waited once before the loop starts.
fn spinning_tree(test: &str, sleep_first: bool, halt_ms: u64) -> (PathBuf, PathBuf) {
    let parallel = "Parallel:\n  - Repeat: { num_cycles: -1, child: AlwaysSuccess }\n  - Sleep: { msec: 3600000, name: arm }\n";
    let root = if sleep_first {
        let indented: String = parallel.lines().map(|l| format!("    {l}\n")).collect();
        format!(
            "Sequence:\n  - Sleep: {{ msec: 100 }}\n  - {}",
            indented.trim_start()
        )
    } else {
        parallel.to_string()
    };
    let root: String = root.lines().map(|l| format!("      {l}\n")).collect();
    let tree = temp_file(
        test,
        "spin.yaml",
        &format!("trees:\n  main:\n    root:\n{root}"),
    );
    let doubles = temp_file(
        test,
        "spin.doubles.yaml",
        &format!(
            "doubles:\n  - match: arm\n    statuses: [running]\n    delay_ms: 50\n    halt_ms: {halt_ms}\n"
        ),
    );
    (tree, doubles)
}

/// `rosie run TREE --doubles DOUBLES`, logging the doubles' own lines only (`-v` would log two
/// transitions per loop iteration), its stdout read to the end.
fn run_with_doubles(tree: &Path, doubles: &Path) -> Running {
    let mut cmd = rosie();
    // Real time: these halts are the engine's, with no robot behind them.
    cmd.args(["run", "--backend", "none"])
        .arg(tree)
        .arg("--doubles")
        .arg(doubles)
        .env("RUST_LOG", "info,rosie_executive::doubles=debug");
    Running::spawn(cmd, Stdout::Read)
}

/// What the test does with the child's stdout.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Stdout {
    /// Reads all of it.
    Read,
    /// Reads one line and closes it, as `| head -1` does.
    CloseAfterOneLine,
    /// Closes it before the child writes anything.
    Close,
}

/// A running `rosie` whose stderr is read line by line as it comes.
struct Running {
    child: Child,
    lines: Receiver<String>,
    stderr: Vec<String>,
    stdout: Option<JoinHandle<String>>,
    started: Instant,
}

impl Running {
    fn spawn(mut cmd: Command, stdout: Stdout) -> Running {
        let mut child = cmd
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("rosie starts");
        let (tx, lines) = channel();
        let err = child.stderr.take().unwrap();
        std::thread::spawn(move || {
            for line in BufReader::new(err).lines() {
                let Ok(line) = line else { break };
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        let out = child.stdout.take().unwrap();
        let stdout = match stdout {
            Stdout::Read => std::thread::spawn(move || {
                let mut s = String::new();
                let _ = BufReader::new(out).read_to_string(&mut s);
                s
            }),
            Stdout::CloseAfterOneLine => std::thread::spawn(move || {
                let mut line = String::new();
                let _ = BufReader::new(out).read_line(&mut line);
                line // and the pipe is closed
            }),
            Stdout::Close => {
                drop(out);
                std::thread::spawn(String::new)
            }
        };
        Running {
            child,
            lines,
            stderr: Vec::new(),
            stdout: Some(stdout),
            started: Instant::now(),
        }
    }

    fn time_left(&self) -> Duration {
        PATIENCE.saturating_sub(self.started.elapsed())
    }

    /// Fails the test, with what the child said, after killing it.
    fn fail(&mut self, why: &str) -> ! {
        let _ = self.child.kill();
        let _ = self.child.wait();
        while let Ok(l) = self.lines.try_recv() {
            self.stderr.push(l);
        }
        panic!("{why}; stderr:\n{}", self.stderr.join("\n"));
    }

    /// Reads stderr until a line contains `needle`.
    fn wait_for(&mut self, needle: &str) {
        loop {
            match self.lines.recv_timeout(self.time_left()) {
                Ok(line) => {
                    let found = line.contains(needle);
                    self.stderr.push(line);
                    if found {
                        return;
                    }
                }
                Err(RecvTimeoutError::Timeout) => {
                    self.fail(&format!("no `{needle}` within {PATIENCE:?}"))
                }
                Err(RecvTimeoutError::Disconnected) => {
                    let _ = self.child.wait();
                    self.fail(&format!("rosie ended without saying `{needle}`"))
                }
            }
        }
    }

    fn signal(&self, signal: libc::c_int) {
        let pid = libc::pid_t::try_from(self.child.id()).unwrap();
        // SAFETY: kill(2) with a pid this test spawned and has not reaped yet.
        assert_eq!(unsafe { libc::kill(pid, signal) }, 0, "kill failed");
    }

    /// Waits for the exit; returns its status, all of stderr and stdout.
    fn finish(mut self) -> (ExitStatus, String, String) {
        let left = self.time_left();
        let Some(status) = exit_within(&mut self.child, left) else {
            self.fail(&format!("rosie did not exit within {PATIENCE:?}"))
        };
        // The child is gone, so both pipes are at their end.
        while let Ok(l) = self.lines.recv_timeout(self.time_left()) {
            self.stderr.push(l);
        }
        let stdout = self.stdout.take().unwrap().join().unwrap();
        (status, self.stderr.join("\n"), stdout)
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        // A failed assertion must not leave a spinning rosie behind.
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Runs the spinning tree, signals it once the loop spins, and checks that the halt waited for
/// the double's cleanup and that the exit code is the signal's.
fn stops_on(test: &str, signal: libc::c_int, name: &str, code: i32, sleep_first: bool) {
    let (tree, doubles) = spinning_tree(test, sleep_first, 300);
    let mut run = run_with_doubles(&tree, &doubles);
    // `arm` starts in the tick the loop starts in: from then on the run never waits again.
    run.wait_for("arm` starts run 1");
    run.signal(signal);
    run.wait_for(&format!("interrupted ({name})"));
    run.wait_for("arm` halted; its cleanup takes 300ms");
    run.wait_for("arm` finished its cleanup after 300ms");
    let (status, stderr, stdout) = run.finish();
    assert_eq!(status.code(), Some(code), "{stderr}");
    assert!(stdout.contains("main: halted"), "{stdout}");
    assert!(!stderr.contains("did not finish within"), "{stderr}");
}

#[test]
fn sigint_halts_a_spinning_loop_waits_for_the_cleanup_and_exits_130() {
    stops_on("int", libc::SIGINT, "SIGINT", 130, false);
    stops_on("int-after-sleep", libc::SIGINT, "SIGINT", 130, true);
}

#[test]
fn sigterm_halts_a_spinning_loop_waits_for_the_cleanup_and_exits_143() {
    stops_on("term", libc::SIGTERM, "SIGTERM", 143, false);
    stops_on("term-after-sleep", libc::SIGTERM, "SIGTERM", 143, true);
}

#[test]
fn sighup_halts_a_spinning_loop_waits_for_the_cleanup_and_exits_129() {
    stops_on("hup", libc::SIGHUP, "SIGHUP", 129, false);
    stops_on("hup-after-sleep", libc::SIGHUP, "SIGHUP", 129, true);
}

#[test]
fn a_second_signal_during_the_cleanup_exits_at_once() {
    // A cleanup of ten minutes: only the second signal can end this run within PATIENCE.
    let (tree, doubles) = spinning_tree("again", false, 600_000);
    let mut run = run_with_doubles(&tree, &doubles);
    run.wait_for("arm` starts run 1");
    run.signal(libc::SIGINT);
    run.wait_for("arm` halted; its cleanup takes 600s");
    run.signal(libc::SIGTERM);
    run.wait_for("interrupted again: exiting without waiting for cleanup");
    let (status, stderr, _) = run.finish();
    assert_eq!(status.code(), Some(143), "{stderr}");
    assert!(!stderr.contains("finished its cleanup"), "{stderr}");
}

/// A tree whose `rosie show` is far larger than a pipe's buffer (64 KiB on Linux), so the
/// command is still writing when the reader goes away.
fn big_tree(test: &str) -> PathBuf {
    let mut text = String::from("trees:\n  main:\n    root:\n      Sequence:\n");
    for i in 0..10_000 {
        text.push_str(&format!(
            "        - AlwaysSuccess: {{ name: step_{i:05}_{} }}\n",
            "x".repeat(80)
        ));
    }
    temp_file(test, "big.yaml", &text)
}

#[test]
fn show_ends_quietly_when_the_reader_closes_its_stdout() {
    let mut cmd = rosie();
    cmd.arg("show").arg(big_tree("show-head"));
    let (status, stderr, first) = Running::spawn(cmd, Stdout::CloseAfterOneLine).finish();
    assert!(first.starts_with("Sequence"), "{first}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(status.code(), Some(0), "{stderr}");
}

#[test]
fn every_command_ends_quietly_when_stdout_is_closed_from_the_start() {
    let tree = big_tree("closed");
    for args in [
        vec!["show", tree.to_str().unwrap()],
        vec!["show", "trees/demo.yaml", "--format", "dot"],
        vec!["schema"],
        vec!["validate", "trees/demo.yaml"],
        vec![
            "run",
            "trees/demo.yaml",
            "--doubles",
            "trees/demo.doubles.yaml",
            "--print-blackboard",
        ],
    ] {
        let mut cmd = rosie();
        cmd.args(&args);
        let (status, stderr, _) = Running::spawn(cmd, Stdout::Close).finish();
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert_eq!(status.code(), Some(0), "{args:?}: {stderr}");
    }
}

/// A closed stderr (`rosie validate bad.yaml 2>&1 | head -1` once the reader is gone) leaves the
/// problems nowhere to go: the command still ends with its own exit code, never a panic.
#[test]
fn a_closed_stderr_keeps_the_exit_code_and_never_panics() {
    let bad = std::env::temp_dir().join(format!("rosie-stops-bad-{}.yaml", std::process::id()));
    std::fs::write(&bad, "trees:\n  main:\n    root: { Slep: { msec: 1 } }\n").unwrap();
    let mut child = rosie()
        .args(["validate", bad.to_str().unwrap()])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("rosie starts");
    drop(child.stderr.take());
    let Some(status) = exit_within(&mut child, PATIENCE) else {
        let _ = child.kill();
        panic!("rosie did not exit within {PATIENCE:?}");
    };
    std::fs::remove_file(&bad).unwrap();
    // 101 is a panic's exit code; a validation failure is 1.
    assert_eq!(status.code(), Some(1), "{status:?}");
}

/// A stop that comes while the runner waits for a cleanup the tree itself started (a `Timeout`
/// that fired) is seen at once: the first signal halts, the second exits.
#[test]
fn signals_reach_the_run_while_it_waits_for_a_cleanup_the_tree_started() {
    let tree = temp_file(
        "settle",
        "settle.yaml",
        "trees:\n  main:\n    root:\n      Timeout: { msec: 100, child: { Sleep: { msec: 3600000, name: arm } } }\n",
    );
    let doubles = temp_file(
        "settle",
        "settle.doubles.yaml",
        "doubles:\n  - match: arm\n    statuses: [running]\n    delay_ms: 50\n    halt_ms: 600000\n",
    );
    let mut run = run_with_doubles(&tree, &doubles);
    run.wait_for("arm` halted; its cleanup takes 600s");
    run.signal(libc::SIGINT);
    run.wait_for("interrupted (SIGINT)");
    run.signal(libc::SIGINT);
    run.wait_for("interrupted again: exiting without waiting for cleanup");
    let (status, stderr, _) = run.finish();
    assert_eq!(status.code(), Some(130), "{stderr}");
}
