//! The behaviour-tree engine of `rosie`. It knows nothing of robots.
//!
//! Trees are written in YAML ([`yaml`]), validated as a whole before anything runs ([`build`],
//! [`validate`]), and ticked by a [`Tree`] on the run's clock ([`rosie_time::Clock`]) it is given. Nodes follow
//! BehaviorTree.CPP v4 semantics (the node docs state each deliberate difference); the main ones
//! users rely on:
//!
//! - **Halts complete.** Halting a composite halts every running descendant (under `Parallel`
//!   and through decorators too). A halted async action is told so, and if it has cleanup to do
//!   the tree does not tick again until that cleanup finished (within a bound): no other node
//!   starts while an arm is still being stopped.
//! - **Typed blackboard.** Every key has one Rust type, checked when the tree loads; reads are an
//!   index and a downcast.
//! - **Errors that say where.** Every problem in a file is reported at once, with
//!   `file:line:column`, the node's path, what was expected and a suggestion.
//! - **Observers see everything**: every status transition and every blackboard write, with the
//!   tick's time.
//! - **Event-driven ticks**: a finished action or an expired timer ticks the tree at once; a
//!   maximum tick period bounds the wait otherwise.
//!
//! A node kind, a tree that uses it, and one tick:
//!
//! ```
//! use rosie_executive::*;
//! use rosie_time::VirtualClock;
//! use std::sync::Arc;
//!
//! let mut registry = Registry::with_builtins();
//! registry.register(
//!     NodeKind::new("scale", Category::Action, "Writes factor * value to out.")
//!         .port(PortSpec::input::<f64>("value", "Input"))
//!         .port(PortSpec::input::<f64>("factor", "Multiplier").default(2.0.into()))
//!         .port(PortSpec::output::<f64>("out", "Result"))
//!         .sync_action(|cfg| {
//!             let value: Input<f64> = cfg.input("value")?;
//!             let factor: Input<f64> = cfg.input("factor")?;
//!             let out: Output<f64> = cfg.output("out")?;
//!             Ok(move |ctx: &mut TickCtx<'_>| {
//!                 let v = ctx.get(&value)? * ctx.get(&factor)?;
//!                 ctx.set(&out, v);
//!                 Ok(Status::Success)
//!             })
//!         }),
//! )?;
//! let yaml = "trees:\n  main:\n    blackboard: { x: 1.5 }\n    root:\n      scale: { value: \"{x}\", out: \"{y}\" }\n";
//! let (doc, problems) = yaml::load_str("example.yaml", yaml);
//! assert!(problems.is_empty());
//! let mut tree = build(&registry, &doc, BuildOptions::new(Arc::new(VirtualClock::new())))?;
//! assert_eq!(tree.tick(), Status::Success);
//! let y = tree.blackboard().find("main", "y").unwrap();
//! assert_eq!(tree.blackboard().get_as::<f64>(y), Ok(&3.0));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

mod blackboard;
mod build;
mod check;
mod context;
mod count;
mod diagnostics;
mod doubles;
mod error;
pub mod expr;
mod interned;
mod leaf;
mod limits;
mod node;
mod nodes;
mod observer;
mod ports;
mod registry;
pub mod render;
mod resources;
mod runner;
pub mod schema;
mod status;
mod tree;
mod tree_info;
pub mod tree_recording;
mod value;
pub mod yaml;

pub use blackboard::{Blackboard, BlackboardError, KeyInfo, SlotId};
pub use build::{BuildOptions, build, plan};
pub use check::{validate, validate_with};
pub use context::{ActionFuture, TickCtx};
pub use count::{Count, NotACount};
pub use diagnostics::{Diagnostic, Diagnostics, FileName, Location, did_you_mean};
pub use doubles::{Double, load_doubles, parse_doubles, pattern_matches};
pub use error::{BuildError, NodeError};
pub use leaf::{ActionHandle, AsyncAction, Condition, Halted, SyncAction};
pub use limits::Limits;
pub use node::{Behavior, Deferred, HaltResult, Node, halt_all, halt_all_but, tick_child};
pub use nodes::SUBTREE;
pub use observer::{
    ConsoleObserver, Notice, Observer, Recorded, Recorder, Transition, TransitionBatch, Write,
};
pub use ports::{
    AnyInput, AnyOutput, Binding, Direction, Input, NodeConfig, Output, PortKind, PortSpec,
};
pub use registry::{
    Check, CheckCtx, Children, DuplicateKind, Factory, KindBuilder, NodeKind, Registry,
};
pub use resources::Resources;
pub use runner::{RunOptions, RunOutcome, run};
pub use status::Status;
pub use tree::{SetError, Tree};
pub use tree_info::{Category, NodeId, NodeInfo, TreeInfo};
pub use value::{PortValue, TypeInfo, Value};

/// Loads a tree file (and its includes) and builds its main tree with `registry`.
pub fn load(
    registry: &Registry,
    path: &std::path::Path,
    opts: BuildOptions<'_>,
) -> Result<Tree, Diagnostics> {
    let (doc, diags) = yaml::load_file_with(path, &opts.limits.yaml);
    if !diags.is_empty() {
        let mut all = diags;
        all.0
            .extend(validate_with(registry, &doc, opts.doubles, &opts.limits).0);
        all.sort_dedup();
        return Err(all);
    }
    build(registry, &doc, opts)
}
