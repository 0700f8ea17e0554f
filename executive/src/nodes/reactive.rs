//! `ReactiveSequence` and `ReactiveFallback`: every tick starts again from the first child, so
//! conditions before a running action are re-checked while it runs.

use crate::context::TickCtx;
use crate::node::{Behavior, Deferred, HaltResult, Node, halt_all, halt_all_but, tick_child};
use crate::status::Status;

/// BehaviorTree.CPP v4 `ReactiveSequence` (`fallback == false`) and `ReactiveFallback`.
///
/// When a child returns Running every other child is halted (reset). When an earlier child
/// fails (sequence) or succeeds (fallback), the running child is halted and the node finishes;
/// if that halt has cleanup to await, the node returns Running and reports its result on the
/// tick after the cleanup completed, so nothing else in the tree starts before the running
/// action has really stopped. (BehaviorTree.CPP returns at once, before an asynchronous halt has
/// finished.)
#[derive(Debug, Default)]
pub(crate) struct Reactive {
    fallback: bool,
    deferred: Deferred,
}

impl Reactive {
    pub(crate) fn new(fallback: bool) -> Reactive {
        Reactive {
            fallback,
            deferred: Deferred::default(),
        }
    }
}

impl Behavior for Reactive {
    fn tick(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> Status {
        if let Some(s) = self.deferred.take() {
            return s;
        }
        // The status that ends the node early, and the one it ends with when every child is done.
        let (decisive, exhausted) = if self.fallback {
            (Status::Success, Status::Failure)
        } else {
            (Status::Failure, Status::Success)
        };
        let mut skipped = 0;
        for i in 0..children.len() {
            let Some(s) = tick_child(&mut children[i], ctx) else {
                return Status::Running;
            };
            match s {
                Status::Running => {
                    halt_all_but(children, i, ctx);
                    return Status::Running;
                }
                Status::Skipped => {
                    children[i].halt(ctx);
                    skipped += 1;
                }
                s if s == decisive => return self.deferred.finish(decisive, children, ctx),
                _ => {}
            }
        }
        let outcome = if skipped == children.len() {
            Status::Skipped
        } else {
            exhausted
        };
        self.deferred.finish(outcome, children, ctx)
    }

    fn halt(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> HaltResult {
        self.deferred.clear();
        halt_all(children, ctx);
        HaltResult::Done
    }
}
