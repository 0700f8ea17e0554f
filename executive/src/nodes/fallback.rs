//! `Fallback`: tick children in order until one succeeds.

use crate::context::TickCtx;
use crate::node::{Behavior, HaltResult, Node, halt_all, tick_child};
use crate::status::Status;

/// BehaviorTree.CPP v4 `Fallback`: the first child that succeeds makes it succeed; if all fail
/// it fails. A running child is resumed on the next tick without re-ticking earlier ones.
#[derive(Debug, Default)]
pub(crate) struct Fallback {
    current: usize,
    skipped: usize,
}

impl Behavior for Fallback {
    fn tick(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> Status {
        while self.current < children.len() {
            let Some(s) = tick_child(&mut children[self.current], ctx) else {
                return Status::Running;
            };
            match s {
                Status::Running => return Status::Running,
                Status::Success => {
                    halt_all(children, ctx);
                    self.current = 0;
                    self.skipped = 0;
                    return Status::Success;
                }
                Status::Skipped => {
                    self.skipped += 1;
                    self.current += 1;
                }
                Status::Failure | Status::Idle => self.current += 1,
            }
        }
        let all_skipped = self.skipped == children.len();
        halt_all(children, ctx);
        self.current = 0;
        self.skipped = 0;
        if all_skipped {
            Status::Skipped
        } else {
            Status::Failure
        }
    }

    fn halt(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> HaltResult {
        halt_all(children, ctx);
        self.current = 0;
        self.skipped = 0;
        HaltResult::Done
    }
}
