//! What the engine bench (`benches/engine.rs`) and the instruction-count example
//! (`examples/engine_shapes.rs`) share, included by both with `#[path]`: the counting allocator,
//! the trivial leaves, the log-like observer, and the trees of every shape.

use rosie_executive::{
    ActionFuture, ActionHandle, AsyncAction, BuildOptions, Category, Condition, ConsoleObserver,
    Input, NodeError, NodeKind, Observer, Output, PortSpec, Registry, Status, SyncAction, TickCtx,
    Transition, Tree,
};
use rosie_time::{Clock, VirtualClock};
use std::alloc::{GlobalAlloc, Layout, System};
use std::future::Future;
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

pub static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCATED: AtomicIsize = AtomicIsize::new(0);
/// Allocations (and reallocations) made while counting.
pub static ALLOCATIONS: AtomicIsize = AtomicIsize::new(0);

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

pub fn allocated() -> isize {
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

pub const REACTIVE_PENDING: u32 = 99;

pub fn registry() -> Registry {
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
pub struct LogObserver {
    entries: Vec<Entry>,
}

const LOG_CAPACITY: usize = 1 << 20;

impl LogObserver {
    pub fn new() -> LogObserver {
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

/// A fresh clock for one tree.
pub fn clock() -> Arc<dyn Clock> {
    Arc::new(VirtualClock::new())
}

pub fn build(registry: &Registry, yaml: &str) -> Tree {
    let (doc, diags) = rosie_executive::yaml::load_str("bench.yaml", yaml);
    assert!(diags.is_empty(), "{diags:?}");
    match rosie_executive::build(registry, &doc, BuildOptions::new(clock())) {
        Ok(t) => t,
        Err(d) => panic!("{d:?}"),
    }
}

/// The parser's events of `yaml`, counted (`phase/events`).
pub fn phase_events(yaml: &str) -> usize {
    let mut parser = saphyr_parser::Parser::new_from_str(yaml);
    let mut n = 0;
    while let Some(Ok(_)) = parser.next_event() {
        n += 1;
    }
    n
}

/// Events into positioned nodes (`phase/read`): the root's line.
pub fn phase_read(yaml: &str) -> u32 {
    let arena = rosie_yaml::Arena::for_text(yaml.len());
    rosie_yaml::read(yaml, &arena, &rosie_yaml::Limits::default()).map_or(0, |r| r.root.line)
}

/// Reader plus tree definitions, the document dropped (`phase/load_str`): its problems.
pub fn phase_load_str(yaml: &str) -> usize {
    rosie_executive::yaml::load_str("bench.yaml", yaml).1.len()
}

/// Checking and building from a parsed document (`phase/build`).
pub fn phase_build(
    registry: &Registry,
    doc: &rosie_executive::yaml::Document,
    clock: Arc<dyn Clock>,
) -> Tree {
    match rosie_executive::build(registry, doc, BuildOptions::new(clock)) {
        Ok(t) => t,
        Err(d) => panic!("{d:?}"),
    }
}

/// `load_str` + `build` of `yaml` on `clock`, the document dropped: what the load bench times.
pub fn load_and_build(registry: &Registry, yaml: &str, clock: Arc<dyn Clock>) -> Tree {
    let (doc, diags) = rosie_executive::yaml::load_str("bench.yaml", yaml);
    assert!(diags.is_empty());
    match rosie_executive::build(registry, &doc, BuildOptions::new(clock)) {
        Ok(t) => t,
        Err(d) => panic!("{d:?}"),
    }
}

pub fn observed(mut tree: Tree) -> Tree {
    tree.observe(Box::new(ConsoleObserver));
    tree.observe(Box::new(LogObserver::new()));
    tree
}

pub fn tree_file(blackboard: &str, root: &str) -> String {
    format!("main: bench\ntrees:\n  bench:\n{blackboard}    root:\n{root}")
}

/// `Sequence:` of `n` copies of `leaf` (a flow-style node), in block style.
pub fn flat_yaml(n: usize, leaf: &str) -> String {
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

/// The ports shapes' leaf: reads f64 `{x}`, writes f64 `{y}`.
pub const PORT_LEAF: &str = "AddOne: { input: \"{x}\", output: \"{y}\" }";
/// The ports shapes' blackboard (the tree file's `blackboard:` line).
pub const PORT_BLACKBOARD: &str = "    blackboard: { x: 1.5 }\n";

/// A tree of `9 * groups + 1` nodes in the mix of a real mission file: a Sequence of groups, each
/// a Fallback of a condition, a Sequence of four actions (two with ports, one named), and a
/// RetryUntilSuccessful decorator with its action.
pub fn mixed_yaml(groups: usize) -> String {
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

/// The YAML of BehaviorTree.CPP's load shape: a flat Sequence of `n` actions.
pub fn flat_file(n: usize) -> String {
    tree_file("", &flat_yaml(n, "Succeed"))
}

// ---------------------------------------------------------------------------------------------
// Ticked shapes.

/// A ticked shape: the criterion group it is benched as, its tree file, how many units (leaf-ticks
/// or ticks) one tick is, and the checks run on the built tree before it is measured (which also
/// warm it up).
pub struct TickShape {
    pub group: &'static str,
    pub yaml: String,
    pub units_per_tick: u64,
    pub check: fn(&mut Tree),
}

/// A Sequence of 1000 sync actions (per leaf-tick).
pub fn flat() -> TickShape {
    TickShape {
        group: "flat_1000",
        yaml: flat_file(1000),
        units_per_tick: 1000,
        check: |t| {
            assert_eq!(t.info().len(), 1001);
            assert_eq!(t.tick(), Status::Success);
            assert_eq!(t.tick(), Status::Success);
        },
    }
}

/// 100 nested Sequences and one leaf (per tick).
pub fn deep() -> TickShape {
    TickShape {
        group: "deep_100",
        yaml: tree_file("", &deep_yaml(100)),
        units_per_tick: 1,
        check: |t| {
            assert_eq!(t.info().len(), 101);
            assert_eq!(t.tick(), Status::Success);
            assert_eq!(t.tick(), Status::Success);
        },
    }
}

/// A ReactiveSequence of 10 conditions and an async action Running for 99 ticks, then Success
/// (per tick). The checks leave the tree at the start of a run of 100 ticks.
pub fn reactive() -> TickShape {
    TickShape {
        group: "reactive_10",
        yaml: tree_file("", &reactive_yaml(10)),
        units_per_tick: 1,
        check: |t| {
            assert_eq!(t.info().len(), 12);
            for run in 0..2 {
                for i in 0..REACTIVE_PENDING {
                    assert_eq!(t.tick(), Status::Running, "run {run} tick {i}");
                    assert!(t.is_woken());
                }
                assert_eq!(t.tick(), Status::Success);
            }
        },
    }
}

/// A Sequence of 100 sync actions each reading f64 `{x}` and writing f64 `{y}` (per leaf-tick).
pub fn ports() -> TickShape {
    TickShape {
        group: "ports_100",
        yaml: tree_file(PORT_BLACKBOARD, &flat_yaml(100, PORT_LEAF)),
        units_per_tick: 100,
        check: |t| {
            assert_eq!(t.tick(), Status::Success);
            let bb = t.blackboard();
            let y = bb.find("bench", "y").expect("key y");
            let v = bb.get_as::<f64>(y).expect("y written");
            assert_eq!(*v, 2.5);
        },
    }
}
