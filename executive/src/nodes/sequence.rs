//! `Sequence`, `SequenceWithMemory` and `Fallback`: tick children in order until one decides.

use crate::context::TickCtx;
use crate::node::{Behavior, HaltResult, Node, halt_all, tick_child};
use crate::status::Status;

/// Which of the ordered composites.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Order {
    /// Stops at the first failure; after it, starts over from the first child.
    Sequence,
    /// Stops at the first failure; after it, resumes at the failed child.
    SequenceWithMemory,
    /// Stops at the first success.
    Fallback,
}

/// BehaviorTree.CPP v4 `Sequence`, `SequenceWithMemory` and `Fallback`.
///
/// A running child is resumed on the next tick without re-ticking the earlier ones. The first
/// child that fails (sequences) or succeeds (fallback) decides; when every child is done the
/// node succeeds (sequences) or fails (fallback). Skipped children are passed over; a node whose
/// children were all skipped is skipped.
#[derive(Debug)]
pub(crate) struct Ordered {
    order: Order,
    current: usize,
    skipped: usize,
}

impl Ordered {
    pub(crate) fn new(order: Order) -> Ordered {
        Ordered {
            order,
            current: 0,
            skipped: 0,
        }
    }

    /// The status that ends the node early, and the one it ends with when every child is done.
    fn outcomes(&self) -> (Status, Status) {
        match self.order {
            Order::Fallback => (Status::Success, Status::Failure),
            Order::Sequence | Order::SequenceWithMemory => (Status::Failure, Status::Success),
        }
    }
}

impl Behavior for Ordered {
    fn tick(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> Status {
        let (decisive, exhausted) = self.outcomes();
        while self.current < children.len() {
            let Some(s) = tick_child(&mut children[self.current], ctx) else {
                return Status::Running;
            };
            match s {
                Status::Running => return Status::Running,
                Status::Skipped => {
                    self.skipped += 1;
                    self.current += 1;
                }
                s if s == decisive => {
                    if self.order == Order::SequenceWithMemory {
                        halt_all(&mut children[self.current..], ctx);
                    } else {
                        halt_all(children, ctx);
                        self.current = 0;
                    }
                    self.skipped = 0;
                    return decisive;
                }
                _ => self.current += 1,
            }
        }
        let all_skipped = self.skipped == children.len();
        halt_all(children, ctx);
        self.current = 0;
        self.skipped = 0;
        if all_skipped {
            Status::Skipped
        } else {
            exhausted
        }
    }

    fn halt(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> HaltResult {
        halt_all(children, ctx);
        self.current = 0;
        self.skipped = 0;
        HaltResult::Done
    }
}
