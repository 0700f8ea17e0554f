//! Test nodes that log what they do, and helpers to load and run trees.

use rosie_executive::*;
use rosie_time::*;
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// What the test nodes did, with clock times in milliseconds.
#[derive(Clone, Default)]
pub struct Log(Arc<Mutex<Vec<String>>>);

impl Log {
    pub fn push(&self, clock: &dyn Clock, what: String) {
        let t = clock.now().as_millis();
        self.0.lock().unwrap().push(format!("{t} {what}"));
    }
    /// Entries without their times.
    pub fn events(&self) -> Vec<String> {
        self.0
            .lock()
            .unwrap()
            .iter()
            .map(|e| e.split_once(' ').unwrap().1.to_string())
            .collect()
    }
    /// Entries with their times.
    pub fn timed(&self) -> Vec<String> {
        self.0.lock().unwrap().clone()
    }
    pub fn count(&self, what: &str) -> usize {
        self.events().iter().filter(|e| *e == what).count()
    }
    pub fn index(&self, what: &str) -> usize {
        self.events()
            .iter()
            .position(|e| e == what)
            .unwrap_or_else(|| panic!("`{what}` not in {:?}", self.events()))
    }
    pub fn time_of(&self, what: &str) -> u128 {
        let i = self.index(what);
        self.timed()[i].split_once(' ').unwrap().0.parse().unwrap()
    }
}

pub struct World {
    pub registry: Registry,
    pub log: Log,
    pub gates: HashMap<String, Arc<AtomicBool>>,
}

fn status_of(text: &str) -> Result<Status, BuildError> {
    Status::parse(text).ok_or_else(|| BuildError::Invalid(format!("bad status `{text}`")))
}

struct Work {
    id: String,
    ms: u64,
    cleanup_ms: u64,
    result: Status,
    log: Log,
    clock: Arc<dyn Clock>,
}

impl AsyncAction for Work {
    fn start(
        &mut self,
        ctx: &mut TickCtx<'_>,
        handle: ActionHandle,
    ) -> Result<ActionFuture, NodeError> {
        let (id, log, clock) = (self.id.clone(), self.log.clone(), self.clock.clone());
        let (ms, cleanup_ms, result) = (self.ms, self.cleanup_ms, self.result);
        let start = ctx.now();
        log.push(&*clock, format!("start {id}"));
        Ok(Box::pin(async move {
            let work = clock.sleep_until(start + Duration::from_millis(ms));
            tokio::select! {
                _ = work => {
                    log.push(&*clock, format!("done {id}"));
                    Ok(result)
                }
                _ = handle.halted() => {
                    log.push(&*clock, format!("cleanup {id}"));
                    let t = clock.now();
                    clock.sleep_until(t + Duration::from_millis(cleanup_ms)).await;
                    log.push(&*clock, format!("cleaned {id}"));
                    Ok(Status::Failure)
                }
            }
        }))
    }

    fn halt_bound(&self) -> Duration {
        Duration::from_millis(500)
    }
}

impl World {
    pub fn new() -> World {
        World::with_gates(&[])
    }

    /// `gates` are conditions `Gate { id }` whose value the test flips.
    pub fn with_gates(gates: &[&str]) -> World {
        let log = Log::default();
        let gates: HashMap<String, Arc<AtomicBool>> = gates
            .iter()
            .map(|g| (g.to_string(), Arc::new(AtomicBool::new(true))))
            .collect();
        let mut registry = Registry::with_builtins();
        let l = log.clone();
        registry
            .register(
                NodeKind::new(
                    "Count",
                    Category::Action,
                    "Logs `tick id` and returns `result`.",
                )
                .port(PortSpec::input::<String>("id", "Name in the log"))
                .port(
                    PortSpec::input::<String>("result", "Status to return")
                        .default("success".into())
                        .literal_only(),
                )
                .sync_action(move |cfg| {
                    let id: String = cfg.literal("id")?.unwrap_or_default();
                    let result = status_of(&cfg.literal::<String>("result")?.unwrap_or_default())?;
                    let (log, clock) = (l.clone(), cfg.clock());
                    Ok(move |_ctx: &mut TickCtx<'_>| {
                        log.push(&*clock, format!("tick {id}"));
                        Ok(result)
                    })
                }),
            )
            .unwrap();
        let l = log.clone();
        registry
            .register(
                NodeKind::new(
                    "Work",
                    Category::Action,
                    "Works for `ms`; on halt cleans up for `cleanup_ms`.",
                )
                .port(PortSpec::input::<String>("id", "Name in the log").literal_only())
                .port(PortSpec::input::<u64>("ms", "Duration").literal_only())
                .port(
                    PortSpec::input::<u64>("cleanup_ms", "Cleanup duration")
                        .default(0.into())
                        .literal_only(),
                )
                .port(
                    PortSpec::input::<String>("result", "Status when done")
                        .default("success".into())
                        .literal_only(),
                )
                .async_action(move |cfg| {
                    Ok(Work {
                        id: cfg.literal("id")?.unwrap_or_default(),
                        ms: cfg.literal("ms")?.unwrap_or_default(),
                        cleanup_ms: cfg.literal("cleanup_ms")?.unwrap_or_default(),
                        result: status_of(&cfg.literal::<String>("result")?.unwrap_or_default())?,
                        log: l.clone(),
                        clock: cfg.clock(),
                    })
                }),
            )
            .unwrap();
        let g = gates.clone();
        registry
            .register(
                NodeKind::new(
                    "Gate",
                    Category::Condition,
                    "Success while the test keeps the gate open.",
                )
                .port(PortSpec::input::<String>("id", "Gate name").literal_only())
                .condition(move |cfg| {
                    let id: String = cfg.literal("id")?.unwrap_or_default();
                    let gate = g
                        .get(&id)
                        .cloned()
                        .ok_or_else(|| BuildError::Invalid(format!("no gate `{id}`")))?;
                    Ok(GateCheck(gate))
                }),
            )
            .unwrap();
        registry
            .register(
                NodeKind::new(
                    "IsTrue",
                    Category::Condition,
                    "Success when `value` is true.",
                )
                .port(PortSpec::input::<bool>("value", "The flag"))
                .condition(|cfg| {
                    let value: Input<bool> = cfg.input("value")?;
                    Ok(move |ctx: &mut TickCtx<'_>| ctx.get(&value))
                }),
            )
            .unwrap();
        registry
            .register(
                NodeKind::new("Double", Category::Action, "Writes 2 * value to out.")
                    .port(PortSpec::input::<f64>("value", "Input"))
                    .port(PortSpec::output::<f64>("out", "Output"))
                    .sync_action(|cfg| {
                        let value: Input<f64> = cfg.input("value")?;
                        let out: Output<f64> = cfg.output("out")?;
                        Ok(move |ctx: &mut TickCtx<'_>| {
                            let v = ctx.get(&value)?;
                            ctx.set(&out, 2.0 * v);
                            Ok(Status::Success)
                        })
                    }),
            )
            .unwrap();
        World {
            registry,
            log,
            gates,
        }
    }

    pub fn gate(&self, id: &str, open: bool) {
        self.gates[id].store(open, Ordering::SeqCst);
    }

    /// Builds the main tree of `yaml`, panicking with the diagnostics on error.
    pub fn tree(&self, yaml: &str, clock: Arc<dyn Clock>) -> Tree {
        self.try_tree(yaml, clock, &[])
            .unwrap_or_else(|d| panic!("{d}"))
    }

    pub fn try_tree(
        &self,
        yaml: &str,
        clock: Arc<dyn Clock>,
        doubles: &[Double],
    ) -> Result<Tree, Diagnostics> {
        let (doc, diags) = yaml::load_str("test.yaml", yaml);
        if !diags.is_empty() {
            return Err(diags);
        }
        let mut opts = BuildOptions::new(clock);
        opts.doubles = doubles;
        build(&self.registry, &doc, opts)
    }

    /// Every problem `validate` finds, one per line.
    pub fn problems(&self, yaml: &str) -> Vec<String> {
        let (doc, mut diags) = yaml::load_str("test.yaml", yaml);
        diags.0.extend(validate(&self.registry, &doc, &[]).0);
        diags.sort_dedup();
        diags.iter().map(ToString::to_string).collect()
    }
}

struct GateCheck(Arc<AtomicBool>);

impl Condition for GateCheck {
    fn check(&mut self, _ctx: &mut TickCtx<'_>) -> Result<bool, NodeError> {
        Ok(self.0.load(Ordering::SeqCst))
    }
}

/// A one-tree file around a root node.
pub fn main_tree(root: &str) -> String {
    let indented: String = root.lines().map(|l| format!("      {l}\n")).collect();
    format!("trees:\n  main:\n    root:\n{indented}")
}

/// Runs to completion on tokio's paused clock (tests start with `start_paused = true`).
pub async fn run_to_end(tree: &mut Tree) -> RunOutcome {
    run(tree, &RunOptions::default(), std::future::pending()).await
}

/// A recorder attached to `tree`.
pub fn record(tree: &mut Tree) -> Recorder {
    let r = Recorder::new(100_000);
    tree.observe(r.observer());
    r
}

/// The transitions a recorder saw, as `path from->to`.
pub fn transitions(tree: &Tree, r: &Recorder) -> Vec<String> {
    r.events()
        .into_iter()
        .filter_map(|e| match e {
            Recorded::Transition { node, from, to, .. } => {
                Some(format!("{} {from}->{to}", tree.info().node(node).path()))
            }
            _ => None,
        })
        .collect()
}

pub fn tokio_clock() -> Arc<dyn Clock> {
    Arc::new(TokioClock::new())
}
