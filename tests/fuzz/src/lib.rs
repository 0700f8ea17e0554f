//! What the fuzz targets do with an input: the loader, the validator, the builder and a run, as
//! `rosie validate` and `rosie run` would, on a thread with the 2 MiB stack of a test thread or
//! a tokio worker (libFuzzer's own thread has 8 MiB, which would hide a recursion that overflows
//! in production). The work itself is the in-CI text fuzzer's, included from its file.

#[path = "../../../executive/tests/engine/fuzz_inputs.rs"]
#[allow(dead_code)]
mod fuzz_inputs;

use fuzz_inputs::{Reached, check_diagnostics, exercise_expression, load_validate_build};
use rosie_executive::{Double, Registry, parse_doubles};

/// Runs `f` on a fresh thread with a 2 MiB stack; a panic there is a panic here (libFuzzer's
/// panic hook aborts the process, which libFuzzer reports as a crash with the input).
pub fn on_test_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    match std::thread::Builder::new()
        .name("fuzz input".into())
        .stack_size(2 << 20)
        .spawn(f)
        .expect("spawn")
        .join()
    {
        Ok(v) => v,
        Err(payload) => std::panic::resume_unwind(payload),
    }
}

/// The input as text: libFuzzer's bytes, with invalid UTF-8 replaced.
pub fn text(data: &[u8]) -> String {
    String::from_utf8_lossy(data).into_owned()
}

/// Loads, validates, builds, renders and runs a tree file; true when it ran.
pub fn tree(registry: &Registry, text: &str, doubles: &[Double]) -> bool {
    load_validate_build(registry, text, doubles, |_| false) == Reached::Ran
}

/// A doubles file, applied to the shipped demo tree.
pub fn doubles(registry: &Registry, text: &str) {
    match parse_doubles("fuzz.doubles.yaml", text) {
        Ok(d) => {
            tree(registry, include_str!("../../../trees/demo.yaml"), &d);
        }
        Err(e) => check_diagnostics(&e),
    }
}

/// An expression, directly and as preconditions in a tree.
pub fn expression(registry: &Registry, text: &str) {
    exercise_expression(registry, text);
}
