//! The engine bench's shapes (`benches/engine.rs`) run a given number of times, for counting
//! their instructions with callgrind, timing them side by side with BehaviorTree.CPP's reference
//! bench, and measuring memory in a fresh process.
//!
//! ```text
//! engine_shapes SHAPE N    run SHAPE's measured part N times (N ticks, or N loads), all inside
//!                          one `measured_*` function, and print how many units that is
//! engine_shapes time RUNS  RUNS timed runs of every ticked shape (median, min, max per unit) and
//!                          the loads, first in the fresh process, then again after the ticked
//!                          shapes' observers freed their buffers
//! engine_shapes mem        memory of a built 10,000-node flat tree (a Sequence of 9,999
//!                          actions), per node: RSS and heap, in this fresh process
//! engine_shapes mem-ports  the same with actions reading `{x}` and writing `{y}`
//! ```
//!
//! Ticked shapes, built as the bench builds them, with the bench's two observers attached
//! (`ConsoleObserver` and the log-like observer); `-bare` after a name: no observer.
//!
//! - `flat`: a Sequence of 1000 sync actions; units are leaf-ticks (1000 per tick),
//! - `deep`: 100 nested Sequences and one leaf; units are ticks,
//! - `reactive`: a ReactiveSequence of 10 conditions and an async action Running for 99 ticks,
//!   then Success; units are ticks (give N a multiple of 100 to count whole runs),
//! - `ports`: a Sequence of 100 actions reading f64 `{x}` and writing f64 `{y}`; units are
//!   leaf-ticks (100 per tick).
//!
//! Loads (`yaml::load_str` + `build`, the document dropped, the built trees dropped after the
//! measured function returns, as the bench does); units are loads:
//!
//! - `load`: a flat Sequence of 999 actions (1000 nodes, BehaviorTree.CPP's load shape),
//! - `load-mixed`: the bench's 1000-node mission-like tree (`load_1000/load_str+build`),
//! - `phase-events`, `phase-read`, `phase-load_str`, `phase-build`: the bench's phases of the
//!   mixed load (the parser's events; events into positioned nodes; reader plus tree definitions;
//!   checking and building from a parsed document).
//!
//! Counting only the measured part (`benches/instructions.sh` does this for every shape at two N
//! and takes the difference, so the setup cancels):
//!
//! ```sh
//! cargo build --release -p rosie-executive --example engine_shapes
//! valgrind --tool=callgrind --collect-atstart=no --toggle-collect='*measured_*' \
//!     target/release/examples/engine_shapes flat 20
//! ```

use rosie_executive::yaml::Document;
use rosie_executive::{BuildOptions, Registry, Status, Tree};
use rosie_time::Clock;
use std::hint::black_box;
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::Instant;

#[path = "../benches/support/shapes.rs"]
mod shapes;

use shapes::{ALLOCATIONS, COUNTING, TickShape, allocated, build, observed, registry};

// ---------------------------------------------------------------------------------------------
// The measured parts: everything callgrind counts is inside one of these.

/// Ticks `tree` `n` times; returns how many ticks finished with Success.
#[inline(never)]
fn measured_ticks(tree: &mut Tree, n: u64) -> u64 {
    let mut ok = 0;
    for _ in 0..n {
        if black_box(tree.tick()) == Status::Success {
            ok += 1;
        }
    }
    ok
}

/// One `load_str` + `build` of `yaml` per clock; the trees go to `out` (dropped by the caller,
/// outside the count, as criterion drops a batch's outputs outside the timing).
#[inline(never)]
fn measured_loads(reg: &Registry, yaml: &str, clocks: &[Arc<dyn Clock>], out: &mut Vec<Tree>) {
    for clock in clocks {
        out.push(shapes::load_and_build(reg, black_box(yaml), clock.clone()));
    }
}

/// The parser's events of `yaml`, `n` times (`phase/events`).
#[inline(never)]
fn measured_events(yaml: &str, n: u64) -> usize {
    (0..n).map(|_| shapes::phase_events(black_box(yaml))).sum()
}

/// Events into positioned nodes, `n` times (`phase/read`).
#[inline(never)]
fn measured_reads(yaml: &str, n: u64) -> u64 {
    (0..n)
        .map(|_| u64::from(shapes::phase_read(black_box(yaml))))
        .sum()
}

/// Reader plus tree definitions, the document dropped, `n` times (`phase/load_str`).
#[inline(never)]
fn measured_load_strs(yaml: &str, n: u64) -> usize {
    (0..n)
        .map(|_| shapes::phase_load_str(black_box(yaml)))
        .sum()
}

/// Checking and building from a parsed document, once per clock (`phase/build`).
#[inline(never)]
fn measured_builds(reg: &Registry, doc: &Document, clocks: &[Arc<dyn Clock>], out: &mut Vec<Tree>) {
    for clock in clocks {
        out.push(shapes::phase_build(reg, black_box(doc), clock.clone()));
    }
}

// ---------------------------------------------------------------------------------------------
// Shapes.

fn tick_shape(name: &str) -> Option<TickShape> {
    match name {
        "flat" => Some(shapes::flat()),
        "deep" => Some(shapes::deep()),
        "reactive" => Some(shapes::reactive()),
        "ports" => Some(shapes::ports()),
        _ => None,
    }
}

/// The built tree of a ticked shape, observed unless `bare`, checked (and so warmed up) as the
/// bench checks it before measuring.
fn ticked_tree(reg: &Registry, shape: &TickShape, bare: bool) -> Tree {
    let tree = build(reg, &shape.yaml);
    let mut tree = if bare { tree } else { observed(tree) };
    (shape.check)(&mut tree);
    tree
}

fn clocks(n: u64) -> Vec<Arc<dyn Clock>> {
    (0..n).map(|_| shapes::clock()).collect()
}

/// The 1000-node YAML of a load shape (`load` or `load-mixed`).
fn load_yaml(name: &str) -> String {
    if name == "load" {
        shapes::flat_file(999)
    } else {
        shapes::mixed_yaml(111)
    }
}

/// The shapes that load (rather than tick).
const LOAD_SHAPES: [&str; 6] = [
    "load",
    "load-mixed",
    "phase-events",
    "phase-read",
    "phase-load_str",
    "phase-build",
];

/// Runs `name`'s measured part `n` times; prints the units.
fn run_shape(name: &str, n: u64) -> Result<(), String> {
    let reg = registry();
    let (bare, base) = match name.strip_suffix("-bare") {
        Some(base) => (true, base),
        None => (false, name),
    };
    if let Some(shape) = tick_shape(base) {
        let mut tree = ticked_tree(&reg, &shape, bare);
        let t0 = Instant::now();
        let ok = measured_ticks(&mut tree, n);
        let ns = t0.elapsed().as_nanos() as f64;
        if base == "reactive" {
            assert_eq!(ok, n / 100, "one Success per 100 ticks");
        } else {
            assert_eq!(ok, n, "every tick a Success");
        }
        let units = n * shape.units_per_tick;
        println!(
            "{name} {n}: {units} units (divide Ir by this); bench group {}; {:.1} ns per unit \
             (not meaningful under valgrind)",
            shape.group,
            ns / units as f64
        );
        return Ok(());
    }
    if bare {
        return Err(format!("`{name}`: only ticked shapes have a -bare variant"));
    }
    if !LOAD_SHAPES.contains(&name) {
        return Err(format!("unknown shape `{name}`"));
    }
    let mixed = shapes::mixed_yaml(111);
    // A warm-up, as criterion's: one whole load of the tree before anything is measured. For the
    // mixed tree its 139 KB arena, mmapped and freed, also raises glibc's mmap threshold, as in
    // the bench; the flat tree's warm-up is the check below, in a process that never freed a
    // large block, as BehaviorTree.CPP's `btbench cg load`.
    if name != "load" {
        drop(build(&reg, &mixed));
    }
    let t0 = Instant::now();
    match name {
        "load" | "load-mixed" => {
            let yaml = load_yaml(name);
            let check = build(&reg, &yaml);
            assert_eq!(check.info().len(), 1000);
            drop(check);
            let clocks = clocks(n);
            let mut trees = Vec::with_capacity(n as usize);
            let t0 = Instant::now();
            measured_loads(&reg, &yaml, &clocks, &mut trees);
            let ns = t0.elapsed().as_nanos() as f64;
            assert_eq!(trees.len() as u64, n);
            println!(
                "{name} {n}: {n} units (divide Ir by this); {} bytes of YAML, {:.3} ms per load \
                 (not meaningful under valgrind)",
                yaml.len(),
                ns / n as f64 / 1e6
            );
            return Ok(());
        }
        "phase-events" => {
            black_box(measured_events(&mixed, n));
        }
        "phase-read" => {
            black_box(measured_reads(&mixed, n));
        }
        "phase-load_str" => {
            assert_eq!(measured_load_strs(&mixed, n), 0);
        }
        "phase-build" => {
            let (doc, _) = rosie_executive::yaml::load_str("bench.yaml", &mixed);
            let clocks = clocks(n);
            let mut trees = Vec::with_capacity(n as usize);
            let t0 = Instant::now();
            measured_builds(&reg, &doc, &clocks, &mut trees);
            let ns = t0.elapsed().as_nanos() as f64;
            assert_eq!(trees.len() as u64, n);
            println!(
                "{name} {n}: {n} units (divide Ir by this); {:.3} ms each (not meaningful under valgrind)",
                ns / n as f64 / 1e6
            );
            return Ok(());
        }
        _ => unreachable!("checked above"),
    }
    let ns = t0.elapsed().as_nanos() as f64;
    println!(
        "{name} {n}: {n} units (divide Ir by this); {:.3} ms each (not meaningful under valgrind)",
        ns / n as f64 / 1e6
    );
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Timed runs, as BehaviorTree.CPP's reference bench times its shapes (`btbench time RUNS`).

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn report(name: &str, unit: &str, v: &[f64]) {
    let min = v.iter().copied().fold(f64::INFINITY, f64::min);
    let max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let runs: Vec<String> = v.iter().map(|x| format!("{x:.3}")).collect();
    println!(
        "{name:<26} {unit:<3} median {:>10.3}  min {min:>10.3}  max {max:>10.3}  (n={})  runs: {}",
        median(v.to_vec()),
        v.len(),
        runs.join(" ")
    );
}

/// Minor page faults of this process so far (`/proc/self/stat`, field 10).
fn minor_faults() -> u64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // The command name (field 2) is in parentheses and may hold spaces: count after it.
    let after = stat.rsplit_once(')').map(|(_, rest)| rest).unwrap_or("");
    after
        .split_whitespace()
        .nth(7)
        .and_then(|f| f.parse().ok())
        .unwrap_or(0)
}

/// 3 warm-up loads and 46 timed ones of each load shape, each tree dropped before the next (the
/// drop timed apart), with the minor page faults per load.
fn time_loads(reg: &Registry, when: &str) {
    for name in ["load", "load-mixed"] {
        let yaml = load_yaml(name);
        let (mut load, mut unload) = (Vec::new(), Vec::new());
        let mut faults = 0;
        let mut trees = Vec::with_capacity(1);
        for i in 0..49 {
            let clocks = clocks(1);
            let f0 = minor_faults();
            let t0 = Instant::now();
            measured_loads(reg, &yaml, &clocks, &mut trees);
            let t1 = Instant::now();
            trees.clear();
            let t2 = Instant::now();
            if i >= 3 {
                faults += minor_faults() - f0;
                load.push((t1 - t0).as_secs_f64() * 1e3);
                unload.push((t2 - t1).as_secs_f64() * 1e3);
            }
        }
        report(&format!("{name} ({when})"), "ms", &load);
        report(&format!("un{name} ({when})"), "ms", &unload);
        println!(
            "{:<26}     {:.1} minor page faults per load and unload",
            format!("{name} ({when})"),
            faults as f64 / load.len() as f64
        );
    }
}

fn time_mode(runs: usize) {
    let reg = registry();
    // The loads first, while this process has not allocated and freed a large buffer yet.
    time_loads(&reg, "fresh");
    // (shape, bare, warm-up ticks, ticks per run): btbench's counts; reactive's runs are 100
    // ticks long here (101 there), so 10,000 and 200,000.
    let ticked = [
        ("flat", false, 1_000, 10_000),
        ("flat", true, 1_000, 10_000),
        ("deep", false, 10_000, 100_000),
        ("reactive", false, 10_000, 200_000),
        ("ports", false, 1_000, 50_000),
    ];
    for (name, bare, warm, ticks) in ticked {
        let shape = tick_shape(name).expect("a ticked shape");
        let mut tree = ticked_tree(&reg, &shape, bare);
        black_box(measured_ticks(&mut tree, warm));
        let mut v = Vec::with_capacity(runs);
        for _ in 0..runs {
            let t0 = Instant::now();
            let ok = measured_ticks(&mut tree, ticks);
            let ns = t0.elapsed().as_nanos() as f64;
            assert_eq!(
                ok,
                if name == "reactive" {
                    ticks / 100
                } else {
                    ticks
                }
            );
            v.push(ns / (ticks * shape.units_per_tick) as f64);
        }
        report(if bare { "flat-bare" } else { name }, "ns", &v);
    }
    // Every ticked tree above had a 24 MB log buffer, freed with the tree, as in the bench.
    time_loads(&reg, "after buffers");
}

// ---------------------------------------------------------------------------------------------
// Memory, as BehaviorTree.CPP's reference bench measures it (`btbench mem`).

/// glibc's `struct mallinfo2`.
#[repr(C)]
#[allow(dead_code)] // only the heap in use is read
struct MallInfo2 {
    arena: usize,
    ordblks: usize,
    smblks: usize,
    hblks: usize,
    hblkhd: usize,
    usmblks: usize,
    fsmblks: usize,
    uordblks: usize,
    fordblks: usize,
    keepcost: usize,
}

unsafe extern "C" {
    // SAFETY (both): glibc functions without preconditions.
    safe fn mallinfo2() -> MallInfo2;
    safe fn malloc_trim(pad: usize) -> i32;
}

/// Resident pages (`/proc/self/statm`) and heap bytes in use (mmapped blocks included).
fn rss_and_heap() -> (i64, i64) {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("statm");
    let pages: i64 = statm
        .split_whitespace()
        .nth(1)
        .and_then(|p| p.parse().ok())
        .expect("resident pages");
    let mi = mallinfo2();
    (pages, (mi.uordblks + mi.hblkhd) as i64)
}

fn mem_mode(ports: bool) {
    const PAGE: f64 = 4096.0;
    let reg = registry();
    let yaml = if ports {
        shapes::tree_file(
            shapes::PORT_BLACKBOARD,
            &shapes::flat_yaml(9999, shapes::PORT_LEAF),
        )
    } else {
        shapes::flat_file(9999)
    };
    drop(build(&reg, &shapes::flat_file(9)));
    malloc_trim(0);
    let (p0, h0) = rss_and_heap();
    COUNTING.store(true, Ordering::SeqCst);
    let (b0, a0) = (allocated(), ALLOCATIONS.load(Ordering::SeqCst));
    let (doc, diags) = rosie_executive::yaml::load_str("bench.yaml", &yaml);
    assert!(diags.is_empty());
    let tree = match rosie_executive::build(&reg, &doc, BuildOptions::new(shapes::clock())) {
        Ok(t) => t,
        Err(d) => panic!("{d:?}"),
    };
    let (p1, h1) = rss_and_heap();
    drop(doc);
    drop(diags);
    let (b2, a2) = (allocated(), ALLOCATIONS.load(Ordering::SeqCst));
    COUNTING.store(false, Ordering::SeqCst);
    malloc_trim(0);
    let (p2, h2) = rss_and_heap();
    let n = tree.info().len();
    assert_eq!(n, 10_000);
    let n = n as f64;
    println!(
        "{}: bytes/node RSS document alive {:.1}, RSS tree only {:.1}, heap document alive {:.1}, \
         heap tree only {:.1}, counted by the allocator (the bench's figure) {:.1}; {:.2} \
         allocations per node to load and build",
        if ports { "mem-ports" } else { "mem" },
        (p1 - p0) as f64 * PAGE / n,
        (p2 - p0) as f64 * PAGE / n,
        (h1 - h0) as f64 / n,
        (h2 - h0) as f64 / n,
        (b2 - b0) as f64 / n,
        (a2 - a0) as f64 / n,
    );
    black_box(tree);
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let result = match args.as_slice() {
        ["mem"] => {
            mem_mode(false);
            Ok(())
        }
        ["mem-ports"] => {
            mem_mode(true);
            Ok(())
        }
        ["time", runs] => match runs.parse() {
            Ok(runs) if runs > 0 => {
                time_mode(runs);
                Ok(())
            }
            _ => Err(format!("`{runs}`: not a number of runs")),
        },
        [shape, n] => match n.parse() {
            Ok(n) if n > 0 => run_shape(shape, n),
            _ => Err(format!("`{n}`: not a count")),
        },
        _ => Err(
            "usage: engine_shapes SHAPE N | time RUNS | mem | mem-ports \
             (SHAPE: flat, deep, reactive, ports, each also -bare; load, load-mixed, \
             phase-events, phase-read, phase-load_str, phase-build)"
                .to_string(),
        ),
    };
    if let Err(e) = result {
        eprintln!("engine_shapes: {e}");
        std::process::exit(2);
    }
}
