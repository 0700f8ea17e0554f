//! The three kinds of leaf a user writes: sync conditions, sync actions, and async actions
//! (futures on tokio), and the adapters that make them tree nodes.
//!
//! An async action's future is polled by the tree itself, with the tree's waker: when the future
//! can make progress the tree ticks at once, and a run is deterministic on a virtual clock. On
//! halt the future is told through its [`ActionHandle`]; if it listens, the runner awaits its
//! cleanup (with a bound) before the tree ticks again, so an arm is stopped before the next
//! action starts. A future that never listens is simply dropped.

use crate::context::{ActionFuture, PendingHalt, TickCtx};
use crate::error::NodeError;
use crate::node::{Behavior, HaltResult, Node};
use crate::ports::Output;
use crate::status::Status;
use crate::value::{PortValue, Value};
use std::future::Future;
use std::pin::Pin;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::task::{Context, Poll, Waker};
use std::time::Duration;

/// A condition: checks something, never runs. Returns Success or Failure.
pub trait Condition: Send + 'static {
    /// True for Success.
    fn check(&mut self, ctx: &mut TickCtx<'_>) -> Result<bool, NodeError>;
}

impl<F> Condition for F
where
    F: FnMut(&mut TickCtx<'_>) -> Result<bool, NodeError> + Send + 'static,
{
    fn check(&mut self, ctx: &mut TickCtx<'_>) -> Result<bool, NodeError> {
        self(ctx)
    }
}

/// A synchronous action: does its work inside the tick. It may return Running to be ticked
/// again (a polled action, like BehaviorTree.CPP's StatefulActionNode).
pub trait SyncAction: Send + 'static {
    /// One tick: Success, Failure or Running.
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Result<Status, NodeError>;
    /// Called when halted while Running.
    fn halt(&mut self, _ctx: &mut TickCtx<'_>) {}
}

impl<F> SyncAction for F
where
    F: FnMut(&mut TickCtx<'_>) -> Result<Status, NodeError> + Send + 'static,
{
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Result<Status, NodeError> {
        self(ctx)
    }
}

/// An asynchronous action: `start` reads the inputs and returns the future that does the work.
pub trait AsyncAction: Send + 'static {
    /// Starts one run. The future returns Success or Failure; outputs are written through
    /// `handle` (from inside the future) or `ctx` (here).
    fn start(
        &mut self,
        ctx: &mut TickCtx<'_>,
        handle: ActionHandle,
    ) -> Result<ActionFuture, NodeError>;

    /// Longest time a halted run may spend cleaning up before it is dropped.
    fn halt_bound(&self) -> Duration {
        Duration::from_secs(3)
    }
}

/// Given to an async action's future: tells it when it is halted, and carries its outputs back
/// to the blackboard.
#[derive(Clone, Debug)]
pub struct ActionHandle {
    halt: Arc<HaltState>,
    outbox: Outbox,
    has_outputs: Arc<AtomicBool>,
}

/// Outputs written from inside a future, applied to the blackboard at the next tick.
type Outbox = Arc<Mutex<Vec<(crate::blackboard::SlotId, Box<dyn Value>)>>>;

#[derive(Debug, Default)]
struct HaltState {
    requested: AtomicBool,
    listening: AtomicBool,
    waker: Mutex<Option<Waker>>,
}

impl ActionHandle {
    fn new() -> ActionHandle {
        ActionHandle {
            halt: Arc::new(HaltState::default()),
            outbox: Arc::new(Mutex::new(Vec::new())),
            has_outputs: Arc::new(AtomicBool::new(false)),
        }
    }

    /// Has the tree halted this run?
    pub fn is_halted(&self) -> bool {
        self.halt.requested.load(Ordering::Acquire)
    }

    /// Completes when the tree halts this run. Awaiting it (typically in a `select!` against the
    /// work) declares that the action has cleanup to do: the runner then waits for the future to
    /// finish after a halt, up to the action's halt bound.
    pub fn halted(&self) -> Halted {
        self.halt.listening.store(true, Ordering::Release);
        Halted {
            state: self.halt.clone(),
        }
    }

    /// Writes an output; it reaches the blackboard at the next tick (or when the run completes).
    pub fn set<T: PortValue>(&self, port: Output<T>, value: T) {
        if let Some(slot) = port.slot {
            self.outbox
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .push((slot, Box::new(value)));
            self.has_outputs.store(true, Ordering::Release);
        }
    }

    fn request_halt(&self) {
        self.halt.requested.store(true, Ordering::Release);
        if let Some(w) = self
            .halt
            .waker
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .take()
        {
            w.wake();
        }
    }

    fn listening(&self) -> bool {
        self.halt.listening.load(Ordering::Acquire)
    }

    fn drain_outputs(&self, ctx: &mut TickCtx<'_>) {
        if !self.has_outputs.swap(false, Ordering::AcqRel) {
            return;
        }
        let items = std::mem::take(&mut *self.outbox.lock().unwrap_or_else(|e| e.into_inner()));
        for (slot, v) in items {
            ctx.set_slot(slot, v);
        }
    }
}

/// Future returned by [`ActionHandle::halted`].
#[derive(Debug)]
pub struct Halted {
    state: Arc<HaltState>,
}

impl Future for Halted {
    type Output = ();
    fn poll(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<()> {
        if self.state.requested.load(Ordering::Acquire) {
            return Poll::Ready(());
        }
        *self.state.waker.lock().unwrap_or_else(|e| e.into_inner()) = Some(cx.waker().clone());
        if self.state.requested.load(Ordering::Acquire) {
            Poll::Ready(())
        } else {
            Poll::Pending
        }
    }
}

pub(crate) struct ConditionLeaf<C>(pub C);

impl<C: Condition> Behavior for ConditionLeaf<C> {
    #[inline]
    fn tick(&mut self, ctx: &mut TickCtx<'_>, _children: &mut [Node]) -> Status {
        match self.0.check(ctx) {
            Ok(true) => Status::Success,
            Ok(false) => Status::Failure,
            Err(e) => {
                ctx.report(&e);
                Status::Failure
            }
        }
    }
}

pub(crate) struct SyncLeaf<A>(pub A);

impl<A: SyncAction> Behavior for SyncLeaf<A> {
    #[inline]
    fn tick(&mut self, ctx: &mut TickCtx<'_>, _children: &mut [Node]) -> Status {
        match self.0.tick(ctx) {
            Ok(Status::Idle) => {
                ctx.report(&NodeError::BadStatus(Status::Idle));
                Status::Failure
            }
            Ok(s) => s,
            Err(e) => {
                ctx.report(&e);
                Status::Failure
            }
        }
    }

    fn halt(&mut self, ctx: &mut TickCtx<'_>, _children: &mut [Node]) -> HaltResult {
        self.0.halt(ctx);
        HaltResult::Done
    }
}

pub(crate) struct AsyncLeaf<A> {
    action: A,
    run: Option<(ActionFuture, ActionHandle)>,
}

impl<A> AsyncLeaf<A> {
    pub(crate) fn new(action: A) -> Self {
        AsyncLeaf { action, run: None }
    }
}

fn outcome(ctx: &mut TickCtx<'_>, r: Result<Status, NodeError>) -> Status {
    match r {
        Ok(s @ (Status::Success | Status::Failure | Status::Skipped)) => s,
        Ok(s) => {
            ctx.report(&NodeError::BadStatus(s));
            Status::Failure
        }
        Err(e) => {
            ctx.report(&e);
            Status::Failure
        }
    }
}

impl<A: AsyncAction> Behavior for AsyncLeaf<A> {
    fn tick(&mut self, ctx: &mut TickCtx<'_>, _children: &mut [Node]) -> Status {
        if self.run.is_none() {
            let handle = ActionHandle::new();
            match self.action.start(ctx, handle.clone()) {
                Ok(f) => self.run = Some((f, handle)),
                Err(e) => {
                    ctx.report(&e);
                    return Status::Failure;
                }
            }
        }
        let (fut, handle) = self.run.as_mut().expect("started above");
        let mut cx = Context::from_waker(ctx.waker);
        let polled = fut.as_mut().poll(&mut cx);
        handle.drain_outputs(ctx);
        match polled {
            Poll::Pending => Status::Running,
            Poll::Ready(r) => {
                self.run = None;
                outcome(ctx, r)
            }
        }
    }

    fn halt(&mut self, ctx: &mut TickCtx<'_>, _children: &mut [Node]) -> HaltResult {
        let Some((mut fut, handle)) = self.run.take() else {
            return HaltResult::Done;
        };
        handle.request_halt();
        if !handle.listening() {
            return HaltResult::Done;
        }
        let mut cx = Context::from_waker(ctx.waker);
        match fut.as_mut().poll(&mut cx) {
            Poll::Ready(_) => HaltResult::Done,
            Poll::Pending => {
                let bound = self.action.halt_bound();
                ctx.halts.push(PendingHalt {
                    node: ctx.current,
                    future: fut,
                    deadline: ctx.now + bound,
                    bound,
                });
                HaltResult::Pending
            }
        }
    }
}
