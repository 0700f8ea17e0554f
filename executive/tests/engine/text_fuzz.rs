//! No text a user can write makes the loader panic, overflow its stack or hang: the text of
//! tree files, test-doubles files and expressions is mutated character by character (YAML's
//! significant characters, deletions, duplicated and swapped lines, indentation, truncation, a
//! span repeated thousands of times to reach the nesting and alias limits, two seeds spliced)
//! and each result is loaded, validated, built and run, as `rosie run` would.
//!
//! Seeds: every file of `tests/corpus/trees/`, the shipped `trees/`, and generated mission-like
//! trees. Each input runs on its own thread with the default 2 MiB stack (what a test thread and
//! a tokio worker get): a recursion that is not bounded overflows here as it would there and
//! kills the test binary with the thread's name, which names the case. A panic is caught,
//! minimised and printed with its backtrace; an input still running after the time limit is a
//! hang (a hang detector, not a performance assertion).
//!
//! The run is deterministic: every case is made from the seed, its number and the seed files
//! alone (so a case reproduces while `tests/corpus/trees/` is unchanged). Failing inputs are
//! also written in full to `target/tmp/text_fuzz/`.
//!
//! | variable | default | what |
//! |---|---|---|
//! | `ROSIE_FUZZ_CASES` | per test (a few thousand) | inputs per test: the long run is this test with a big number |
//! | `ROSIE_FUZZ_SEED` | fixed | the seed (decimal or `0x` hex) |
//! | `ROSIE_FUZZ_START` | 0 | the first case number (to resume, or to shard a run over processes) |
//! | `ROSIE_FUZZ_CASE` | | run only this case and print its input (to reproduce a failure) |
//! | `ROSIE_FUZZ_TIMEOUT_SECS` | 10 | how long one input may take before it counts as a hang |
//!
//! `ROSIE_FUZZ_CASES=300000 cargo test -p rosie-executive --test engine text_fuzz -- --nocapture`

use crate::fuzz_inputs::{self, Reached, board_tree, check_diagnostics, drive, yaml_quoted};
use crate::harness::World;
use rosie_executive::expr::Expr;
use rosie_executive::*;
use rosie_time::*;
use std::cell::RefCell;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::sync::{Arc, Once, OnceLock};
use std::time::{Duration, Instant};

// ---------------------------------------------------------------------------------------------
// Regressions: inputs at the edges (and any that once failed), run before the fuzzing.
// ---------------------------------------------------------------------------------------------

/// Tree texts that must load without a panic, an overflow or a hang.
const TREE_REGRESSIONS: &[&str] = &[
    // The loader's own limits, reached from text.
    "trees:\n  main:\n    root: &r { Sequence: [ *r ] }\n",
    "\u{feff}trees: {main: {root: AlwaysSuccess}}",
    "trees:\n  main:\n    root:\n\tAlwaysSuccess\n",
    "%YAML 1.2\n%YAML 1.2\n---\ntrees: {}\n",
    "trees: { main: { root: { Sleep: { msec: 18446744073709551615 } } } }",
    "trees: { main: { root: { Timeout: { msec: 18446744073709551615, child: { Sleep: { msec: 18446744073709551615 } } } } } }",
];

/// Doubles texts.
const DOUBLES_REGRESSIONS: &[&str] = &[
    "doubles:\n  - match: \"**/approach\"\n    delay_ms: 18446744073709551615\n    halt_ms: 18446744073709551615\n    statuses: [running]\n",
    "doubles: [ { match: \"**/**/**/**/**/**/**/**/**/**/**/*\" } ]",
];

/// Expressions.
const EXPR_REGRESSIONS: &[&str] = &[
    "1e400 > -1e400 && 0 / 0 == 0 / 0",
    "'\u{0}' == \"\u{0}\"",
    "{battery",
    "battery.",
];

// ---------------------------------------------------------------------------------------------
// Configuration, randomness.
// ---------------------------------------------------------------------------------------------

struct Config {
    cases: u64,
    start: u64,
    seed: u64,
    only: Option<u64>,
    timeout: Duration,
}

fn env_u64(name: &str) -> Option<u64> {
    let v = std::env::var(name).ok()?;
    let v = v.trim().replace('_', "");
    let parsed = match v.strip_prefix("0x") {
        Some(hex) => u64::from_str_radix(hex, 16),
        None => v.parse(),
    };
    Some(parsed.unwrap_or_else(|e| panic!("{name}={v}: {e}")))
}

fn config(default_cases: u64) -> Config {
    Config {
        cases: env_u64("ROSIE_FUZZ_CASES").unwrap_or(default_cases),
        start: env_u64("ROSIE_FUZZ_START").unwrap_or(0),
        seed: env_u64("ROSIE_FUZZ_SEED").unwrap_or(0x05e1_7e57_f022),
        only: env_u64("ROSIE_FUZZ_CASE"),
        timeout: Duration::from_secs(env_u64("ROSIE_FUZZ_TIMEOUT_SECS").unwrap_or(10)),
    }
}

/// SplitMix64: small, fast, and the same on every platform.
struct Rng(u64);

impl Rng {
    fn for_case(seed: u64, target: &str, case: u64) -> Rng {
        let mut h = seed ^ 0x9e37_79b9_7f4a_7c15;
        for b in target.bytes() {
            h = (h ^ u64::from(b)).wrapping_mul(0x1000_0000_01b3);
        }
        let mut r = Rng(h ^ case.wrapping_mul(0xd1b5_4a32_d192_ed03));
        r.next();
        r
    }
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in `0..n` (0 when `n` is 0).
    fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next() % n as u64) as usize
        }
    }
    fn range(&mut self, lo: usize, hi: usize) -> usize {
        lo + self.below(hi - lo + 1)
    }
    fn chance(&mut self, percent: u64) -> bool {
        self.next() % 100 < percent
    }
    fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[self.below(items.len())]
    }
    /// Mostly small, sometimes large: 1, 2, 3 ... with a long tail up to `max`.
    fn small(&mut self, max: usize) -> usize {
        let mut n = 1;
        while n < max && self.chance(45) {
            n += 1;
        }
        n
    }
}

// ---------------------------------------------------------------------------------------------
// Running one input: its own 2 MiB thread, panics caught, a time limit.
// ---------------------------------------------------------------------------------------------

/// What went wrong with one input.
#[derive(Debug, Clone)]
enum Failure {
    Panic {
        message: String,
        location: String,
        backtrace: String,
    },
    Hang(Duration),
}

impl Failure {
    /// Two failures are the same bug when they panic at the same place.
    fn signature(&self) -> String {
        match self {
            Failure::Panic { location, .. } => location.clone(),
            Failure::Hang(_) => "hang".into(),
        }
    }
}

struct PanicInfo {
    location: String,
    backtrace: String,
}

thread_local! {
    static LAST_PANIC: RefCell<Option<PanicInfo>> = const { RefCell::new(None) };
}

/// Worker threads are named `text_fuzz ...`; while minimising, `text_fuzz-min ...`, whose panics
/// are not printed. Every other thread's panic goes to the previous hook unchanged.
fn install_panic_hook() {
    static HOOK: Once = Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let name = std::thread::current().name().unwrap_or("").to_string();
            if name.starts_with("text_fuzz") {
                let location = info
                    .location()
                    .map(|l| format!("{}:{}:{}", l.file(), l.line(), l.column()))
                    .unwrap_or_else(|| "?".into());
                let backtrace = std::backtrace::Backtrace::force_capture().to_string();
                LAST_PANIC.with(|p| {
                    *p.borrow_mut() = Some(PanicInfo {
                        location,
                        backtrace,
                    })
                });
                if name.starts_with("text_fuzz-min") {
                    return;
                }
            }
            previous(info)
        }));
    });
}

/// Runs `f(input)` on a fresh thread with a 2 MiB stack named `name`.
fn run_guarded(
    name: String,
    input: &str,
    f: fn(&str) -> &'static str,
    timeout: Duration,
) -> Result<&'static str, Failure> {
    install_panic_hook();
    let (tx, rx) = mpsc::channel();
    let owned = input.to_string();
    let started = Instant::now();
    std::thread::Builder::new()
        .name(name)
        .stack_size(2 << 20)
        .spawn(move || {
            let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| f(&owned)));
            let outcome = result.map_err(|payload| {
                let message = payload
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_else(|| "a panic without a message".into());
                let info = LAST_PANIC.with(|p| p.borrow_mut().take());
                let (location, backtrace) = info
                    .map(|i| (i.location, i.backtrace))
                    .unwrap_or_else(|| ("?".into(), String::new()));
                Failure::Panic {
                    message,
                    location,
                    backtrace,
                }
            });
            let _ = tx.send(outcome);
        })
        .expect("spawn a fuzz worker");
    // The thread is detached: a hung one keeps running until the test binary exits.
    match rx.recv_timeout(timeout) {
        Ok(outcome) => outcome,
        Err(_) => Err(Failure::Hang(started.elapsed())),
    }
}

/// Smallest input (by lines, then by characters) that still fails the same way. Bounded: a
/// few thousand runs at most.
fn minimise(
    input: &str,
    failure: &Failure,
    f: fn(&str) -> &'static str,
    timeout: Duration,
) -> String {
    let signature = failure.signature();
    // A hang is minimised with a shorter leash: each try that hangs leaves a thread spinning.
    let budget = std::cell::Cell::new(match failure {
        Failure::Hang(_) => 40usize,
        Failure::Panic { .. } => 4000,
    });
    let still_fails = |candidate: &[char]| -> bool {
        if budget.get() == 0 {
            return false;
        }
        budget.set(budget.get() - 1);
        let text: String = candidate.iter().collect();
        match run_guarded("text_fuzz-min".into(), &text, f, timeout) {
            Err(e) => e.signature() == signature,
            Ok(_) => false,
        }
    };
    let mut best: Vec<char> = input.chars().collect();
    // Delta debugging over characters, with chunks that start at whole lines' size.
    let mut chunk = (best.len() / 2).max(1);
    while chunk >= 1 {
        let mut i = 0;
        let mut removed_any = false;
        while i < best.len() {
            let end = (i + chunk).min(best.len());
            let mut candidate = best.clone();
            candidate.drain(i..end);
            if !candidate.is_empty() && still_fails(&candidate) {
                best = candidate;
                removed_any = true;
            } else {
                i = end;
            }
        }
        if budget.get() == 0 {
            break;
        }
        if !removed_any {
            if chunk == 1 {
                break;
            }
            chunk /= 2;
        }
    }
    best.into_iter().collect()
}

/// Where failing inputs are written in full.
fn failure_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("text_fuzz");
    let _ = std::fs::create_dir_all(&dir);
    dir
}

fn shown(text: &str) -> String {
    let chars = text.chars().count();
    if chars <= 3000 {
        format!("{text:?}")
    } else {
        let head: String = text.chars().take(1500).collect();
        format!("{head:?}... ({chars} characters in all)")
    }
}

/// One kind of input: how to make one from the seeds, and what to do with it.
struct Target {
    name: &'static str,
    default_cases: u64,
    generate: fn(&Seeds, &mut Rng) -> String,
    run: fn(&str) -> &'static str,
    regressions: &'static [&'static str],
}

const SLOWEST: usize = 40;

fn fuzz(target: &Target) {
    let cfg = config(target.default_cases);
    let seeds = seeds();
    let failures: RefCell<Vec<String>> = RefCell::new(Vec::new());
    let hangs = std::cell::Cell::new(0);
    let mut signatures: Vec<String> = Vec::new();
    let mut report = |case: Option<u64>, input: &str, failure: Failure| {
        let what = match case {
            Some(c) => format!(
                "case {c} (ROSIE_FUZZ_SEED={:#x} ROSIE_FUZZ_CASE={c})",
                cfg.seed
            ),
            None => "regression case".into(),
        };
        let file = failure_dir().join(format!(
            "{}-{}.txt",
            target.name,
            case.map_or("regression".to_string(), |c| c.to_string())
        ));
        let _ = std::fs::write(&file, input);
        let new = !signatures.contains(&failure.signature());
        let minimised = if new {
            signatures.push(failure.signature());
            minimise(input, &failure, target.run, cfg.timeout)
        } else {
            String::new()
        };
        let mut text = format!("{} {what}: ", target.name);
        match &failure {
            Failure::Panic {
                message,
                location,
                backtrace,
            } => {
                let _ = write!(text, "panicked at {location}: {message}");
                if new {
                    let _ = write!(text, "\n  backtrace:\n{backtrace}");
                }
            }
            Failure::Hang(t) => {
                hangs.set(hangs.get() + 1);
                let _ = write!(text, "still running after {t:?}");
            }
        }
        let _ = write!(text, "\n  input ({}): {}", file.display(), shown(input));
        if new {
            let _ = write!(text, "\n  minimised: {}", shown(&minimised));
        }
        eprintln!("{text}");
        failures.borrow_mut().push(text);
    };

    if let Some(case) = cfg.only {
        let input = (target.generate)(seeds, &mut Rng::for_case(cfg.seed, target.name, case));
        eprintln!("{} case {case}: {}", target.name, shown(&input));
        let _ = std::fs::write(
            failure_dir().join(format!("{}-{case}.txt", target.name)),
            &input,
        );
        let name = format!("text_fuzz {} case {case}", target.name);
        if let Err(e) = run_guarded(name, &input, target.run, cfg.timeout) {
            report(Some(case), &input, e);
        }
    } else {
        for input in target.regressions {
            let name = format!("text_fuzz {} regression", target.name);
            if let Err(e) = run_guarded(name, input, target.run, cfg.timeout) {
                report(None, input, e);
            }
        }
        eprintln!(
            "text_fuzz {}: cases {}..{} of seed {:#x} ({} seed texts; ROSIE_FUZZ_CASE=N reruns one)",
            target.name,
            cfg.start,
            cfg.start + cfg.cases,
            cfg.seed,
            seeds.count(target.name),
        );
        let started = Instant::now();
        let progress_every = (cfg.cases / 20).max(50_000);
        let (mut chars, mut longest, mut ran) = (0usize, 0usize, 0u64);
        let mut outcomes: std::collections::BTreeMap<&str, u64> = Default::default();
        // The slowest inputs: (time, case, length).
        let mut slowest: Vec<(Duration, u64, usize)> = Vec::new();
        for case in cfg.start..cfg.start + cfg.cases {
            let input = (target.generate)(seeds, &mut Rng::for_case(cfg.seed, target.name, case));
            chars += input.len();
            longest = longest.max(input.len());
            let name = format!("text_fuzz {} case {case}", target.name);
            let t = Instant::now();
            match run_guarded(name, &input, target.run, cfg.timeout) {
                Ok(outcome) => *outcomes.entry(outcome).or_default() += 1,
                Err(e) => report(Some(case), &input, e),
            }
            slowest.push((t.elapsed(), case, input.len()));
            // Trimmed once the list has doubled, not on every case.
            if slowest.len() >= 2 * SLOWEST {
                slowest.sort_by_key(|s| std::cmp::Reverse(s.0));
                slowest.truncate(SLOWEST);
            }
            let done = case + 1 - cfg.start;
            if done.is_multiple_of(progress_every) {
                eprintln!(
                    "text_fuzz {}: {done} inputs in {:.0?}, {} failures",
                    target.name,
                    started.elapsed(),
                    failures.borrow().len()
                );
            }
            ran += 1;
            if failures.borrow().len() >= 20 || hangs.get() >= 3 {
                eprintln!("text_fuzz {}: stopping at case {case}", target.name);
                break;
            }
        }
        eprintln!(
            "text_fuzz {}: {} inputs ({} bytes in all, the longest {}) in {:.1?}",
            target.name,
            ran,
            chars,
            longest,
            started.elapsed()
        );
        slowest.sort_by_key(|s| std::cmp::Reverse(s.0));
        slowest.truncate(SLOWEST);
        eprintln!(
            "text_fuzz {}: outcomes {outcomes:?}; slowest (time, case, bytes) {slowest:?}",
            target.name
        );
    }
    let failures = failures.into_inner();
    assert!(
        failures.is_empty(),
        "{} inputs failed:\n\n{}",
        failures.len(),
        failures.join("\n\n")
    );
}

// ---------------------------------------------------------------------------------------------
// What is done with each input.
// ---------------------------------------------------------------------------------------------

/// Factory refusals that `validate` cannot foresee: the test nodes' own (an unknown gate, a
/// status that is not one).
fn expected_build_refusal(diags: &Diagnostics) -> bool {
    diags
        .iter()
        .all(|d| d.message.contains("no gate") || d.message.contains("bad status"))
}

/// Loads, validates and builds `text` on the test registry; says how far it got.
fn load_validate_build(w: &World, text: &str, doubles: &[Double]) -> &'static str {
    match fuzz_inputs::load_validate_build(&w.registry, text, doubles, expected_build_refusal) {
        Reached::NotLoaded => "not loaded",
        Reached::Invalid => "invalid",
        Reached::Ran => "built and ran",
    }
}

fn run_tree_text(text: &str) -> &'static str {
    let w = World::new();
    load_validate_build(&w, text, &[])
}

fn run_doubles_text(text: &str) -> &'static str {
    let parsed = parse_doubles("fuzz.doubles.yaml", text);
    let doubles = match parsed {
        Ok(d) => d,
        Err(e) => {
            check_diagnostics(&e);
            return "not parsed";
        }
    };
    let w = World::new();
    let mut ran = false;
    for (_, tree) in doubles_trees() {
        ran |= load_validate_build(&w, tree, &doubles) == "built and ran";
    }
    if ran {
        "parsed, a tree ran with them"
    } else {
        "parsed, matched no tree"
    }
}

fn run_expression(text: &str) -> &'static str {
    let w = World::new();
    match fuzz_inputs::exercise_expression(&w.registry, text) {
        (false, _) => "not parsed",
        (true, Reached::Ran) => "parsed, ran in a tree",
        (true, _) => "parsed, invalid in a tree",
    }
}

// ---------------------------------------------------------------------------------------------
// Seeds.
// ---------------------------------------------------------------------------------------------

struct Seeds {
    trees: Vec<String>,
    doubles: Vec<String>,
    exprs: Vec<String>,
}

impl Seeds {
    fn count(&self, target: &str) -> usize {
        match target {
            "tree" => self.trees.len(),
            "doubles" => self.doubles.len(),
            _ => self.exprs.len(),
        }
    }
}

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn yaml_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    files.sort();
    files
}

const DOUBLES_SEEDS: &[&str] = &[
    "doubles:\n  - match: \"**/approach\"\n    statuses: [failure, success]\n    delay_ms: 20\n",
    "doubles:\n  - match: x\n    statuses: [sucess]\n    delay: 3\n",
    "doubles:\n  - match: arm\n    statuses: [running]\n    halt_ms: 300\n",
    "doubles:\n  - match: arm\n    halt_ms: soon\n",
    "doubles:\n  - match: \"**/approach\"\n    statuses: [failure, success]\n    delay_ms: 300\n    halt_ms: 100\n  - match: \"main/**/perceive\"\n    outputs: { objects: 3 }\n",
    "doubles:\n  - match: \"demo/mission/*\"\n    statuses: [running, failure]\n  - match: pinch\n    outputs: { y: 2.5, placed_at: [1, 2, 3] }\n    delay_ms: 5\n  - match: \"**/2:Timeout/**\"\n    statuses: [skipped]\n",
    "doubles: [ { match: \"ap*ch\", statuses: [success] }, { match: \"**\", halt_ms: 1 } ]\n",
];

const EXPR_SEEDS: &[&str] = &[
    "battery > 0.2 && mode == 'pick'",
    "battery > 0.2 && mode != \"pick\"",
    "!(count >= 3) || {battery} * 2 == 1",
    "count + 1 == 4",
    "-battery < 0",
    "battery + 1",
    "mode > 1",
    "a && b.c > 1",
    "flag",
    "!flag || (neg / 0 > big * big)",
    "label == 'a b' && pose == null",
    "unset == 2 || unset != 2",
    "(((count - 1) * 2) / 4) <= -(-1.5e2)",
    "true && false || !true == false",
];

/// Trees the doubles are applied to: the shipped demo, and one with the names the doubles
/// seeds match (`approach`, `perceive`, `arm`, `pinch`, `x`).
fn doubles_trees() -> &'static [(String, String)] {
    static TREES: OnceLock<Vec<(String, String)>> = OnceLock::new();
    TREES.get_or_init(|| {
        let demo = std::fs::read_to_string(workspace().join("trees/demo.yaml")).unwrap();
        let named = "\
main: main
trees:
  main:
    blackboard: { y: 0.0, placed_at: [0, 0, 0], objects: 0 }
    root:
      Sequence:
        - Sleep: { msec: 10, name: perceive }
        - Timeout: { msec: 50, child: { Sleep: { msec: 30, name: approach } } }
        - Double: { value: \"{y}\", out: \"{y}\", name: pinch }
        - Parallel:
            success_count: 1
            children:
              - Work: { id: arm, ms: 40, cleanup_ms: 20, name: arm }
              - Sleep: { msec: 5, name: x }
        - SetBlackboard: { value: \"{placed_at}\", output_key: \"{drop}\" }
"
        .to_string();
        vec![("demo".into(), demo), ("named".into(), named)]
    })
}

fn seeds() -> &'static Seeds {
    static SEEDS: OnceLock<Seeds> = OnceLock::new();
    SEEDS.get_or_init(|| {
        let mut trees = Vec::new();
        for dir in ["tests/corpus/trees", "trees"] {
            for f in yaml_files(&workspace().join(dir)) {
                let text = std::fs::read_to_string(&f).unwrap();
                if f.to_string_lossy().ends_with(".doubles.yaml") {
                    continue;
                }
                trees.push(text);
            }
        }
        assert!(trees.len() >= 20, "the seeds are in tests/corpus/trees");
        let mut doubles: Vec<String> = DOUBLES_SEEDS.iter().map(|s| s.to_string()).collect();
        for f in yaml_files(&workspace().join("trees")) {
            if f.to_string_lossy().ends_with(".doubles.yaml") {
                doubles.push(std::fs::read_to_string(&f).unwrap());
            }
        }
        Seeds {
            trees,
            doubles,
            exprs: EXPR_SEEDS.iter().map(|s| s.to_string()).collect(),
        }
    })
}

// ---------------------------------------------------------------------------------------------
// Generated seeds: mission-like trees, expressions, doubles.
// ---------------------------------------------------------------------------------------------

const NUM_KEYS: &[&str] = &["battery", "attempts", "{battery}", "count"];

fn gen_expr(rng: &mut Rng, depth: usize) -> String {
    if depth == 0 || rng.chance(35) {
        return match rng.below(6) {
            0 => format!(
                "{} {} {}",
                rng.pick(NUM_KEYS),
                rng.pick(&[">", "<", ">=", "<=", "==", "!="]),
                rng.pick(&["0.2", "3", "-1", "1e3", "0", "2.5"])
            ),
            1 => format!("mode {} 'pick'", rng.pick(&["==", "!="])),
            2 => "flag".into(),
            3 => format!(
                "{} {} 2 {} {}",
                rng.pick(NUM_KEYS),
                rng.pick(&["*", "+", "-", "/"]),
                rng.pick(&[">", "<", "=="]),
                rng.pick(NUM_KEYS)
            ),
            4 => rng.pick(&["true", "false"]).to_string(),
            _ => "mode == \"drop\"".into(),
        };
    }
    match rng.below(3) {
        0 => format!("!({})", gen_expr(rng, depth - 1)),
        1 => format!(
            "{} && {}",
            gen_expr(rng, depth - 1),
            gen_expr(rng, depth - 1)
        ),
        _ => format!(
            "({} || {})",
            gen_expr(rng, depth - 1),
            gen_expr(rng, depth - 1)
        ),
    }
}

struct Gen<'r> {
    rng: &'r mut Rng,
    tree: usize,
    trees: usize,
    names: usize,
}

impl Gen<'_> {
    /// Attributes every node may have: a name, pre-conditions.
    fn attrs(&mut self) -> Vec<String> {
        let mut out = Vec::new();
        if self.rng.chance(25) {
            self.names += 1;
            let name = self
                .rng
                .pick(&["approach", "perceive", "pinch", "drop", "arm", "n"]);
            out.push(format!("name: {name}{}", self.names));
        }
        if self.rng.chance(15) {
            let which = self
                .rng
                .pick(&["_skip_if", "_while", "_success_if", "_failure_if"]);
            let e = gen_expr(self.rng, 2);
            out.push(format!("{which}: {}", yaml_quoted(&e)));
        }
        out
    }

    fn leaf(&mut self) -> Vec<String> {
        let mut ports: Vec<String> = Vec::new();
        let kind = match self.rng.below(10) {
            0 if self.tree + 1 < self.trees => {
                let callee = self.rng.range(self.tree + 1, self.trees - 1);
                ports.push(format!("tree: sub{callee}"));
                if self.rng.chance(50) {
                    ports.push("_autoremap: true".into());
                }
                "SubTree"
            }
            1 => {
                ports.push(format!("msec: {}", self.rng.pick(&["0", "1", "20", "300"])));
                "Sleep"
            }
            2 => {
                ports.push("value: \"{drop_pose}\"".into());
                ports.push("output_key: \"{placed_at}\"".into());
                "SetBlackboard"
            }
            3 => {
                ports.push(format!("id: c{}", self.rng.below(5)));
                "Count"
            }
            4 => {
                ports.push("value: \"{battery}\"".into());
                ports.push("out: \"{y}\"".into());
                "Double"
            }
            5 => {
                ports.push("value: \"{flag}\"".into());
                "IsTrue"
            }
            6 => {
                ports.push(format!("id: w{}", self.rng.below(3)));
                ports.push(format!("ms: {}", self.rng.pick(&["5", "50"])));
                ports.push(format!("cleanup_ms: {}", self.rng.pick(&["0", "10"])));
                "Work"
            }
            7 => "AlwaysFailure",
            _ => "AlwaysSuccess",
        };
        ports.extend(self.attrs());
        if ports.is_empty() && self.rng.chance(70) {
            return vec![kind.to_string()];
        }
        if self.rng.chance(60) {
            vec![format!("{kind}: {{ {} }}", ports.join(", "))]
        } else {
            let mut lines = vec![format!("{kind}:")];
            lines.extend(ports.into_iter().map(|p| format!("  {p}")));
            lines
        }
    }

    fn node(&mut self, depth: usize) -> Vec<String> {
        if depth >= 5 || self.rng.chance(35) {
            return self.leaf();
        }
        let mut ports = self.attrs();
        if self.rng.chance(40) {
            let (kind, extra): (&str, Vec<String>) = match self.rng.below(10) {
                0 => ("Inverter", vec![]),
                1 => ("ForceSuccess", vec![]),
                2 => ("ForceFailure", vec![]),
                3 => ("RunOnce", vec![]),
                4 => (
                    "Timeout",
                    vec![format!("msec: {}", self.rng.pick(&["10", "100", "1000"]))],
                ),
                5 => ("Delay", vec!["delay_msec: 3".into()]),
                6 => (
                    "Repeat",
                    vec![format!("num_cycles: {}", self.rng.pick(&["2", "-1", "0"]))],
                ),
                7 => (
                    "RetryUntilSuccessful",
                    vec![format!(
                        "num_attempts: {}",
                        self.rng.pick(&["\"{attempts}\"", "3", "-1"])
                    )],
                ),
                8 => ("KeepRunningUntilFailure", vec![]),
                _ => (
                    "Precondition",
                    vec![
                        format!("if: {}", yaml_quoted(&gen_expr(self.rng, 2))),
                        format!(
                            "else: {}",
                            self.rng.pick(&["failure", "success", "skipped"])
                        ),
                    ],
                ),
            };
            ports.extend(extra);
            let child = self.node(depth + 1);
            let mut lines = vec![format!("{kind}:")];
            lines.extend(ports.into_iter().map(|p| format!("  {p}")));
            lines.push("  child:".into());
            lines.extend(child.into_iter().map(|l| format!("    {l}")));
            return lines;
        }
        let (kind, n): (&str, usize) = match self.rng.below(9) {
            0 => ("Fallback", self.rng.range(1, 4)),
            1 => ("ReactiveSequence", self.rng.range(1, 3)),
            2 => ("ReactiveFallback", self.rng.range(1, 3)),
            3 => ("SequenceWithMemory", self.rng.range(1, 4)),
            4 => {
                let n = self.rng.range(1, 4);
                let count = match self.rng.below(3) {
                    0 => "1".to_string(),
                    1 => "-1".to_string(),
                    _ => n.to_string(),
                };
                ports.push(format!("success_count: {count}"));
                ("Parallel", n)
            }
            5 => ("IfThenElse", self.rng.range(2, 3)),
            6 => ("WhileDoElse", self.rng.range(2, 3)),
            7 => {
                ports.push("variable: \"{mode}\"".into());
                ports.push("cases: [pick, drop]".into());
                ("Switch", 3)
            }
            _ => ("Sequence", self.rng.range(1, 5)),
        };
        let children: Vec<Vec<String>> = (0..n).map(|_| self.node(depth + 1)).collect();
        let mut lines = vec![format!("{kind}:")];
        if ports.is_empty() && self.rng.chance(50) {
            // The short form: the children as the node's value.
            for c in children {
                push_item(&mut lines, "  ", c);
            }
            return lines;
        }
        lines.extend(ports.into_iter().map(|p| format!("  {p}")));
        lines.push("  children:".into());
        for c in children {
            push_item(&mut lines, "    ", c);
        }
        lines
    }
}

fn push_item(lines: &mut Vec<String>, indent: &str, item: Vec<String>) {
    for (i, l) in item.into_iter().enumerate() {
        let lead = if i == 0 { "- " } else { "  " };
        lines.push(format!("{indent}{lead}{l}"));
    }
}

/// A mission-like tree file: a main tree calling up to three subtrees, every built-in node
/// kind and the test nodes, ports by literal and by key, pre-conditions, both YAML styles.
fn mission(rng: &mut Rng) -> String {
    let trees = rng.range(1, 4);
    let mut out = String::from("# A generated mission.\nmain: mission\ntrees:\n");
    for t in 0..trees {
        let name = if t == 0 {
            "mission".to_string()
        } else {
            format!("sub{t}")
        };
        let _ = write!(
            out,
            "  {name}:\n    description: Generated tree {t}.\n    blackboard:\n      battery: 0.8\n      attempts: 3\n      count: 2\n      mode: pick\n      flag: true\n      drop_pose: [0.5, -0.3, 0.9]\n    root:\n"
        );
        let mut g = Gen {
            rng,
            tree: t,
            trees,
            names: 0,
        };
        for l in g.node(0) {
            let _ = writeln!(out, "      {l}");
        }
    }
    out
}

fn gen_doubles(rng: &mut Rng) -> String {
    let mut out = String::from("doubles:\n");
    for _ in 0..rng.range(1, 3) {
        let pattern = rng.pick(&[
            "**/approach",
            "main/**/perceive",
            "demo/**",
            "pinch",
            "**/1:Timeout/*",
            "ap*ch",
            "arm",
            "main/*/x",
        ]);
        let _ = writeln!(out, "  - match: \"{pattern}\"");
        if rng.chance(70) {
            let statuses: Vec<&str> = (0..rng.range(1, 3))
                .map(|_| rng.pick(&["success", "failure", "running", "skipped"]))
                .collect();
            let _ = writeln!(out, "    statuses: [{}]", statuses.join(", "));
        }
        if rng.chance(50) {
            let _ = writeln!(out, "    delay_ms: {}", rng.pick(&["0", "5", "300"]));
        }
        if rng.chance(30) {
            let _ = writeln!(out, "    halt_ms: {}", rng.pick(&["0", "10", "100"]));
        }
        if rng.chance(30) {
            let _ = writeln!(
                out,
                "    outputs: {{ {} }}",
                rng.pick(&[
                    "y: 2.5",
                    "placed_at: [1, 2, 3]",
                    "objects: 3",
                    "y: 1, objects: 0"
                ])
            );
        }
    }
    out
}

// ---------------------------------------------------------------------------------------------
// Text mutations.
// ---------------------------------------------------------------------------------------------

/// YAML-significant text and the values users get wrong.
const TOKENS: &[&str] = &[
    ":",
    ": ",
    "-",
    "- ",
    "[",
    "]",
    "{",
    "}",
    ",",
    "&a",
    "&a ",
    "*a",
    "*a ",
    "!",
    "!!str ",
    "!!map ",
    "!tag ",
    "!<x> ",
    "|",
    "|-",
    "|+",
    ">",
    ">-",
    "|2",
    "'",
    "''",
    "\"",
    "\\",
    "#",
    " #",
    "%",
    "%YAML 1.2\n",
    "%TAG ! x\n",
    "@",
    "`",
    "?",
    "? ",
    "<<",
    "<<: ",
    "<<: *a",
    "\t",
    "\r",
    "\n",
    "\r\n",
    "\n\n",
    "  ",
    "    ",
    "é",
    "日本",
    "\u{feff}",
    "\u{0}",
    "\u{85}",
    "\u{2028}",
    "\u{7f}",
    "\u{1b}",
    "🤖",
    "\u{fffd}",
    "~",
    "null",
    "-1",
    "0",
    "1e400",
    "-.inf",
    ".nan",
    "0x",
    "0o7",
    "99999999999999999999",
    "18446744073709551615",
    "-9223372036854775809",
    "---\n",
    "...\n",
    "--- ",
    "{x}",
    "\"{x}\"",
    "'{x}'",
    "{ }",
    "[ ]",
    "yes",
    "true",
    "\"\\u0000\"",
    "\"\\x\"",
    "\"\\uD800\"",
    "'\n'",
    "\"\n\"",
];

/// Words of tree and doubles files: node kinds, ports, file keys, key names.
const WORDS: &[&str] = &[
    "Sequence",
    "Fallback",
    "Parallel",
    "ReactiveSequence",
    "ReactiveFallback",
    "SequenceWithMemory",
    "IfThenElse",
    "WhileDoElse",
    "Switch",
    "Timeout",
    "Delay",
    "Sleep",
    "Repeat",
    "RetryUntilSuccessful",
    "KeepRunningUntilFailure",
    "RunOnce",
    "Inverter",
    "ForceSuccess",
    "ForceFailure",
    "Precondition",
    "SetBlackboard",
    "SubTree",
    "AlwaysSuccess",
    "AlwaysFailure",
    "Count",
    "Work",
    "Gate",
    "IsTrue",
    "Double",
    "name",
    "child",
    "children",
    "msec",
    "delay_msec",
    "num_cycles",
    "num_attempts",
    "success_count",
    "failure_count",
    "variable",
    "cases",
    "value",
    "output_key",
    "if",
    "else",
    "then_skip",
    "tree",
    "_autoremap",
    "_skip_if",
    "_while",
    "_success_if",
    "_failure_if",
    "include",
    "main",
    "trees",
    "root",
    "blackboard",
    "description",
    "doubles",
    "match",
    "statuses",
    "delay_ms",
    "halt_ms",
    "outputs",
    "mission",
    "sub1",
    "attempt",
    "demo",
    "battery",
    "mode",
    "flag",
    "attempts",
    "running",
    "skipped",
    "success",
    "failure",
    "**",
    "*",
    "**/",
    "/",
    "x",
    "y",
    "id",
    "ms",
    "cleanup_ms",
    "result",
    "out",
];

/// Expression syntax.
const EXPR_TOKENS: &[&str] = &[
    "(",
    ")",
    "!",
    "-",
    "&&",
    "||",
    "==",
    "!=",
    "<",
    "<=",
    ">",
    ">=",
    "+",
    "*",
    "/",
    "'",
    "\"",
    "{",
    "}",
    ".",
    "e",
    "1e999",
    "1e-999",
    "0x1",
    "1.",
    ".5",
    "null",
    "true",
    "false",
    "battery",
    "mode",
    "count",
    "unset",
    "pose",
    " ",
    "\t",
    "\n",
    "\\",
    "é",
    "\u{0}",
    "🤖",
    "&",
    "|",
    "=",
    "_",
    "a.b.c",
    "'pick'",
    "\"pick\"",
    "{battery}",
    "9999999999999999999999",
    "-0",
];

fn is_word(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

fn line_starts(s: &[char]) -> Vec<usize> {
    let mut starts = vec![0];
    for (i, c) in s.iter().enumerate() {
        if *c == '\n' && i + 1 < s.len() {
            starts.push(i + 1);
        }
    }
    starts
}

/// The line around `at`: its start and its end (the `\n` excluded).
fn line_at(s: &[char], at: usize) -> (usize, usize) {
    let at = at.min(s.len());
    let start = s[..at]
        .iter()
        .rposition(|c| *c == '\n')
        .map_or(0, |i| i + 1);
    let end = s[at..]
        .iter()
        .position(|c| *c == '\n')
        .map_or(s.len(), |i| at + i);
    (start, end)
}

fn random_char(rng: &mut Rng) -> char {
    match rng.below(4) {
        0 => char::from(rng.below(0x80) as u8),
        1 => char::from_u32(rng.range(0x80, 0x7ff) as u32).unwrap_or('é'),
        2 => char::from_u32(rng.range(0x800, 0xffff) as u32).unwrap_or('\u{fffd}'),
        _ => char::from_u32(rng.range(0x1_0000, 0x10_ffff) as u32).unwrap_or('🤖'),
    }
}

/// Texts past this size are not grown further (the repeats are what reach the limits).
const MAX_LEN: usize = 1 << 20;

/// Applies one random mutation to `s`; `other` is a second seed for splicing, `tokens` and
/// `words` what gets inserted.
fn mutate(s: &mut Vec<char>, other: &[char], rng: &mut Rng, tokens: &[&str], words: &[&str]) {
    let len = s.len();
    let at = rng.below(len + 1);
    let grow = len < MAX_LEN;
    match rng.below(20) {
        // Insertions.
        0..=3 if grow => {
            let t = rng.pick(tokens);
            s.splice(at..at, t.chars());
        }
        4 if grow => {
            let c = random_char(rng);
            s.insert(at, c);
        }
        5 if grow => {
            let w = rng.pick(words);
            s.splice(at..at, w.chars());
        }
        // Replace a word (a kind, a port, a key) by another.
        6 => {
            let starts: Vec<usize> = (0..len)
                .filter(|&i| is_word(s[i]) && (i == 0 || !is_word(s[i - 1])))
                .collect();
            if !starts.is_empty() {
                let a = starts[rng.below(starts.len())];
                let b = (a..len).find(|&i| !is_word(s[i])).unwrap_or(len);
                let w = rng.pick(words);
                s.splice(a..b, w.chars());
            }
        }
        // Replace one character.
        7 if len > 0 => {
            let i = rng.below(len);
            s[i] = if rng.chance(50) {
                rng.pick(tokens).chars().next().unwrap_or(' ')
            } else {
                random_char(rng)
            };
        }
        // Deletions.
        8 | 9 if len > 0 => {
            let n = rng.small(40).min(len - at.min(len));
            s.drain(at..at + n);
        }
        10 if len > 0 => {
            let (a, b) = line_at(s, at);
            s.drain(a..(b + 1).min(len));
        }
        // Duplications: a line, a span.
        11 if grow && len > 0 => {
            let (a, b) = line_at(s, at);
            let line: Vec<char> = s[a..b].to_vec();
            if b < len {
                s.splice(b + 1..b + 1, line.into_iter().chain(['\n']));
            } else {
                s.push('\n');
                s.extend(line);
            }
        }
        12 if grow && len > 0 => {
            let n = rng.small(80).min(len - at.min(len));
            let piece: Vec<char> = s[at..at + n].to_vec();
            let to = rng.below(len + 1);
            s.splice(to..to, piece);
        }
        // Swap two lines.
        13 => {
            let text: String = s.iter().collect();
            let mut lines: Vec<&str> = text.split('\n').collect();
            if lines.len() > 1 {
                let (a, b) = (rng.below(lines.len()), rng.below(lines.len()));
                lines.swap(a, b);
                *s = lines.join("\n").chars().collect();
            }
        }
        // Indentation: one line or a run of lines in or out, or tabs.
        14 if len > 0 => {
            let starts = line_starts(s);
            let first = rng.below(starts.len());
            let count = rng.small(8).min(starts.len() - first);
            let how = rng.below(4);
            let n = rng.range(1, 4);
            for &ls in starts[first..first + count].iter().rev() {
                match how {
                    0 => {
                        s.splice(ls..ls, std::iter::repeat_n(' ', n));
                    }
                    1 => {
                        let spaces = s[ls..].iter().take(n).take_while(|c| **c == ' ').count();
                        s.drain(ls..ls + spaces);
                    }
                    2 => {
                        let spaces = s[ls..].iter().take_while(|c| **c == ' ').count();
                        s.splice(ls..ls + spaces.min(2), ['\t']);
                    }
                    _ => {
                        s.splice(ls..ls, ['\t']);
                    }
                }
            }
        }
        // Truncation.
        15 if len > 0 => s.truncate(at),
        // A span repeated many times: nesting, long sequences, alias chains.
        16 if grow => {
            let n = rng.small(12).min(len - at.min(len)).max(1);
            let piece: Vec<char> = if at + n <= len && rng.chance(50) {
                s[at..at + n].to_vec()
            } else {
                rng.pick(&[
                    "[",
                    "{",
                    "- ",
                    "[a, ",
                    "{a: ",
                    "a:\n ",
                    "!",
                    "&a ",
                    "*a, ",
                    "? ",
                    "(",
                    "Inverter: ",
                ])
                .chars()
                .collect()
            };
            let times = rng.pick(&[
                64usize, 65, 128, 255, 256, 257, 399, 400, 401, 1000, 5000, 20000,
            ]);
            let times = times.min((MAX_LEN / piece.len().max(1)).max(1));
            let repeated: Vec<char> = piece
                .iter()
                .copied()
                .cycle()
                .take(piece.len() * times)
                .collect();
            s.splice(at..at, repeated);
        }
        // Structures that reach the limits: deep block nesting, deep trees, alias bombs.
        17 if grow => {
            let (a, _) = line_at(s, at);
            let indent = s[a..].iter().take_while(|c| **c == ' ').count();
            let depth = rng.pick(&[100usize, 130, 200, 255, 256, 257, 300, 500]);
            let mut text = String::new();
            match rng.below(3) {
                0 => {
                    for d in 0..depth {
                        let _ = writeln!(text, "{}a{d}:", " ".repeat(indent + d));
                    }
                }
                1 => {
                    // Decorators nested `depth` deep, in flow style (no indentation to get wrong).
                    text.push_str(&" ".repeat(indent));
                    text.push_str("root: ");
                    for _ in 0..depth {
                        text.push_str("{ Inverter: { child: ");
                    }
                    text.push_str("AlwaysSuccess");
                    text.push_str(&" } }".repeat(depth));
                    text.push('\n');
                }
                _ => {
                    // Each level aliases the one before ten times: 10^levels nodes expanded.
                    let levels = rng.range(2, 8);
                    let _ = write!(
                        text,
                        "{}blackboard: {{ l0: &l0 [a, a, a, a, a, a, a, a, a, a]",
                        " ".repeat(indent)
                    );
                    for l in 1..levels {
                        let p = format!("*l{}", l - 1);
                        let _ = write!(text, ", l{l}: &l{l} [{}]", [p.as_str(); 10].join(", "));
                    }
                    text.push_str(" }\n");
                }
            }
            s.splice(a..a, text.chars());
        }
        // Splicing with another seed.
        18 | 19 if !other.is_empty() => {
            let from = rng.below(other.len());
            if rng.chance(50) {
                s.truncate(at);
                s.extend_from_slice(&other[from..]);
            } else if grow {
                let n = rng.small(200).min(other.len() - from);
                s.splice(at..at, other[from..from + n].iter().copied());
            }
        }
        _ => {
            if len > 0 {
                let i = rng.below(len);
                s.remove(i);
            }
        }
    }
}

fn mutated(seed: &str, other: &str, rng: &mut Rng, tokens: &[&str], words: &[&str]) -> String {
    let mut s: Vec<char> = seed.chars().collect();
    let other: Vec<char> = other.chars().collect();
    let edits = match rng.below(100) {
        0..=3 => 0,
        4..=54 => 1,
        _ => rng.small(10),
    };
    for _ in 0..edits {
        mutate(&mut s, &other, rng, tokens, words);
    }
    s.into_iter().collect()
}

/// A mutation of two texts, each either fresh from `fresh` (`percent` of the time) or one of
/// `pool`, spliced and edited with `tokens` and `words`.
fn mutated_pick(
    pool: &[String],
    percent: u64,
    fresh: impl Fn(&mut Rng) -> String,
    (tokens, words): (&[&str], &[&str]),
    rng: &mut Rng,
) -> String {
    let pick = |rng: &mut Rng| -> String {
        if rng.chance(percent) {
            fresh(rng)
        } else {
            pool[rng.below(pool.len())].clone()
        }
    };
    let seed = pick(rng);
    let other = pick(rng);
    mutated(&seed, &other, rng, tokens, words)
}

fn gen_tree_input(seeds: &Seeds, rng: &mut Rng) -> String {
    mutated_pick(&seeds.trees, 30, mission, (TOKENS, WORDS), rng)
}

fn gen_doubles_input(seeds: &Seeds, rng: &mut Rng) -> String {
    mutated_pick(&seeds.doubles, 30, gen_doubles, (TOKENS, WORDS), rng)
}

fn gen_expr_input(seeds: &Seeds, rng: &mut Rng) -> String {
    mutated_pick(
        &seeds.exprs,
        40,
        |rng| gen_expr(rng, 4),
        (EXPR_TOKENS, EXPR_TOKENS),
        rng,
    )
}

// ---------------------------------------------------------------------------------------------
// The tests.
// ---------------------------------------------------------------------------------------------

#[test]
fn mutated_tree_texts_never_panic_overflow_or_hang() {
    fuzz(&Target {
        name: "tree",
        default_cases: 1500,
        generate: gen_tree_input,
        run: run_tree_text,
        regressions: TREE_REGRESSIONS,
    });
}

#[test]
fn mutated_doubles_texts_never_panic_overflow_or_hang() {
    fuzz(&Target {
        name: "doubles",
        default_cases: 1000,
        generate: gen_doubles_input,
        run: run_doubles_text,
        regressions: DOUBLES_REGRESSIONS,
    });
}

#[test]
fn mutated_expressions_never_panic_overflow_or_hang() {
    fuzz(&Target {
        name: "expression",
        default_cases: 2000,
        generate: gen_expr_input,
        run: run_expression,
        regressions: EXPR_REGRESSIONS,
    });
}

/// The generated seeds are what they claim: missions that validate, build and run.
#[test]
fn generated_missions_and_doubles_are_valid() {
    let w = World::new();
    for case in 0..200 {
        let mut rng = Rng::for_case(1, "mission", case);
        let text = mission(&mut rng);
        assert_eq!(w.problems(&text), Vec::<String>::new(), "{text}");
        let clock = VirtualClock::new();
        let tree = w
            .try_tree(&text, Arc::new(clock.clone()), &[])
            .unwrap_or_else(|d| panic!("{d}\n{text}"));
        drive(tree, &clock, 40);
        let d = gen_doubles(&mut rng);
        assert!(parse_doubles("d.yaml", &d).is_ok(), "{d}");
        let e = gen_expr(&mut rng, 4);
        assert!(Expr::parse(&e).is_ok(), "{e}");
    }
    let (doc, diags) = yaml::load_str("board.yaml", &board_tree());
    assert!(diags.is_empty() && validate(&w.registry, &doc, &[]).is_empty());
    for (name, tree) in doubles_trees() {
        assert_eq!(w.problems(tree), Vec::<String>::new(), "{name}");
    }
}

/// A chain of trees that each call the next twice, as `tests/corpus/trees/exponential_calls.yaml`
/// but longer: every tree expands to the node limit, so a validator that checks each tree on its
/// own does `trees x max_nodes` work (found by this fuzzer: the corpus file's mutations took
/// 1-8 s each in the dev profile and over 10 s under libFuzzer; 300 trees, 25 KB, took a minute).
/// The file must be refused at once, as it is by `build`, which checks the main tree only.
#[test]
fn many_trees_at_the_node_limit_validate_without_a_hang() {
    let mut text = String::from("trees:\n");
    let n = 100;
    for i in 0..n {
        let name = if i == 0 {
            "main".to_string()
        } else {
            format!("t{i}")
        };
        let next = i + 1;
        let _ = writeln!(
            text,
            "  {name}: {{ root: {{ Sequence: [ SubTree: {{ tree: t{next} }}, SubTree: {{ tree: t{next} }} ] }} }}"
        );
    }
    let _ = writeln!(text, "  t{n}: {{ root: AlwaysSuccess }}");
    let timeout = config(0).timeout;
    if let Err(e) = run_guarded("text_fuzz many trees".into(), &text, run_tree_text, timeout) {
        panic!(
            "{e:?} for {n} trees that each call the next twice ({} bytes)",
            text.len()
        );
    }
}

/// The same chain with unknown node kinds in its last tree, which is reached 2^30 times: nodes
/// of an unknown kind were not charged to the node budget (they are since), so each instance of
/// the tree until the budget was spent added one diagnostic (and a suggestion search) per unknown
/// node. Found by this
/// fuzzer (case 18423 of the tree target, `AlwayHSuccess` in `t30`: 2.4 s in the dev profile,
/// 71 s under libFuzzer); with 100 unknown kinds, 3 KB, `validate` took 42 s and `build` 24 s
/// in the dev profile, with 2 GB resident. The file must be refused at once.
#[test]
fn unknown_kinds_in_a_tree_reached_a_billion_times_validate_without_a_hang() {
    let mut text = String::from("trees:\n");
    let n = 30;
    for i in 0..n {
        let name = if i == 0 {
            "main".to_string()
        } else {
            format!("t{i}")
        };
        let next = i + 1;
        let _ = writeln!(
            text,
            "  {name}: {{ root: {{ Sequence: [ SubTree: {{ tree: t{next} }}, SubTree: {{ tree: t{next} }} ] }} }}"
        );
    }
    let unknowns: Vec<String> = (0..30).map(|i| format!("Zq{i}")).collect();
    let _ = writeln!(
        text,
        "  t{n}: {{ root: {{ Sequence: [ {} ] }} }}",
        unknowns.join(", ")
    );
    let started = Instant::now();
    if let Err(e) = run_guarded(
        "text_fuzz unknown kinds".into(),
        &text,
        run_tree_text,
        config(0).timeout,
    ) {
        panic!(
            "{e:?} for 30 unknown kinds in a tree reached 2^30 times ({} bytes)",
            text.len()
        );
    }
    eprintln!(
        "30 unknown kinds reached 2^30 times: {:?}",
        started.elapsed()
    );
}

/// A failing input is reported as one: the harness catches a panic and times out a hang.
#[test]
fn the_harness_catches_panics_and_hangs() {
    fn panics(text: &str) -> &'static str {
        assert!(!text.contains("boom"), "found boom");
        "ok"
    }
    fn hangs(text: &str) -> &'static str {
        if text.contains("spin") {
            std::thread::sleep(Duration::from_secs(2));
        }
        "ok"
    }
    let err = run_guarded(
        "text_fuzz-min self-test".into(),
        "a boom b",
        panics,
        Duration::from_secs(5),
    )
    .unwrap_err();
    assert!(
        matches!(&err, Failure::Panic { message, location, .. } if message == "found boom" && location.contains("text_fuzz.rs")),
        "{err:?}"
    );
    let small = minimise(
        "xxxxxx\nyyy boom zzz\nwwww",
        &err,
        panics,
        Duration::from_secs(5),
    );
    assert_eq!(small, "boom");
    assert!(matches!(
        run_guarded(
            "text_fuzz-min self-test".into(),
            "spin",
            hangs,
            Duration::from_millis(100)
        ),
        Err(Failure::Hang(_))
    ));
    assert!(
        run_guarded(
            "text_fuzz-min self-test".into(),
            "ok",
            hangs,
            Duration::from_secs(5)
        )
        .is_ok()
    );
}
