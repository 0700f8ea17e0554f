//! `SelectTarget`: which perceived object to pick, and the rest as obstacles.
//!
//! By `largest` (most points: the object the camera sees best), `nearest` (to the arm's base,
//! the shortest reach), `index` (image order, as `Perceive` logged it) or `hint` (nearest to a
//! position the user gives, robot base frame). Nothing here knows what an object is called: a
//! mission works the same on objects it has never seen.

use nalgebra::Vector3;
use rosie_executive::{
    Category, Input, NodeError, NodeKind, Output, PortSpec, Status, SyncAction, TickCtx,
};

use crate::perception::ObjectGaussian;

use super::ports::optional;
use super::values::TableView;

/// How near (m, horizontally) an object's centre must be to an excluded position to be passed
/// over: 5 cm, more than a re-perceived object's centre moves between two looks (a few
/// millimetres) and less than the spacing of two objects' centres.
const EXCLUDE_WITHIN: f64 = 0.05;

pub(crate) fn kind() -> NodeKind {
    NodeKind::new(
        "SelectTarget",
        Category::Action,
        "Chooses the object to pick from a view (by largest, nearest, index or hint) and outputs \
         it and the others as obstacles. Fails when the view has no such object.",
    )
    .port(PortSpec::input::<TableView>("view", "What Perceive saw"))
    .port(
        PortSpec::input::<String>("by", "largest | nearest | index | hint")
            .default("largest".into()),
    )
    .port(PortSpec::input::<u64>("index", "With by: index, the object's index").default(0.into()))
    .port(
        PortSpec::input::<[f64; 3]>(
            "hint",
            "With by: hint, a position near the object (robot base, m)",
        )
        .optional(),
    )
    .port(
        PortSpec::input::<Vec<[f64; 3]>>(
            "exclude",
            "Positions (robot base, m) of objects to pass over: an object within 5 cm of one is not chosen",
        )
        .optional(),
    )
    .port(PortSpec::output::<ObjectGaussian>("target", "The object to pick").required())
    .port(PortSpec::output::<Vec<ObjectGaussian>>(
        "obstacles",
        "Every other object",
    ))
    .sync_action(|cfg| {
        let robot = cfg.resource::<crate::Robot>()?;
        Ok(SelectTarget {
            arm_base: robot.model.arm_base_in_robot_base.translation.vector,
            view: cfg.input("view")?,
            by: cfg.input("by")?,
            index: cfg.input("index")?,
            hint: cfg.input("hint")?,
            exclude: cfg.input("exclude")?,
            target: cfg.output("target")?,
            obstacles: cfg.output("obstacles")?,
        })
    })
}

struct SelectTarget {
    /// Where `nearest` measures from: the arm's base (robot base frame).
    arm_base: Vector3<f64>,
    view: Input<TableView>,
    by: Input<String>,
    index: Input<u64>,
    hint: Input<[f64; 3]>,
    exclude: Input<Vec<[f64; 3]>>,
    target: Output<ObjectGaussian>,
    obstacles: Output<Vec<ObjectGaussian>>,
}

/// The index of the object `by` chooses among `objects`.
pub(crate) fn choose(
    objects: &[ObjectGaussian],
    by: &str,
    index: u64,
    hint: Option<[f64; 3]>,
    arm_base: &Vector3<f64>,
) -> Result<usize, NodeError> {
    if objects.is_empty() {
        return Err(NodeError::failed("SelectTarget: the view has no object"));
    }
    let closest_to = |p: Vector3<f64>, horizontal: bool| {
        let d = |o: &ObjectGaussian| {
            let mut v = o.mean - p;
            if horizontal {
                v.z = 0.0;
            }
            v.norm()
        };
        (0..objects.len())
            .min_by(|&a, &b| d(&objects[a]).total_cmp(&d(&objects[b])))
            .unwrap_or(0)
    };
    match by {
        "largest" => Ok((0..objects.len())
            .max_by_key(|&k| (objects[k].count, std::cmp::Reverse(k)))
            .unwrap_or(0)),
        "nearest" => Ok(closest_to(*arm_base, true)),
        "index" => usize::try_from(index)
            .ok()
            .filter(|&k| k < objects.len())
            .ok_or_else(|| {
                NodeError::failed(format!(
                    "SelectTarget: index {index}, but the view has {} object(s)",
                    objects.len()
                ))
            }),
        "hint" => {
            let h = hint.ok_or_else(|| NodeError::failed("SelectTarget: by hint needs `hint`"))?;
            Ok(closest_to(Vector3::from(h), false))
        }
        other => Err(NodeError::failed(format!(
            "SelectTarget: by `{other}`: expected largest, nearest, index or hint"
        ))),
    }
}

impl SyncAction for SelectTarget {
    fn tick(&mut self, ctx: &mut TickCtx<'_>) -> Result<Status, NodeError> {
        let view = ctx.get(&self.view)?;
        let by = ctx.get(&self.by)?;
        let hint = optional(ctx, &self.hint)?;
        let exclude = optional(ctx, &self.exclude)?.unwrap_or_default();
        // Objects passed over are still obstacles: they are only left out of the choice.
        let excluded = |o: &ObjectGaussian| {
            exclude
                .iter()
                .any(|p| (o.mean.xy() - Vector3::from(*p).xy()).norm() < EXCLUDE_WITHIN)
        };
        let open: Vec<usize> = (0..view.objects.len())
            .filter(|&k| !excluded(&view.objects[k]))
            .collect();
        if open.is_empty() && !view.objects.is_empty() {
            return Err(NodeError::failed(format!(
                "SelectTarget: all {} object(s) were passed over",
                view.objects.len()
            )));
        }
        let candidates: Vec<ObjectGaussian> =
            open.iter().map(|&k| view.objects[k].clone()).collect();
        let index = ctx.get(&self.index)?;
        let k = open[choose(&candidates, &by, index, hint, &self.arm_base)?];
        let mut others = view.objects;
        let target = others.remove(k);
        tracing::info!(
            "SelectTarget: #{k} ({by}) at ({:.2}, {:.2}, {:.2}) m, {} obstacle(s)",
            target.mean.x,
            target.mean.y,
            target.mean.z,
            others.len()
        );
        ctx.set(&self.target, target);
        ctx.set(&self.obstacles, others);
        Ok(Status::Success)
    }
}
