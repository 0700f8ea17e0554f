//! The runtime node: identity, status, behaviour and children, and the rules every node obeys on
//! tick and halt.
//!
//! A [`Node`] owns its children. Ticking a node calls its [`Behavior`] and reports the status
//! change to the observers; halting a running node halts its running descendants first (under
//! `Parallel` and through decorators too) and then resets it to Idle. An async action whose
//! cleanup is still running leaves a pending halt: the tick yields (every composite returns
//! Running at once, starting nothing) and the runner awaits the cleanup before it ticks again.

use crate::context::TickCtx;
use crate::error::NodeError;
use crate::expr::Expr;
use crate::status::Status;
use crate::tree_info::NodeId;

/// Whether a halt finished at once.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HaltResult {
    /// Done: the node is stopped.
    Done,
    /// Cleanup continues asynchronously; the runner awaits it before the next tick.
    Pending,
}

/// What a kind of node does. Built-in composites, decorators and leaf adapters implement it.
pub trait Behavior: Send {
    /// One tick. `children` are this node's children, in order. Must not return Idle.
    fn tick(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> Status;

    /// Stops a running node: halt running children, forget progress. The default halts every
    /// child.
    fn halt(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> HaltResult {
        halt_all(children, ctx);
        HaltResult::Done
    }
}

/// BehaviorTree.CPP v4's pre-conditions on any node (`_skip_if`, `_success_if`, `_failure_if`,
/// `_while`).
#[derive(Debug, Default)]
pub(crate) struct Guards {
    pub failure_if: Option<Expr>,
    pub success_if: Option<Expr>,
    pub skip_if: Option<Expr>,
    pub while_: Option<Expr>,
}

/// A node of a built tree.
pub struct Node {
    pub(crate) id: NodeId,
    pub(crate) status: Status,
    pub(crate) behavior: Box<dyn Behavior>,
    pub(crate) children: Vec<Node>,
    pub(crate) guards: Option<Box<Guards>>,
}

impl Node {
    pub(crate) fn new(id: NodeId, behavior: Box<dyn Behavior>, children: Vec<Node>) -> Node {
        Node {
            id,
            status: Status::Idle,
            behavior,
            children,
            guards: None,
        }
    }

    /// Pre-order id.
    pub fn id(&self) -> NodeId {
        self.id
    }

    /// Current status.
    pub fn status(&self) -> Status {
        self.status
    }

    /// Children.
    pub fn children(&self) -> &[Node] {
        &self.children
    }

    /// Ticks the node and reports its status change.
    #[inline]
    pub fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        let outer = std::mem::replace(&mut ctx.current, self.id);
        let mut status = match self.guards.is_some() {
            false => self.behavior.tick(ctx, &mut self.children),
            true => self.tick_guarded(ctx),
        };
        if status == Status::Idle {
            ctx.report(&NodeError::BadStatus(Status::Idle));
            status = Status::Failure;
        }
        ctx.current = outer;
        if status != self.status {
            ctx.transition(self.id, self.status, status);
            self.status = status;
        }
        status
    }

    fn tick_guarded(&mut self, ctx: &mut TickCtx<'_>) -> Status {
        let guards = self.guards.as_ref().expect("checked by caller");
        let idle = self.status != Status::Running;
        let eval = |e: &Expr, ctx: &mut TickCtx<'_>| -> Option<bool> {
            match e.eval_bool(ctx.bb) {
                Ok(b) => Some(b),
                Err(reason) => {
                    ctx.report(&NodeError::Expression {
                        expr: e.text().to_string(),
                        reason,
                    });
                    None
                }
            }
        };
        if idle {
            for (guard, outcome) in [
                (&guards.failure_if, Status::Failure),
                (&guards.success_if, Status::Success),
                (&guards.skip_if, Status::Skipped),
            ] {
                if let Some(e) = guard {
                    match eval(e, ctx) {
                        Some(true) => return outcome,
                        Some(false) => {}
                        None => return Status::Failure,
                    }
                }
            }
        }
        if let Some(e) = &guards.while_ {
            match eval(e, ctx) {
                Some(true) => {}
                Some(false) if idle => return Status::Skipped,
                Some(false) => {
                    // Interrupt the running node; a pending cleanup makes the tick yield.
                    if self.behavior.halt(ctx, &mut self.children) == HaltResult::Pending
                        || ctx.yielding()
                    {
                        return Status::Running;
                    }
                    return Status::Skipped;
                }
                None => return Status::Failure,
            }
        }
        self.behavior.tick(ctx, &mut self.children)
    }

    /// Halts a running node (its running descendants first) and resets a finished one to Idle.
    pub fn halt(&mut self, ctx: &mut TickCtx<'_>) {
        match self.status {
            Status::Idle => {}
            Status::Running => {
                let outer = std::mem::replace(&mut ctx.current, self.id);
                let r = self.behavior.halt(ctx, &mut self.children);
                ctx.current = outer;
                let from = self.status;
                self.status = Status::Idle;
                // A pending cleanup reports Running -> Idle when it completes.
                if r == HaltResult::Done {
                    ctx.transition(self.id, from, Status::Idle);
                }
            }
            from => {
                self.status = Status::Idle;
                ctx.transition(self.id, from, Status::Idle);
            }
        }
    }
}

/// Halts (or resets) every child.
pub fn halt_all(children: &mut [Node], ctx: &mut TickCtx<'_>) {
    for c in children {
        c.halt(ctx);
    }
}

/// Halts (or resets) every child except `keep`.
pub fn halt_all_but(children: &mut [Node], keep: usize, ctx: &mut TickCtx<'_>) {
    for (i, c) in children.iter_mut().enumerate() {
        if i != keep {
            c.halt(ctx);
        }
    }
}

/// Ticks a child; `None` when a pending halt makes the tick yield, so the caller must return
/// Running at once without acting on the child's status.
#[inline]
pub fn tick_child(child: &mut Node, ctx: &mut TickCtx<'_>) -> Option<Status> {
    let s = child.tick(ctx);
    if ctx.yielding() { None } else { Some(s) }
}

/// A decision a node made while a halt it caused is still cleaning up: returned on the tick
/// after the cleanup finished, so the halt completes before anything else happens.
#[derive(Debug, Default, Clone, Copy)]
pub struct Deferred(Option<Status>);

impl Deferred {
    /// Halts the running children and returns `outcome`, or Running if their cleanup must be
    /// awaited first (then `outcome` comes on the next tick from [`Deferred::take`]).
    pub fn finish(
        &mut self,
        outcome: Status,
        children: &mut [Node],
        ctx: &mut TickCtx<'_>,
    ) -> Status {
        halt_all(children, ctx);
        if ctx.yielding() {
            self.0 = Some(outcome);
            Status::Running
        } else {
            outcome
        }
    }

    /// The decision left from the previous tick, if any.
    pub fn take(&mut self) -> Option<Status> {
        self.0.take()
    }

    /// Forgets it (on halt).
    pub fn clear(&mut self) {
        self.0 = None;
    }
}
