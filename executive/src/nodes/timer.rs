//! A one-shot timer on the tree's clock, shared by `Timeout`, `Delay` and `Sleep`.

use crate::context::TickCtx;
use rosie_time::Sleep;
use std::task::Context;
use std::time::Duration;

/// Armed with a duration; expires on the first tick at or after its deadline. While armed it
/// keeps a clock sleep registered with the tree's waker, so the tree ticks when it is due.
#[derive(Default)]
pub(crate) struct Timer {
    deadline: Option<Duration>,
    sleep: Option<Sleep>,
}

impl Timer {
    pub(crate) fn is_armed(&self) -> bool {
        self.deadline.is_some()
    }

    pub(crate) fn arm(&mut self, ctx: &TickCtx<'_>, after: Duration) {
        let deadline = ctx.now() + after;
        self.deadline = Some(deadline);
        self.sleep = Some(ctx.clock().sleep_until(deadline));
    }

    /// Has it expired? Otherwise make sure the tree is woken when it does.
    pub(crate) fn expired(&mut self, ctx: &TickCtx<'_>) -> bool {
        let Some(deadline) = self.deadline else {
            return false;
        };
        if ctx.now() >= deadline {
            return true;
        }
        if let Some(sleep) = &mut self.sleep {
            let mut cx = Context::from_waker(ctx.waker());
            // Ready before the tick time says so only with a coarse clock: wait for the tick.
            let _ = sleep.as_mut().poll(&mut cx);
        }
        false
    }

    pub(crate) fn disarm(&mut self) {
        self.deadline = None;
        self.sleep = None;
    }
}
