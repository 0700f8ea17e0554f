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
//! subscriber is installed, so its DEBUG events are filtered out) and [`LogObserver`], which
//! appends every transition to a preallocated buffer like a mission log would.
//!
//! Run: `cargo bench -p rosie-executive --bench engine -- --warm-up-time 1 --measurement-time 3`.
//! With `BENCH_LEAK=1` the bench only builds the memory trees and leaks them, for
//! `valgrind --tool=dhat` to show at exit what each tree keeps and where it was allocated.

use criterion::{BatchSize, Criterion, Throughput, criterion_group};
use rosie_executive::{
    ActionFuture, ActionHandle, AsyncAction, BuildOptions, Category, Condition, ConsoleObserver,
    Input, NodeError, NodeKind, Observer, Output, PortSpec, Registry, Status, SyncAction, TickCtx,
    Transition, Tree,
};
use rosie_time::VirtualClock;
use std::alloc::{GlobalAlloc, Layout, System};
use std::future::Future;
use std::hint::black_box;
use std::pin::Pin;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicIsize, Ordering};
use std::task::{Context, Poll};
use std::time::Duration;

// ---------------------------------------------------------------------------------------------
// Counting allocator: bytes allocated minus bytes freed while counting is on. It counts only
// while the memory figure is measured, so that its atomic updates do not slow the timed benches
// (the load bench allocates a lot).

struct Counting;

static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCATED: AtomicIsize = AtomicIsize::new(0);
/// Allocations (and reallocations) made while counting.
static ALLOCATIONS: AtomicIsize = AtomicIsize::new(0);

#[inline]
fn count(delta: isize) {
    if COUNTING.load(Ordering::Relaxed) {
        ALLOCATED.fetch_add(delta, Ordering::Relaxed);
        if delta > 0 {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
    }
}

// SAFETY: every method forwards to `System` with the caller's arguments unchanged and only
// updates a counter besides.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded unchanged.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            count(layout.size() as isize);
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded unchanged.
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            count(layout.size() as isize);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged.
        unsafe { System.dealloc(ptr, layout) };
        count(-(layout.size() as isize));
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: forwarded unchanged.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            count(new_size as isize - layout.size() as isize);
            if new_size <= layout.size() && COUNTING.load(Ordering::Relaxed) {
                ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
            }
        }
        p
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocated() -> isize {
    ALLOCATED.load(Ordering::Relaxed)
}

// ---------------------------------------------------------------------------------------------
// Trivial leaves.

/// Sync action: Success at once.
struct Succeed;

impl SyncAction for Succeed {
    fn tick(&mut self, _ctx: &mut TickCtx<'_>) -> Result<Status, NodeError> {
        Ok(Status::Success)
    }
}

/// Condition: always true.
struct Holds;

impl Condition for Holds {
    fn check(&mut self, _ctx: &mut TickCtx<'_>) -> Result<bool, NodeError> {
        Ok(true)
    }
}

/// Sync action: `output = input + 1`.
struct AddOne {
    input: Input<f64>,
    output: Output<f64>,
}

impl SyncAction for AddOne {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Result<Status, NodeError> {
        let v: f64 = ctx.get(&self.input)?;
        ctx.set(&self.output, v + 1.0);
        Ok(Status::Success)
    }
}

/// Async action whose future is Pending `pending` times (waking its waker each time, as a future
/// that is not done yet does when it will be ready by the next tick) and then succeeds.
struct Countdown {
    pending: u32,
}

struct CountdownFuture {
    left: u32,
}

impl Future for CountdownFuture {
    type Output = Result<Status, NodeError>;

    fn poll(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Self::Output> {
        if self.left == 0 {
            return Poll::Ready(Ok(Status::Success));
        }
        self.left -= 1;
        cx.waker().wake_by_ref();
        Poll::Pending
    }
}

impl AsyncAction for Countdown {
    fn start(
        &mut self,
        _ctx: &mut TickCtx<'_>,
        _handle: ActionHandle,
    ) -> Result<ActionFuture, NodeError> {
        Ok(Box::pin(CountdownFuture { left: self.pending }))
    }
}

const REACTIVE_PENDING: u32 = 99;

fn registry() -> Registry {
    let mut r = Registry::with_builtins();
    r.register(
        NodeKind::new("Succeed", Category::Action, "Succeeds at once.")
            .sync_action(|_| Ok(Succeed)),
    )
    .expect("new kind");
    r.register(
        NodeKind::new("Holds", Category::Condition, "Always true.").condition(|_| Ok(Holds)),
    )
    .expect("new kind");
    r.register(
        NodeKind::new("AddOne", Category::Action, "Writes input + 1 to output.")
            .port(PortSpec::input::<f64>("input", "Value read"))
            .port(PortSpec::output::<f64>("output", "Value written"))
            .sync_action(|cfg| {
                Ok(AddOne {
                    input: cfg.input("input")?,
                    output: cfg.output("output")?,
                })
            }),
    )
    .expect("new kind");
    r.register(
        NodeKind::new(
            "Countdown",
            Category::Action,
            "Async: Running for 99 ticks, then Success.",
        )
        .async_action(|_| {
            Ok(Countdown {
                pending: REACTIVE_PENDING,
            })
        }),
    )
    .expect("new kind");
    r
}

// ---------------------------------------------------------------------------------------------
// Observers.

/// One log record.
#[derive(Clone, Copy)]
#[allow(dead_code)] // written, never read: the bench only measures the cost of logging.
struct Entry {
    time: Duration,
    node: u32,
    from: Status,
    to: Status,
}

/// A mission-log-like observer: appends every transition to a preallocated buffer, cleared when
/// full (a real log would hand the full buffer to a writer thread).
struct LogObserver {
    entries: Vec<Entry>,
}

const LOG_CAPACITY: usize = 1 << 20;

impl LogObserver {
    fn new() -> LogObserver {
        let mut entries = Vec::with_capacity(LOG_CAPACITY);
        // Touch every page once, so the bench sees a warm buffer rather than page faults.
        entries.resize(
            LOG_CAPACITY,
            Entry {
                time: Duration::ZERO,
                node: 0,
                from: Status::Idle,
                to: Status::Idle,
            },
        );
        entries.clear();
        LogObserver { entries }
    }
}

impl Observer for LogObserver {
    fn on_transition(&mut self, t: &Transition<'_>) {
        if self.entries.len() == LOG_CAPACITY {
            self.entries.clear();
        }
        self.entries.push(Entry {
            time: t.time,
            node: t.node.id.index() as u32,
            from: t.from,
            to: t.to,
        });
    }
}

// ---------------------------------------------------------------------------------------------
// Trees.

fn build(registry: &Registry, yaml: &str) -> Tree {
    let (doc, diags) = rosie_executive::yaml::load_str("bench.yaml", yaml);
    assert!(diags.is_empty(), "{diags:?}");
    let clock: Arc<dyn rosie_time::Clock> = Arc::new(VirtualClock::new());
    match rosie_executive::build(registry, &doc, BuildOptions::new(clock)) {
        Ok(t) => t,
        Err(d) => panic!("{d:?}"),
    }
}

fn observed(mut tree: Tree) -> Tree {
    tree.observe(Box::new(ConsoleObserver));
    tree.observe(Box::new(LogObserver::new()));
    tree
}

fn tree_file(blackboard: &str, root: &str) -> String {
    format!("main: bench\ntrees:\n  bench:\n{blackboard}    root:\n{root}")
}

/// `Sequence:` of `n` copies of `leaf` (a flow-style node), in block style.
fn flat_yaml(n: usize, leaf: &str) -> String {
    let mut root = String::from("      Sequence:\n");
    for _ in 0..n {
        root.push_str("        - ");
        root.push_str(leaf);
        root.push('\n');
    }
    root
}

fn deep_yaml(depth: usize) -> String {
    let mut node = String::from("Succeed");
    for _ in 0..depth {
        node = format!("{{ Sequence: [ {node} ] }}");
    }
    format!("      {}\n", &node[2..node.len() - 2])
}

fn reactive_yaml(conditions: usize) -> String {
    let mut root = String::from("      ReactiveSequence:\n");
    for _ in 0..conditions {
        root.push_str("        - Holds\n");
    }
    root.push_str("        - Countdown\n");
    root
}

/// A tree of `9 * groups + 1` nodes in the mix of a real mission file: a Sequence of groups, each
/// a Fallback of a condition, a Sequence of four actions (two with ports, one named), and a
/// RetryUntilSuccessful decorator with its action.
fn mixed_yaml(groups: usize) -> String {
    let mut s = String::from(
        "main: bench\ntrees:\n  bench:\n    description: generated mission-like tree\n    \
         blackboard: { x: 1.5 }\n    root:\n      Sequence:\n",
    );
    for g in 0..groups {
        s.push_str(&format!(
            "        - Fallback:
            name: group_{g}
            children:
              - Holds
              - Sequence:
                  - AddOne: {{ input: \"{{x}}\", output: \"{{y{g}}}\" }}
                  - Succeed
                  - AddOne: {{ name: step_{g}, input: 2.5, output: \"{{z}}\" }}
                  - Succeed
              - RetryUntilSuccessful:
                  num_attempts: 3
                  child: Succeed
"
        ));
    }
    s
}

// ---------------------------------------------------------------------------------------------
// Benches.

fn tick_bench(c: &mut Criterion, name: &str, yaml: &str, elements: u64, check: impl Fn(&mut Tree)) {
    let reg = registry();
    let mut tree = observed(build(&reg, yaml));
    check(&mut tree);
    let mut g = c.benchmark_group(name);
    g.throughput(Throughput::Elements(elements));
    g.bench_function("tick", |b| b.iter(|| black_box(tree.tick())));
    g.finish();
}

fn flat(c: &mut Criterion) {
    let yaml = tree_file("", &flat_yaml(1000, "Succeed"));
    tick_bench(c, "flat_1000", &yaml, 1000, |t| {
        assert_eq!(t.info().len(), 1001);
        assert_eq!(t.tick(), Status::Success);
        assert_eq!(t.tick(), Status::Success);
    });
}

fn deep(c: &mut Criterion) {
    let yaml = tree_file("", &deep_yaml(100));
    tick_bench(c, "deep_100", &yaml, 1, |t| {
        assert_eq!(t.info().len(), 101);
        assert_eq!(t.tick(), Status::Success);
        assert_eq!(t.tick(), Status::Success);
    });
}

fn reactive(c: &mut Criterion) {
    let yaml = tree_file("", &reactive_yaml(10));
    tick_bench(c, "reactive_10", &yaml, 1, |t| {
        assert_eq!(t.info().len(), 12);
        for run in 0..2 {
            for i in 0..REACTIVE_PENDING {
                assert_eq!(t.tick(), Status::Running, "run {run} tick {i}");
                assert!(t.is_woken());
            }
            assert_eq!(t.tick(), Status::Success);
        }
    });
}

fn ports(c: &mut Criterion) {
    let yaml = tree_file(
        "    blackboard: { x: 1.5 }\n",
        &flat_yaml(100, "AddOne: { input: \"{x}\", output: \"{y}\" }"),
    );
    tick_bench(c, "ports_100", &yaml, 100, |t| {
        assert_eq!(t.tick(), Status::Success);
        let bb = t.blackboard();
        let y = bb.find("bench", "y").expect("key y");
        let v = bb.get_as::<f64>(y).expect("y written");
        assert_eq!(*v, 2.5);
    });
}

fn load(c: &mut Criterion) {
    let reg = registry();
    let yaml = mixed_yaml(111);
    assert_eq!(build(&reg, &yaml).info().len(), 1000);
    let mut g = c.benchmark_group("load_1000");
    g.throughput(Throughput::Elements(1000));
    g.bench_function("load_str+build", |b| {
        b.iter_batched(
            || Arc::new(VirtualClock::new()) as Arc<dyn rosie_time::Clock>,
            |clock| {
                let (doc, diags) = rosie_executive::yaml::load_str("bench.yaml", black_box(&yaml));
                assert!(diags.is_empty());
                match rosie_executive::build(&reg, &doc, BuildOptions::new(clock)) {
                    Ok(t) => t,
                    Err(d) => panic!("{d:?}"),
                }
            },
            BatchSize::SmallInput,
        )
    });
    // The phases apart, to see where the time goes: the parser's events alone, events into
    // positioned nodes (`read`), reader plus tree definitions (`load_str`), and checking plus
    // construction from a parsed document (`build`).
    g.bench_function("phase/events", |b| {
        b.iter(|| {
            let mut parser = saphyr_parser::Parser::new_from_str(black_box(&yaml));
            let mut n = 0usize;
            while let Some(Ok(_)) = parser.next_event() {
                n += 1;
            }
            n
        })
    });
    g.bench_function("phase/read", |b| {
        b.iter(|| {
            let arena = rosie_yaml::Arena::for_text(yaml.len());
            rosie_yaml::read(black_box(&yaml), &arena, &rosie_yaml::Limits::default())
                .map(|r| r.root.line)
        })
    });
    g.bench_function("phase/load_str", |b| {
        b.iter(|| {
            rosie_executive::yaml::load_str("bench.yaml", black_box(&yaml))
                .1
                .len()
        })
    });
    let (doc, _) = rosie_executive::yaml::load_str("bench.yaml", &yaml);
    g.bench_function("phase/build", |b| {
        b.iter_batched(
            || Arc::new(VirtualClock::new()) as Arc<dyn rosie_time::Clock>,
            |clock| match rosie_executive::build(&reg, black_box(&doc), BuildOptions::new(clock)) {
                Ok(t) => t,
                Err(d) => panic!("{d:?}"),
            },
            BatchSize::SmallInput,
        )
    });
    g.finish();
}

/// Bytes the built tree keeps (nodes, behaviours, node infos, blackboard), per node, with the
/// parsed document dropped and no observers attached.
fn retained_per_node(reg: &Registry, yaml: &str) -> (usize, usize, f64) {
    let clock: Arc<dyn rosie_time::Clock> = Arc::new(VirtualClock::new());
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
    let clock: Arc<dyn rosie_time::Clock> = Arc::new(VirtualClock::new());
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
    let (bytes, nodes, per) = retained_per_node(&reg, &tree_file("", &flat_yaml(9999, "Succeed")));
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
