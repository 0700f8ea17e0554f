//! Runs the `rosie` binary as a user does, with a hang counted as a failure: the shared runner
//! of the end-to-end tests.

// Each test crate that includes this file uses a part of it.
#![allow(dead_code)]

use std::io::Read;
use std::process::{Child, Command, ExitStatus, Output, Stdio};
use std::time::{Duration, Instant};

/// Longest a mission may take in wall-clock time before it counts as hung (the dev profile runs
/// a minute of robot time in a few seconds).
pub const PATIENCE: Duration = Duration::from_secs(300);

/// `rosie ARGS` as the tests run it: from the checkout, mission logs into the temporary
/// directory (not the checkout), no `RUST_LOG`, no colour, both outputs piped.
pub fn command(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rosie"));
    c.env(
        "ROSIE_LOG_DIR",
        std::env::temp_dir().join("rosie-test-logs"),
    )
    .args(args)
    .current_dir(env!("CARGO_MANIFEST_DIR"))
    .env_remove("RUST_LOG")
    .env("NO_COLOR", "1")
    .stdout(Stdio::piped())
    .stderr(Stdio::piped());
    c
}

/// Runs `rosie ARGS` to the end (at most [`PATIENCE`]) and returns what it printed.
pub fn rosie(args: &[&str]) -> Output {
    let mut child = command(args).spawn().expect("start rosie");
    let mut stdout = child.stdout.take().expect("stdout");
    let mut stderr = child.stderr.take().expect("stderr");
    let out = std::thread::spawn(move || {
        let mut s = Vec::new();
        stdout.read_to_end(&mut s).map(|_| s)
    });
    let err = std::thread::spawn(move || {
        let mut s = Vec::new();
        stderr.read_to_end(&mut s).map(|_| s)
    });
    let Some(status) = exit_within(&mut child, PATIENCE) else {
        let _ = child.kill();
        panic!("`rosie {}` did not finish in {PATIENCE:?}", args.join(" "));
    };
    Output {
        status,
        stdout: out.join().expect("reader").expect("read stdout"),
        stderr: err.join().expect("reader").expect("read stderr"),
    }
}

/// The child's exit status, if it exits within `patience` (looked at every 20 ms).
pub fn exit_within(child: &mut Child, patience: Duration) -> Option<ExitStatus> {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().expect("wait on rosie") {
            return Some(status);
        }
        if start.elapsed() >= patience {
            return None;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}
