//! `Switch`: runs the child whose case matches a blackboard value.

use crate::context::TickCtx;
use crate::error::BuildError;
use crate::node::{Behavior, HaltResult, Node, halt_all, tick_child};
use crate::ports::{AnyInput, NodeConfig};
use crate::registry::CheckCtx;
use crate::status::Status;

/// BehaviorTree.CPP v4's `Switch2`..`Switch6` as one node: `cases` lists the values, children are
/// one per case plus a last default child. The variable is read every tick; when the matching
/// case changes, the running child is halted (and its cleanup awaited) before the new one
/// starts. Values match when equal as JSON, numerically, or as text (`1` matches `"1"`).
pub(crate) struct Switch {
    variable: AnyInput,
    cases: Vec<serde_json::Value>,
    running: Option<usize>,
}

impl Switch {
    /// One child per case, then the default.
    pub(crate) fn check(cfg: &CheckCtx<'_>) -> Result<(), BuildError> {
        let cases = cfg
            .literal::<Vec<serde_json::Value>>("cases")?
            .map_or(0, Vec::len);
        if cfg.children() != cases + 1 {
            return Err(BuildError::Invalid(format!(
                "Switch with {} case{} needs {} children (one per case, then the default), it has {}",
                cases,
                if cases == 1 { "" } else { "s" },
                cases + 1,
                cfg.children()
            )));
        }
        Ok(())
    }

    pub(crate) fn build(cfg: &mut NodeConfig<'_>) -> Result<Switch, BuildError> {
        let cases: Vec<serde_json::Value> = cfg.literal("cases")?.unwrap_or_default();
        Ok(Switch {
            variable: cfg.input_any("variable")?,
            cases,
            running: None,
        })
    }
}

fn text(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

pub(crate) fn matches(a: &serde_json::Value, b: &serde_json::Value) -> bool {
    if a == b {
        return true;
    }
    if let (Some(x), Some(y)) = (a.as_f64(), b.as_f64()) {
        return (x - y).abs() <= 1e-9 * x.abs().max(y.abs()).max(1.0);
    }
    text(a) == text(b)
}

impl Behavior for Switch {
    fn tick(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> Status {
        let value = match ctx.get_value(&self.variable) {
            Ok(v) => v.to_json(),
            Err(e) => {
                ctx.report(&e);
                halt_all(children, ctx);
                return Status::Failure;
            }
        };
        let chosen = self
            .cases
            .iter()
            .position(|c| matches(c, &value))
            .unwrap_or(self.cases.len());
        if let Some(r) = self.running.filter(|&r| r != chosen) {
            children[r].halt(ctx);
            self.running = None;
            if ctx.yielding() {
                return Status::Running;
            }
        }
        let Some(s) = tick_child(&mut children[chosen], ctx) else {
            return Status::Running;
        };
        if s == Status::Running {
            self.running = Some(chosen);
        } else {
            self.running = None;
            halt_all(children, ctx);
        }
        s
    }

    fn halt(&mut self, ctx: &mut TickCtx<'_>, children: &mut [Node]) -> HaltResult {
        self.running = None;
        halt_all(children, ctx);
        HaltResult::Done
    }
}
