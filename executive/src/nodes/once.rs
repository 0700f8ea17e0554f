//! `RunOnce` and `Precondition`: decorators that decide whether the child runs at all.

use crate::context::TickCtx;
use crate::error::NodeError;
use crate::expr::Expr;
use crate::node::{Behavior, HaltResult, Node, halt_all, tick_child};
use crate::status::Status;

/// BehaviorTree.CPP v4 `RunOnce`: runs the child to completion once; afterwards it is Skipped
/// (`then_skip: true`, the default) or repeats the first result.
pub(crate) struct RunOnce {
    pub(crate) then_skip: bool,
    pub(crate) result: Option<Status>,
}

impl Behavior for RunOnce {
    fn tick(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> Status {
        if let Some(r) = self.result {
            return if self.then_skip { Status::Skipped } else { r };
        }
        let Some(s) = tick_child(&mut children[0], ctx) else {
            return Status::Running;
        };
        if s != Status::Running {
            self.result = Some(s);
            halt_all(children, ctx);
        }
        s
    }
}

/// BehaviorTree.CPP v4 `Precondition`: when it starts, checks `if`; true runs the child, false
/// returns `else` (Failure by default) without ticking it. Not re-checked while the child runs
/// (use `_while` on any node for that).
pub(crate) struct Precondition {
    pub(crate) condition: Expr,
    pub(crate) otherwise: Status,
    pub(crate) running: bool,
}

impl Behavior for Precondition {
    fn tick(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> Status {
        if !self.running {
            match self.condition.eval_bool(ctx.blackboard()) {
                Ok(true) => {}
                Ok(false) => return self.otherwise,
                Err(reason) => {
                    ctx.report(&NodeError::Expression {
                        expr: self.condition.text().to_string(),
                        reason,
                    });
                    return Status::Failure;
                }
            }
        }
        let Some(s) = tick_child(&mut children[0], ctx) else {
            return Status::Running;
        };
        self.running = s == Status::Running;
        if !self.running {
            halt_all(children, ctx);
        }
        s
    }

    fn halt(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> HaltResult {
        self.running = false;
        halt_all(children, ctx);
        HaltResult::Done
    }
}
