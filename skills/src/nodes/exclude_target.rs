//! `ExcludeTarget` and `TableIsClear`: the bookkeeping of clearing a table. A target the arm
//! cannot grasp for now is passed over (`SelectTarget`'s `exclude`) so the mission takes the next
//! one, which may open the way to it; and the mission is done only when a look finds the table
//! empty, not when a look failed for another reason.

use rosie_executive::{
    Category, Input, NodeError, NodeKind, Output, PortSpec, Status, SyncAction, TickCtx,
};

use crate::perception::ObjectGaussian;

use super::values::TableView;

/// Most positions `ExcludeTarget` keeps: a table holds far fewer objects.
const MAX_EXCLUDED: usize = 64;

pub(crate) fn exclude_kind() -> NodeKind {
    NodeKind::new(
        "ExcludeTarget",
        Category::Action,
        "Adds the target's position to `excluded`, for SelectTarget's `exclude` (keeps the newest 64).",
    )
    .port(PortSpec::input::<ObjectGaussian>("target", "The object to pass over"))
    .port(PortSpec::inout::<Vec<[f64; 3]>>(
        "excluded",
        "Positions passed over so far (robot base, m; initialise to [])",
    ))
    .sync_action(|cfg| {
        let out = cfg.output("excluded")?;
        Ok(ExcludeTarget {
            target: cfg.input("target")?,
            excluded_in: cfg.input("excluded")?,
            excluded_out: out,
        })
    })
}

struct ExcludeTarget {
    target: Input<ObjectGaussian>,
    excluded_in: Input<Vec<[f64; 3]>>,
    excluded_out: Output<Vec<[f64; 3]>>,
}

impl SyncAction for ExcludeTarget {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Result<Status, NodeError> {
        let m = ctx.get(&self.target)?.mean;
        let mut excluded = ctx.get(&self.excluded_in)?;
        excluded.push([m.x, m.y, m.z]);
        if excluded.len() > MAX_EXCLUDED {
            excluded.drain(..excluded.len() - MAX_EXCLUDED);
        }
        tracing::info!(
            "ExcludeTarget: passing over the object at ({:.2}, {:.2}, {:.2}) m for now",
            m.x,
            m.y,
            m.z
        );
        ctx.set(&self.excluded_out, excluded);
        Ok(Status::Success)
    }
}

pub(crate) fn clear_kind() -> NodeKind {
    NodeKind::new(
        "TableIsClear",
        Category::Condition,
        "Success when the view has no object on the table.",
    )
    .port(PortSpec::input::<TableView>("view", "What Perceive saw"))
    .condition(|cfg| {
        let view: Input<TableView> = cfg.input("view")?;
        Ok(move |ctx: &mut TickCtx<'_>| Ok(ctx.get_ref(&view)?.objects.is_empty()))
    })
}
