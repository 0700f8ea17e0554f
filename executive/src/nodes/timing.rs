//! The time-based nodes: `Timeout`, `Delay` and `Sleep`, on the tree's clock.

use super::timer::Timer;
use crate::context::TickCtx;
use crate::node::{Behavior, Deferred, HaltResult, Node, halt_all, tick_child};
use crate::ports::Input;
use crate::status::Status;
use std::time::Duration;

/// Arms `timer` for the milliseconds `port` holds, unless it is armed already. False (with the
/// error reported) when the port cannot be read.
fn arm_from(timer: &mut Timer, ctx: &mut TickCtx<'_>, port: &Input<u64>) -> bool {
    if timer.is_armed() {
        return true;
    }
    match ctx.get(port) {
        Ok(ms) => {
            timer.arm(ctx, Duration::from_millis(ms));
            true
        }
        Err(e) => {
            ctx.report(&e);
            false
        }
    }
}

/// BehaviorTree.CPP v4 `Timeout`: fails when the child runs longer than `msec`. The child is
/// halted, and its cleanup is awaited before `Timeout` reports Failure.
pub(crate) struct Timeout {
    pub(crate) msec: Input<u64>,
    pub(crate) timer: Timer,
    pub(crate) deferred: Deferred,
}

impl Behavior for Timeout {
    fn tick(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> Status {
        if let Some(s) = self.deferred.take() {
            return s;
        }
        if !arm_from(&mut self.timer, ctx, &self.msec) {
            return Status::Failure;
        }
        if self.timer.expired(ctx) {
            self.timer.disarm();
            return self.deferred.finish(Status::Failure, children, ctx);
        }
        let Some(s) = tick_child(&mut children[0], ctx) else {
            return Status::Running;
        };
        if s != Status::Running {
            self.timer.disarm();
            halt_all(children, ctx);
        }
        s
    }

    fn halt(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> HaltResult {
        self.timer.disarm();
        self.deferred.clear();
        halt_all(children, ctx);
        HaltResult::Done
    }
}

/// BehaviorTree.CPP v4 `Delay`: waits `delay_msec`, then ticks the child until it completes.
pub(crate) struct Delay {
    pub(crate) delay_msec: Input<u64>,
    pub(crate) timer: Timer,
    pub(crate) waited: bool,
}

impl Behavior for Delay {
    fn tick(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> Status {
        if !self.waited {
            if !arm_from(&mut self.timer, ctx, &self.delay_msec) {
                return Status::Failure;
            }
            if !self.timer.expired(ctx) {
                return Status::Running;
            }
            self.timer.disarm();
            self.waited = true;
        }
        let Some(s) = tick_child(&mut children[0], ctx) else {
            return Status::Running;
        };
        if s != Status::Running {
            self.waited = false;
            halt_all(children, ctx);
        }
        s
    }

    fn halt(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> HaltResult {
        self.timer.disarm();
        self.waited = false;
        halt_all(children, ctx);
        HaltResult::Done
    }
}

/// BehaviorTree.CPP v4 `Sleep`: Running for `msec`, then Success.
pub(crate) struct SleepNode {
    pub(crate) msec: Input<u64>,
    pub(crate) timer: Timer,
}

impl Behavior for SleepNode {
    fn tick(&mut self, ctx: &mut TickCtx<'_>, _children: &mut [Node]) -> Status {
        if !arm_from(&mut self.timer, ctx, &self.msec) {
            return Status::Failure;
        }
        if self.timer.expired(ctx) {
            self.timer.disarm();
            Status::Success
        } else {
            Status::Running
        }
    }

    fn halt(&mut self, _ctx: &mut TickCtx<'_>, _children: &mut [Node]) -> HaltResult {
        self.timer.disarm();
        HaltResult::Done
    }
}
