//! `Parallel`: tick every child each tick; succeed or fail by thresholds.

use crate::context::TickCtx;
use crate::error::BuildError;
use crate::node::{Behavior, Deferred, HaltResult, Node, halt_all, tick_child};
use crate::ports::{Input, NodeConfig};
use crate::registry::CheckCtx;
use crate::status::Status;

/// BehaviorTree.CPP v4 `Parallel`.
///
/// `success_count` children must succeed for it to succeed, `failure_count` failures make it
/// fail (negative counts mean "all but n-1": -1 is all children). A finished child is not ticked
/// again until the node completes. When the node completes, its still-running children are
/// halted and their cleanup is awaited before it reports. A skipped child counts neither way but
/// can no longer help reach the success threshold.
pub(crate) struct Parallel {
    success_count: Input<i64>,
    failure_count: Input<i64>,
    done: Vec<Status>,
    deferred: Deferred,
}

impl Parallel {
    /// Literal thresholds must fit the children (keys are checked when read).
    pub(crate) fn check(cfg: &CheckCtx<'_>) -> Result<(), BuildError> {
        let n = cfg.children() as i64;
        for port in ["success_count", "failure_count"] {
            if let Some(&v) = cfg.literal::<i64>(port)?
                && threshold(v, n).is_none()
            {
                return Err(BuildError::Invalid(format!(
                    "`{port}: {v}` does not fit {n} children (use 1..={n} or -1..=-{n})"
                )));
            }
        }
        Ok(())
    }

    pub(crate) fn build(cfg: &mut NodeConfig<'_>) -> Result<Parallel, BuildError> {
        Ok(Parallel {
            success_count: cfg.input("success_count")?,
            failure_count: cfg.input("failure_count")?,
            done: vec![Status::Idle; cfg.children()],
            deferred: Deferred::default(),
        })
    }
}

/// Resolves a threshold: positive as is, negative counted from the number of children.
fn threshold(v: i64, n: i64) -> Option<usize> {
    let t = if v < 0 { n + 1 + v } else { v };
    (1..=n.max(1)).contains(&t).then_some(t as usize)
}

impl Behavior for Parallel {
    fn tick(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> Status {
        if let Some(s) = self.deferred.take() {
            return s;
        }
        let n = children.len();
        let read = |p: &Input<i64>, ctx: &mut TickCtx<'_>| match ctx.get(p) {
            Ok(v) => threshold(v, n as i64).ok_or_else(|| {
                crate::NodeError::failed(format!("`{}: {v}` does not fit {n} children", p.name))
            }),
            Err(e) => Err(e),
        };
        let (need_success, need_failure) = match (
            read(&self.success_count, ctx),
            read(&self.failure_count, ctx),
        ) {
            (Ok(s), Ok(f)) => (s, f),
            (Err(e), _) | (_, Err(e)) => {
                ctx.report(&e);
                return self.finish(Status::Failure, children, ctx);
            }
        };
        for i in 0..n {
            if self.done[i] != Status::Idle {
                continue;
            }
            let Some(s) = tick_child(&mut children[i], ctx) else {
                return Status::Running;
            };
            if s != Status::Running {
                self.done[i] = s;
            }
            let count = |st: Status| self.done.iter().filter(|&&d| d == st).count();
            let (succeeded, failed, skipped) = (
                count(Status::Success),
                count(Status::Failure),
                count(Status::Skipped),
            );
            if skipped == n {
                return self.finish(Status::Skipped, children, ctx);
            }
            if succeeded >= need_success {
                return self.finish(Status::Success, children, ctx);
            }
            if failed >= need_failure || n - failed - skipped < need_success {
                return self.finish(Status::Failure, children, ctx);
            }
        }
        Status::Running
    }

    fn halt(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> HaltResult {
        self.done.fill(Status::Idle);
        self.deferred.clear();
        halt_all(children, ctx);
        HaltResult::Done
    }
}

impl Parallel {
    fn finish(&mut self, outcome: Status, children: &mut [Node], ctx: &mut TickCtx<'_>) -> Status {
        self.done.fill(Status::Idle);
        self.deferred.finish(outcome, children, ctx)
    }
}
