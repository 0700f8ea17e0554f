//! The status-mapping decorators: `Inverter`, `ForceSuccess`, `ForceFailure`,
//! `KeepRunningUntilFailure`.

use crate::context::TickCtx;
use crate::node::{Behavior, Node, tick_child};
use crate::status::Status;

/// Which mapping a [`MapStatus`] applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Mapping {
    /// Success <-> Failure.
    Invert,
    /// Any completion -> Success.
    ForceSuccess,
    /// Any completion -> Failure.
    ForceFailure,
    /// Success -> Running (and tick again), Failure -> Failure.
    KeepRunningUntilFailure,
}

/// One child; Running and Skipped pass through, completions are mapped. The child is reset when
/// it completes, as in BehaviorTree.CPP.
#[derive(Debug)]
pub(crate) struct MapStatus(pub Mapping);

impl Behavior for MapStatus {
    fn tick(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> Status {
        let child = &mut children[0];
        let Some(s) = tick_child(child, ctx) else {
            return Status::Running;
        };
        if matches!(s, Status::Running | Status::Skipped) {
            return s;
        }
        child.halt(ctx);
        match (self.0, s) {
            (Mapping::Invert, Status::Success) => Status::Failure,
            (Mapping::Invert, _) => Status::Success,
            (Mapping::ForceSuccess, _) => Status::Success,
            (Mapping::ForceFailure, _) => Status::Failure,
            (Mapping::KeepRunningUntilFailure, Status::Success) => {
                ctx.request_tick();
                Status::Running
            }
            (Mapping::KeepRunningUntilFailure, _) => Status::Failure,
        }
    }
}
