//! `Sequence` and `SequenceWithMemory`: tick children in order until one fails.

use crate::context::TickCtx;
use crate::node::{Behavior, HaltResult, Node, halt_all, tick_child};
use crate::status::Status;

/// BehaviorTree.CPP v4 `Sequence` (`memory == false`) and `SequenceWithMemory`.
///
/// A running child is resumed on the next tick without re-ticking the earlier ones. A failing
/// child fails the sequence; `Sequence` then starts over from the first child, while
/// `SequenceWithMemory` retries from the child that failed. Skipped children are passed over; a
/// sequence whose children were all skipped is skipped.
#[derive(Debug, Default)]
pub(crate) struct Sequence {
    current: usize,
    skipped: usize,
    memory: bool,
}

impl Sequence {
    pub(crate) fn new(memory: bool) -> Sequence {
        Sequence {
            memory,
            ..Sequence::default()
        }
    }
}

impl Behavior for Sequence {
    fn tick(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> Status {
        while self.current < children.len() {
            let Some(s) = tick_child(&mut children[self.current], ctx) else {
                return Status::Running;
            };
            match s {
                Status::Running => return Status::Running,
                Status::Failure => {
                    if self.memory {
                        halt_all(&mut children[self.current..], ctx);
                    } else {
                        halt_all(children, ctx);
                        self.current = 0;
                    }
                    self.skipped = 0;
                    return Status::Failure;
                }
                Status::Skipped => {
                    self.skipped += 1;
                    self.current += 1;
                }
                Status::Success | Status::Idle => self.current += 1,
            }
        }
        let all_skipped = self.skipped == children.len();
        halt_all(children, ctx);
        self.current = 0;
        self.skipped = 0;
        if all_skipped {
            Status::Skipped
        } else {
            Status::Success
        }
    }

    fn halt(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> HaltResult {
        halt_all(children, ctx);
        self.current = 0;
        self.skipped = 0;
        HaltResult::Done
    }
}
