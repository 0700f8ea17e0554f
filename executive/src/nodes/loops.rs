//! `Repeat` and `RetryUntilSuccessful`: run the child again after it succeeds or fails.

use crate::context::TickCtx;
use crate::count::Count;
use crate::error::BuildError;
use crate::node::{Behavior, HaltResult, Node, halt_all, tick_child};
use crate::ports::{Input, NodeConfig};
use crate::status::Status;

/// BehaviorTree.CPP v4 `Repeat` (`until == Failure`: repeat while the child succeeds, up to
/// `num_cycles`) and `RetryUntilSuccessful` (`until == Success`: retry while it fails, up to
/// `num_attempts`). -1 means without end.
///
/// Deliberate difference: one child run per tick. After each run the node returns Running and
/// asks for the next tick at once, so a loop over a synchronous child never blocks the tree (in
/// BehaviorTree.CPP it loops inside one tick, which hangs with -1) and halts reach it between
/// runs. The count is exact: the child runs `n` times, never `n + 1`.
pub(crate) struct Loop {
    limit: Input<Count>,
    /// The child status that ends the loop early and is passed up (Failure for Repeat).
    stop_on: Status,
    runs: u64,
}

impl Loop {
    pub(crate) fn build(
        cfg: &mut NodeConfig<'_>,
        port: &'static str,
        stop_on: Status,
    ) -> Result<Loop, BuildError> {
        Ok(Loop {
            limit: cfg.input(port)?,
            stop_on,
            runs: 0,
        })
    }
}

impl Behavior for Loop {
    fn tick(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> Status {
        let limit = match ctx.get(&self.limit) {
            Ok(n) => n,
            Err(e) => {
                ctx.report(&e);
                return Status::Failure;
            }
        };
        // The status the loop ends with when the limit is reached.
        let exhausted = if self.stop_on == Status::Failure {
            Status::Success
        } else {
            Status::Failure
        };
        if limit == Count::Limited(0) {
            return exhausted;
        }
        let child = &mut children[0];
        let Some(s) = tick_child(child, ctx) else {
            return Status::Running;
        };
        match s {
            Status::Running => Status::Running,
            Status::Skipped => {
                child.halt(ctx);
                self.runs = 0;
                Status::Skipped
            }
            s if s == self.stop_on => {
                child.halt(ctx);
                self.runs = 0;
                s
            }
            _ => {
                child.halt(ctx);
                self.runs += 1;
                if limit.reached(self.runs) {
                    self.runs = 0;
                    exhausted
                } else {
                    ctx.request_tick();
                    Status::Running
                }
            }
        }
    }

    fn halt(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> HaltResult {
        self.runs = 0;
        halt_all(children, ctx);
        HaltResult::Done
    }
}
