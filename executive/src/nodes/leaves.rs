//! The built-in leaves: `AlwaysSuccess`, `AlwaysFailure`, `SetBlackboard`, and the pass-through
//! behaviour of `SubTree`.

use crate::context::TickCtx;
use crate::node::{Behavior, Node, tick_child};
use crate::ports::{AnyInput, AnyOutput};
use crate::status::Status;

/// Returns the same status every tick.
pub(crate) struct Constant(pub Status);

impl Behavior for Constant {
    #[inline]
    fn tick(&mut self, _ctx: &mut TickCtx<'_>, _children: &mut [Node]) -> Status {
        self.0
    }
}

/// BehaviorTree.CPP v4 `SetBlackboard`: copies `value` (a literal, converted to the key's type
/// when the tree loads, or another key of the same type) into `output_key`.
pub(crate) struct SetBlackboard {
    pub(crate) value: AnyInput,
    pub(crate) output_key: AnyOutput,
}

impl Behavior for SetBlackboard {
    fn tick(&mut self, ctx: &mut TickCtx<'_>, _children: &mut [Node]) -> Status {
        match ctx.get_value(&self.value).map(|v| v.clone_box()) {
            Ok(v) => {
                ctx.set_value(&self.output_key, v);
                Status::Success
            }
            Err(e) => {
                ctx.report(&e);
                Status::Failure
            }
        }
    }
}

/// The root of an instantiated subtree: ticks it and passes its status up. Its blackboard scope
/// and remapping were resolved when the tree was built.
pub(crate) struct SubTreeNode;

impl Behavior for SubTreeNode {
    #[inline]
    fn tick(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> Status {
        tick_child(&mut children[0], ctx).unwrap_or(Status::Running)
    }
}
