//! The built-in nodes, with BehaviorTree.CPP v4 semantics. Each file's docs state where and why
//! a node deliberately differs.

mod branch;
mod decorators;
mod leaves;
mod loops;
mod once;
mod parallel;
mod reactive;
mod sequence;
mod switch;
pub(crate) mod timer;
mod timing;

pub(crate) use leaves::SubTreeNode;

use crate::count::Count;
use crate::error::BuildError;
use crate::ports::{Direction, PortSpec};
use crate::registry::{Children, NodeKind, Registry};
use crate::status::Status;
use crate::tree_info::Category;
use decorators::{MapStatus, Mapping};
use serde_json::json;
use timer::Timer;

/// Name of the subtree node kind, handled by the builder itself.
pub const SUBTREE: &str = "SubTree";

/// `Precondition`'s `else`: the status it returns when the condition is false.
fn precondition_else(text: &str) -> Result<Status, BuildError> {
    Status::parse(text)
        .filter(|s| s.is_completed())
        .ok_or_else(|| {
            BuildError::Invalid(format!("`else: {text}` is not success, failure or skipped"))
        })
}

fn add(r: &mut Registry, kind: NodeKind) {
    r.replace(kind);
}

pub(crate) fn register_builtins(r: &mut Registry) {
    use Category::*;
    add(
        r,
        NodeKind::new(
            "Sequence",
            Control,
            "Ticks children in order; fails as soon as one fails, succeeds when all succeed. A \
             running child is resumed without re-ticking the earlier ones.",
        )
        .behavior(|_| Ok(sequence::Ordered::new(sequence::Order::Sequence))),
    );
    add(
        r,
        NodeKind::new(
            "SequenceWithMemory",
            Control,
            "Like Sequence, but after a failure the next tick resumes at the failed child instead \
             of the first.",
        )
        .behavior(|_| Ok(sequence::Ordered::new(sequence::Order::SequenceWithMemory))),
    );
    add(
        r,
        NodeKind::new(
            "ReactiveSequence",
            Control,
            "Ticks every child from the first on each tick; an earlier child failing halts the \
             running one (its cleanup completes before anything else starts).",
        )
        .behavior(|_| Ok(reactive::Reactive::new(false))),
    );
    add(
        r,
        NodeKind::new(
            "Fallback",
            Control,
            "Ticks children in order until one succeeds; fails when all fail.",
        )
        .behavior(|_| Ok(sequence::Ordered::new(sequence::Order::Fallback))),
    );
    add(
        r,
        NodeKind::new(
            "ReactiveFallback",
            Control,
            "Ticks every child from the first on each tick; an earlier child succeeding halts \
             the running one.",
        )
        .behavior(|_| Ok(reactive::Reactive::new(true))),
    );
    add(
        r,
        NodeKind::new(
            "Parallel",
            Control,
            "Ticks all children each tick. Succeeds when success_count children succeeded, fails \
             when failure_count failed; then halts the ones still running.",
        )
        .port(
            PortSpec::input::<i64>(
                "success_count",
                "Successes needed (negative: all but n-1, so -1 is all)",
            )
            .default(json!(-1)),
        )
        .port(
            PortSpec::input::<i64>("failure_count", "Failures that make it fail").default(json!(1)),
        )
        .check(parallel::Parallel::check)
        .behavior(parallel::Parallel::build),
    );
    add(
        r,
        NodeKind::new(
            "IfThenElse",
            Control,
            "First child is the condition: Success runs the second child, Failure the third (or \
             fails when absent). Not reactive.",
        )
        .children(Children::Range {
            min: 2,
            max: Some(3),
        })
        .behavior(|_| Ok(branch::IfThenElse::default())),
    );
    add(
        r,
        NodeKind::new(
            "WhileDoElse",
            Control,
            "Reactive IfThenElse: the condition is checked every tick and a change halts the \
             running branch before the other starts.",
        )
        .children(Children::Range {
            min: 2,
            max: Some(3),
        })
        .behavior(|_| Ok(branch::WhileDoElse)),
    );
    add(
        r,
        NodeKind::new(
            "Switch",
            Control,
            "Runs the child whose entry in `cases` equals `variable`; the last child is the \
             default. Children: one per case, then the default.",
        )
        .port(PortSpec::any(
            "variable",
            Direction::In,
            "The value to match",
        ))
        .port(
            PortSpec::input::<Vec<serde_json::Value>>("cases", "Values to match, in child order")
                .literal_only(),
        )
        .children(Children::Range { min: 1, max: None })
        .check(switch::Switch::check)
        .behavior(switch::Switch::build),
    );
    for (name, mapping, doc) in [
        (
            "Inverter",
            Mapping::Invert,
            "Success becomes Failure and Failure becomes Success.",
        ),
        (
            "ForceSuccess",
            Mapping::ForceSuccess,
            "Any completion of the child is Success.",
        ),
        (
            "ForceFailure",
            Mapping::ForceFailure,
            "Any completion of the child is Failure.",
        ),
        (
            "KeepRunningUntilFailure",
            Mapping::KeepRunningUntilFailure,
            "Runs the child again each time it succeeds; fails when it fails.",
        ),
    ] {
        add(
            r,
            NodeKind::new(name, Decorator, doc).behavior(move |_| Ok(MapStatus(mapping))),
        );
    }
    add(
        r,
        NodeKind::new(
            "Repeat",
            Decorator,
            "Runs the child num_cycles times while it succeeds (-1: forever); fails when it \
             fails. One run per tick.",
        )
        .port(PortSpec::input::<Count>(
            "num_cycles",
            "How many successful runs (-1: no limit)",
        ))
        .behavior(|cfg| loops::Loop::build(cfg, "num_cycles", Status::Failure)),
    );
    add(
        r,
        NodeKind::new(
            "RetryUntilSuccessful",
            Decorator,
            "Runs the child until it succeeds, at most num_attempts times (-1: no limit). One \
             attempt per tick.",
        )
        .port(PortSpec::input::<Count>(
            "num_attempts",
            "Most attempts (-1: no limit)",
        ))
        .behavior(|cfg| loops::Loop::build(cfg, "num_attempts", Status::Success)),
    );
    add(
        r,
        NodeKind::new(
            "Timeout",
            Decorator,
            "Fails, halting the child, if it runs longer than msec.",
        )
        .port(PortSpec::input::<u64>("msec", "Time limit in milliseconds"))
        .behavior(|cfg| {
            Ok(timing::Timeout {
                msec: cfg.input("msec")?,
                timer: Timer::default(),
                deferred: Default::default(),
            })
        }),
    );
    add(
        r,
        NodeKind::new("Delay", Decorator, "Waits delay_msec, then runs the child.")
            .port(PortSpec::input::<u64>(
                "delay_msec",
                "Delay in milliseconds",
            ))
            .behavior(|cfg| {
                Ok(timing::Delay {
                    delay_msec: cfg.input("delay_msec")?,
                    timer: Timer::default(),
                    waited: false,
                })
            }),
    );
    add(
        r,
        NodeKind::new(
            "RunOnce",
            Decorator,
            "Runs the child to completion once; afterwards Skipped (or the first result when \
             then_skip is false).",
        )
        .port(
            PortSpec::input::<bool>("then_skip", "Skip after the first run")
                .default(json!(true))
                .literal_only(),
        )
        .behavior(|cfg| {
            Ok(once::RunOnce {
                then_skip: cfg.literal("then_skip")?.unwrap_or(true),
                result: None,
            })
        }),
    );
    add(
        r,
        NodeKind::new(
            "Precondition",
            Decorator,
            "Runs the child only if the expression `if` holds when it starts; otherwise returns \
             `else`.",
        )
        .port(PortSpec::expression(
            "if",
            "Condition over blackboard keys, e.g. `battery > 0.2 && mode == 'pick'`",
        ))
        .port(
            PortSpec::input::<String>("else", "Status when the condition is false")
                .default(json!("failure"))
                .literal_only(),
        )
        .check(|cfg| {
            if let Some(text) = cfg.literal::<String>("else")? {
                precondition_else(text)?;
            }
            Ok(())
        })
        .behavior(|cfg| {
            let condition = cfg
                .expression("if")?
                .ok_or_else(|| BuildError::Invalid("`if` is required".into()))?;
            let text: String = cfg.literal("else")?.unwrap_or_else(|| "failure".into());
            let otherwise = precondition_else(&text)?;
            Ok(once::Precondition {
                condition,
                otherwise,
                running: false,
            })
        }),
    );
    add(
        r,
        NodeKind::new("AlwaysSuccess", Action, "Succeeds.")
            .behavior(|_| Ok(leaves::Constant(Status::Success))),
    );
    add(
        r,
        NodeKind::new("AlwaysFailure", Action, "Fails.")
            .behavior(|_| Ok(leaves::Constant(Status::Failure))),
    );
    add(
        r,
        NodeKind::new("Sleep", Action, "Running for msec, then Success.")
            .port(PortSpec::input::<u64>("msec", "Duration in milliseconds"))
            .behavior(|cfg| {
                Ok(timing::SleepNode {
                    msec: cfg.input("msec")?,
                    timer: Timer::default(),
                })
            }),
    );
    add(
        r,
        NodeKind::new(
            "SetBlackboard",
            Action,
            "Writes `value` (a literal of the key's type, or another key) to `output_key`.",
        )
        .port(
            PortSpec::any("value", Direction::In, "The value to write").same_type_as("output_key"),
        )
        .port(PortSpec::any("output_key", Direction::Out, "The key to write, as {key}").required())
        .behavior(|cfg| {
            Ok(leaves::SetBlackboard {
                value: cfg.input_any("value")?,
                output_key: cfg.output_any("output_key")?,
            })
        }),
    );
    add(
        r,
        NodeKind::new(
            SUBTREE,
            Category::SubTree,
            "Runs the tree named `tree` in its own blackboard scope. Other keys remap the \
             subtree's keys: `target: \"{object}\"` makes its `target` the caller's `object`; a \
             literal sets it. `_autoremap: true` maps every other key to the caller's key of the \
             same name.",
        )
        .port(PortSpec::input::<String>("tree", "Name of the tree to run").literal_only())
        .port(
            PortSpec::input::<bool>("_autoremap", "Map unlisted keys to the caller's keys")
                .default(json!(false))
                .literal_only(),
        )
        .behavior(|_| Ok(SubTreeNode)),
    );
}
