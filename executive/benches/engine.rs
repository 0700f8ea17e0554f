//! Criterion benchmarks of the behaviour-tree engine, in the shapes BehaviorTree.CPP is usually
//! measured on (see `BENCHMARKS.md`):
//!
//! - `flat`: a Sequence of 1000 sync actions returning Success (time per tree tick; divide by 1000
//!   for the time per leaf-tick),
//! - `deep`: 100 nested Sequences with one leaf,
//! - `reactive`: a ReactiveSequence of 10 conditions and one async action that is Running for 99
//!   ticks and succeeds on the 100th,
//! - `ports`: a Sequence of 100 sync actions each reading `{x}` and writing `{y}` (f64; divide by
//!   100),
//! - `load`: parse, validate and build a 1000-node YAML tree,
//! - memory: bytes retained by a built 10,000-node tree, per node (printed, not timed: criterion
//!   cannot measure memory; a counting global allocator does), and the allocations one load of
//!   the `load` tree makes.
//!
//! Every ticked tree has two observers attached, as a real run has: `ConsoleObserver` (no tracing
//! subscriber is installed, so its DEBUG events are filtered out) and [`shapes::LogObserver`], which
//! appends every transition to a preallocated buffer like a mission log would.
//!
//! The allocator, leaves, observers and trees are in `support/shapes.rs`, shared with
//! `examples/engine_shapes.rs`, which runs each shape N times for an instruction count
//! (`benches/instructions.sh`).
//!
//! Run: `cargo bench -p rosie-executive --bench engine -- --warm-up-time 1 --measurement-time 3`.
//! With `BENCH_LEAK=1` the bench only builds the memory trees and leaks them, for
//! `valgrind --tool=dhat` to show at exit what each tree keeps and where it was allocated.

use criterion::{BatchSize, Criterion, Throughput, criterion_group};
use rosie_executive::{BuildOptions, Registry};
use std::hint::black_box;
use std::sync::atomic::Ordering;

// The counting allocator, the leaves, the observers and the trees, shared with
// `examples/engine_shapes.rs` (which counts the instructions of the same shapes).
#[path = "support/shapes.rs"]
mod shapes;

use shapes::{ALLOCATIONS, COUNTING, TickShape, allocated, build, mixed_yaml, observed, registry};

// ---------------------------------------------------------------------------------------------
// Benches.

fn tick_bench(c: &mut Criterion, shape: TickShape) {
    let reg = registry();
    let mut tree = observed(build(&reg, &shape.yaml));
    (shape.check)(&mut tree);
    let mut g = c.benchmark_group(shape.group);
    g.throughput(Throughput::Elements(shape.units_per_tick));
    g.bench_function("tick", |b| b.iter(|| black_box(tree.tick())));
    g.finish();
}

fn flat(c: &mut Criterion) {
    tick_bench(c, shapes::flat());
}

fn deep(c: &mut Criterion) {
    tick_bench(c, shapes::deep());
}

fn reactive(c: &mut Criterion) {
    tick_bench(c, shapes::reactive());
}

fn ports(c: &mut Criterion) {
    tick_bench(c, shapes::ports());
}

fn load(c: &mut Criterion) {
    let reg = registry();
    let yaml = mixed_yaml(111);
    assert_eq!(build(&reg, &yaml).info().len(), 1000);
    let mut g = c.benchmark_group("load_1000");
    g.throughput(Throughput::Elements(1000));
    g.bench_function("load_str+build", |b| {
        b.iter_batched(
            shapes::clock,
            |clock| shapes::load_and_build(&reg, black_box(&yaml), clock),
            BatchSize::SmallInput,
        )
    });
    // The phases apart, to see where the time goes: the parser's events alone, events into
    // positioned nodes (`read`), reader plus tree definitions (`load_str`), and checking plus
    // construction from a parsed document (`build`).
    g.bench_function("phase/events", |b| {
        b.iter(|| shapes::phase_events(black_box(&yaml)))
    });
    g.bench_function("phase/read", |b| {
        b.iter(|| shapes::phase_read(black_box(&yaml)))
    });
    g.bench_function("phase/load_str", |b| {
        b.iter(|| shapes::phase_load_str(black_box(&yaml)))
    });
    let (doc, _) = rosie_executive::yaml::load_str("bench.yaml", &yaml);
    g.bench_function("phase/build", |b| {
        b.iter_batched(
            shapes::clock,
            |clock| shapes::phase_build(&reg, black_box(&doc), clock),
            BatchSize::SmallInput,
        )
    });
    g.finish();
}

/// Bytes the built tree keeps (nodes, behaviours, node infos, blackboard), per node, with the
/// parsed document dropped and no observers attached.
fn retained_per_node(reg: &Registry, yaml: &str) -> (usize, usize, f64) {
    let clock = shapes::clock();
    COUNTING.store(true, Ordering::SeqCst);
    let base = allocated();
    let (doc, diags) = rosie_executive::yaml::load_str("bench.yaml", yaml);
    assert!(diags.is_empty());
    let tree = match rosie_executive::build(reg, &doc, BuildOptions::new(clock)) {
        Ok(t) => t,
        Err(d) => panic!("{d:?}"),
    };
    drop(doc);
    drop(diags);
    let bytes = (allocated() - base).max(0) as usize;
    COUNTING.store(false, Ordering::SeqCst);
    let nodes = tree.info().len();
    if std::env::var_os("BENCH_LEAK").is_some() {
        std::mem::forget(tree);
        return (bytes, nodes, bytes as f64 / nodes as f64);
    }
    drop(black_box(tree));
    (bytes, nodes, bytes as f64 / nodes as f64)
}

/// What the load bench loads, and the allocations one load makes (printed, not timed).
fn load_allocations(reg: &Registry) {
    let yaml = mixed_yaml(111);
    let clock = shapes::clock();
    COUNTING.store(true, Ordering::SeqCst);
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let (doc, diags) = rosie_executive::yaml::load_str("bench.yaml", &yaml);
    let parsed = ALLOCATIONS.load(Ordering::SeqCst);
    let tree = match rosie_executive::build(reg, &doc, BuildOptions::new(clock)) {
        Ok(t) => t,
        Err(d) => panic!("{d:?}"),
    };
    let built = ALLOCATIONS.load(Ordering::SeqCst);
    COUNTING.store(false, Ordering::SeqCst);
    assert!(diags.is_empty());
    let nodes = tree.info().len() as f64;
    println!(
        "load_1000: {} bytes of YAML, {nodes} nodes; allocations per node: {:.2} to read and \
         define ({} in all), {:.2} to validate and build ({})",
        yaml.len(),
        (parsed - before) as f64 / nodes,
        parsed - before,
        (built - parsed) as f64 / nodes,
        built - parsed,
    );
}

fn memory() {
    let reg = registry();
    load_allocations(&reg);
    // One throwaway build first, so lazily initialised statics are not counted.
    retained_per_node(&reg, &mixed_yaml(10));
    let (bytes, nodes, per) = retained_per_node(&reg, &mixed_yaml(1111));
    println!(
        "memory/mixed_10000: {bytes} bytes retained by a {nodes}-node tree = {per:.1} bytes/node"
    );
    let (bytes, nodes, per) = retained_per_node(&reg, &shapes::flat_file(9999));
    println!(
        "memory/flat_10000: {bytes} bytes retained by a {nodes}-node tree = {per:.1} bytes/node"
    );
}

criterion_group!(benches, flat, deep, reactive, ports, load);

fn main() {
    memory();
    if std::env::var_os("BENCH_LEAK").is_some() {
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
