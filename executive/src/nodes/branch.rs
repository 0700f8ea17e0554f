//! `IfThenElse` and `WhileDoElse`: the first child is a condition that picks a branch.

use crate::context::TickCtx;
use crate::node::{Behavior, HaltResult, Node, halt_all, tick_child};
use crate::status::Status;

/// BehaviorTree.CPP v4 `IfThenElse`: the condition (first child) is ticked until it completes;
/// Success runs the second child, Failure the third (or fails when there is none). Once chosen,
/// the branch runs to completion without re-checking the condition.
#[derive(Debug, Default)]
pub(crate) struct IfThenElse {
    branch: Option<usize>,
}

impl Behavior for IfThenElse {
    fn tick(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> Status {
        let branch = match self.branch {
            Some(b) => b,
            None => {
                let Some(c) = tick_child(&mut children[0], ctx) else {
                    return Status::Running;
                };
                match c {
                    Status::Running => return Status::Running,
                    Status::Success => 1,
                    Status::Failure if children.len() == 3 => 2,
                    other => {
                        halt_all(children, ctx);
                        return other;
                    }
                }
            }
        };
        self.branch = Some(branch);
        let Some(s) = tick_child(&mut children[branch], ctx) else {
            return Status::Running;
        };
        if s != Status::Running {
            halt_all(children, ctx);
            self.branch = None;
        }
        s
    }

    fn halt(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> HaltResult {
        self.branch = None;
        halt_all(children, ctx);
        HaltResult::Done
    }
}

/// BehaviorTree.CPP v4 `WhileDoElse`: the reactive form. The condition is re-checked every tick;
/// when it changes, the running branch is halted (and its cleanup awaited) before the other
/// branch starts.
#[derive(Debug, Default)]
pub(crate) struct WhileDoElse;

impl Behavior for WhileDoElse {
    fn tick(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> Status {
        let Some(c) = tick_child(&mut children[0], ctx) else {
            return Status::Running;
        };
        let (run, stop) = match c {
            Status::Running => return Status::Running,
            Status::Success => (1, 2),
            Status::Failure => (2, 1),
            other => {
                halt_all(children, ctx);
                return other;
            }
        };
        if let Some(other) = children.get_mut(stop) {
            other.halt(ctx);
            if ctx.yielding() {
                return Status::Running;
            }
        }
        let Some(branch) = children.get_mut(run) else {
            halt_all(children, ctx);
            return Status::Failure;
        };
        let Some(s) = tick_child(branch, ctx) else {
            return Status::Running;
        };
        if s != Status::Running {
            halt_all(children, ctx);
        }
        s
    }
}
