//! From a checked tree to a runnable one: the node factories are called, children first.
//!
//! Everything a tree file can get wrong is found by [`crate::check`] first (the same checks
//! `rosie validate` runs), so building only instantiates: it gives each factory its node's
//! resolved ports, the tree's clock and the build's resources ([`crate::Resources`]). A factory
//! can still refuse (a node that needs a robot resource the caller did not give); that error
//! names the node like any other.

use crate::blackboard::{Blackboard, KeyInfo};
use crate::check::{Checked, PlanPort, check_tree};
use crate::diagnostics::{Diagnostic, Diagnostics, Location, did_you_mean};
use crate::doubles::{Double, Scripted};
use crate::limits::Limits;
use crate::node::{Behavior, Node};
use crate::nodes::SubTreeNode;
use crate::ports::{Binding, NodeConfig};
use crate::registry::Registry;
use crate::resources::Resources;
use crate::tree::Tree;
use crate::tree_info::{Category, NodeId, TreeInfo};
use crate::yaml::{Document, TreeDef, YamlValue};
use rosie_time::Clock;
use std::sync::Arc;

/// What to build and with what.
pub struct BuildOptions<'a> {
    /// Tree to run (default: the document's main tree).
    pub tree: Option<&'a str>,
    /// Test doubles to apply.
    pub doubles: &'a [Double],
    /// Inputs that set or override root keys (`--set key=value`).
    pub inputs: Vec<(String, YamlValue)>,
    /// The clock the tree runs on.
    pub clock: Arc<dyn Clock>,
    /// Limits on the tree's size and depth.
    pub limits: Limits,
    /// What node factories may ask for by type (the robot a skill drives).
    pub resources: Resources,
}

impl<'a> BuildOptions<'a> {
    /// Defaults: main tree, no doubles, no inputs, default limits, on `clock`.
    pub fn new(clock: Arc<dyn Clock>) -> Self {
        BuildOptions {
            tree: None,
            doubles: &[],
            inputs: Vec::new(),
            clock,
            limits: Limits::default(),
            resources: Resources::new(),
        }
    }

    /// Gives node factories `value`, found by its type ([`NodeConfig::resource`]); a second
    /// value of the same type replaces the first.
    pub fn resource<T: std::any::Any + Send + Sync>(&mut self, value: Arc<T>) -> &mut Self {
        self.resources.insert(value);
        self
    }
}

/// Checks and builds the tree to run, or returns every problem found.
pub fn build(
    registry: &Registry,
    doc: &Document,
    opts: BuildOptions<'_>,
) -> Result<Tree, Diagnostics> {
    let checked = check(registry, doc, &opts)?;
    Builder::new(checked).finish(opts.clock, &opts.resources)
}

/// Checks the tree to run exactly as [`build`] does and returns its structure without calling
/// any node factory: what `rosie show` draws. It needs none of the build's resources (no robot)
/// and ignores its clock.
pub fn plan(
    registry: &Registry,
    doc: &Document,
    opts: BuildOptions<'_>,
) -> Result<TreeInfo, Diagnostics> {
    let mut info = check(registry, doc, &opts)?.info;
    info.shrink_to_fit();
    Ok(info)
}

/// Every check of the tree to run, as a build and a plan share them.
fn check<'a>(
    registry: &'a Registry,
    doc: &'a Document,
    opts: &BuildOptions<'a>,
) -> Result<Checked<'a>, Diagnostics> {
    check_tree(
        registry,
        doc,
        tree_to_run(doc, opts.tree)?,
        opts.doubles,
        &opts.inputs,
        &opts.limits,
    )
}

/// The tree called `name`, or the document's main tree.
fn tree_to_run<'d>(doc: &'d Document, name: Option<&str>) -> Result<&'d TreeDef, Diagnostics> {
    Ok(match name {
        Some(name) => doc.tree(name).ok_or_else(|| {
            Diagnostics(vec![
                Diagnostic::new(
                    Location {
                        file: doc.path.as_str().into(),
                        line: 1,
                        column: 1,
                    },
                    format!("no tree named `{name}`"),
                )
                .suggest(did_you_mean(
                    name,
                    doc.trees.iter().map(|t| t.name.as_str()),
                )),
            ])
        })?,
        None => doc.main_tree().map_err(|d| Diagnostics(vec![*d]))?,
    })
}

struct Builder<'a> {
    checked: Checked<'a>,
    diags: Diagnostics,
    /// Reused for the bindings handed to each node factory.
    bindings_buf: Vec<Binding>,
}

impl<'a> Builder<'a> {
    fn new(checked: Checked<'a>) -> Self {
        Builder {
            checked,
            diags: Diagnostics::default(),
            bindings_buf: Vec::new(),
        }
    }

    fn finish(mut self, clock: Arc<dyn Clock>, resources: &Resources) -> Result<Tree, Diagnostics> {
        let mut bb = Blackboard::default();
        for key in &mut self.checked.keys {
            let slot = bb.add_slot(KeyInfo {
                name: std::mem::take(&mut key.name),
                scope: std::mem::take(&mut key.scope),
                type_name: key.ty.name,
            });
            if let Some(v) = key.initial.take() {
                bb.set_boxed(slot, v);
            }
        }
        let root = self
            .checked
            .root
            .and_then(|r| self.instantiate(r, &clock, resources));
        if !self.diags.is_empty() {
            self.diags.sort_dedup();
            return Err(self.diags);
        }
        let root = root.expect("a node that could not be built was reported");
        let mut info = std::mem::take(&mut self.checked.info);
        info.shrink_to_fit();
        Ok(Tree::new(root, info, bb, clock))
    }

    fn instantiate(
        &mut self,
        id: NodeId,
        clock: &Arc<dyn Clock>,
        resources: &Resources,
    ) -> Option<Node> {
        let plan = &mut self.checked.plans[id.index()];
        let (kind, ports) = (plan.kind, plan.ports);
        let guards = plan.guards.take();
        let double = plan.double.take();
        // Children first: they reuse the bindings buffer this node fills next.
        let info = &self.checked.info;
        let mut nodes = Vec::with_capacity(info.child_count(id));
        let mut child = info.first_child(id);
        while let Some(c) = child {
            if let Some(n) = self.instantiate(c, clock, resources) {
                nodes.push(n);
            }
            child = self.checked.info.next_sibling(c);
        }
        let mut bindings = std::mem::take(&mut self.bindings_buf);
        bindings.clear();
        let mut expressions = Vec::new();
        for i in 0..kind.ports.len() {
            let port = &mut self.checked.plan_ports[ports + i];
            bindings.push(match std::mem::replace(port, PlanPort::Unset) {
                PlanPort::Unset | PlanPort::Deferred(..) => Binding::Unset,
                PlanPort::Value(v) => Binding::Literal(v),
                PlanPort::Slot(s) => Binding::Slot(s),
                PlanPort::Expr(e) => {
                    expressions.push((i, e));
                    Binding::Unset
                }
            });
        }
        let is_double = double.is_some();
        let behavior: Option<Box<dyn Behavior>> = if let Some((d, outputs)) = double {
            Some(Box::new(Scripted::new(d, outputs)))
        } else if kind.category == Category::SubTree {
            Some(Box::new(SubTreeNode))
        } else {
            let mut cfg = NodeConfig {
                specs: &kind.ports,
                children: nodes.len(),
                bindings: &mut bindings,
                expressions,
                clock,
                resources,
            };
            match (kind.factory)(&mut cfg) {
                Ok(b) => Some(b),
                Err(e) => {
                    let info = self.checked.info.node(id);
                    let d = Diagnostic::new(info.location, format!("`{}`: {e}", kind.name))
                        .at_node(info.path());
                    self.diags.push(d);
                    None
                }
            }
        };
        // Literals the factory did not take are dropped here; the buffer is kept.
        bindings.clear();
        self.bindings_buf = bindings;
        let nodes = if is_double { Vec::new() } else { nodes };
        let mut node = Node::new(id, behavior?, nodes);
        node.guards = guards;
        Some(node)
    }
}
