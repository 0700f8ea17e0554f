//! The checks of a whole tree, after the walk has planned every node: types flow along the
//! relations between keys, every key read must be written or given, literals typed by their key
//! convert, initial values convert, each kind's own checks run, and the doubles' outputs fit.

use super::messages::{TypedBy, innermost, literal_error};
use super::{Checked, CheckedKey, Checker, Plan, PlanPort};
use crate::blackboard::SlotId;
use crate::diagnostics::{Diagnostic, did_you_mean};
use crate::registry::CheckCtx;
use crate::tree_info::NodeId;
use crate::value::TypeInfo;
use rustc_hash::FxHashMap as HashMap;

impl<'a> Checker<'a> {
    /// Unifies the types of keys related by SetBlackboard-like ports, then checks that every key
    /// that is read is also written somewhere.
    pub(super) fn check_dataflow(&mut self) {
        // Types flow along the relations from every typed key (a worklist: each relation is
        // looked at once per end that gets a type, so a long chain costs its length).
        let mut by_slot: Vec<Vec<usize>> = vec![Vec::new(); self.slots.len()];
        for (e, &(a, b, ..)) in self.same_type.iter().enumerate() {
            by_slot[a.index()].push(e);
            by_slot[b.index()].push(e);
        }
        // First in, first out from the first key: the type written first wins, and a conflict is
        // reported where the two types meet.
        let mut work: std::collections::VecDeque<usize> = (0..self.slots.len())
            .filter(|&s| self.slots[s].ty.is_some() && !by_slot[s].is_empty())
            .collect();
        let mut reported = vec![false; self.same_type.len()];
        while let Some(s) = work.pop_front() {
            for &e in &by_slot[s] {
                let (a, b, loc, node) = self.same_type[e];
                let other = if a.index() == s { b } else { a };
                let (ts, to) = (
                    self.slots[s].ty.clone(),
                    self.slots[other.index()].ty.clone(),
                );
                match (ts, to) {
                    (Some(t), None) => {
                        self.slots[other.index()].ty = Some(t);
                        work.push_back(other.index());
                    }
                    (Some(x), Some(y)) if !x.same(&y) && !reported[e] => {
                        reported[e] = true;
                        let tb = self.slots[b.index()]
                            .ty
                            .clone()
                            .unwrap_or_else(TypeInfo::any);
                        let what = TypedBy::Key(self.slots[b.index()].name.clone());
                        self.unify(a, &tb, &loc, what, node);
                    }
                    _ => {}
                }
            }
        }
        // The keys each scope gives a value, for suggestions.
        let mut given: HashMap<usize, Vec<&str>> = HashMap::default();
        for m in &self.slots {
            if m.written || m.initial.is_some() {
                given.entry(m.scope).or_default().push(m.name.as_str());
            }
        }
        let mut unread = Vec::new();
        for (i, meta) in self.slots.iter().enumerate() {
            if meta.readers.is_empty() || meta.written || meta.initial.is_some() {
                continue;
            }
            if self.library && meta.scope == 0 {
                continue;
            }
            let names = given.get(&meta.scope).map_or(&[][..], Vec::as_slice);
            unread.push((i, self.suggest(&meta.name, names.iter().copied())));
        }
        for (i, suggestion) in unread {
            let meta = &self.slots[i];
            let scope_is_root = self.scopes[meta.scope].parent.is_none();
            for (loc, node) in meta.readers.clone() {
                let name = &self.slots[i].name;
                self.diags.push(
                    Diagnostic::new(loc, format!("key `{{{name}}}` is read here but nothing writes it"))
                        .at_node(self.info.node(node).path())
                        .expected(if scope_is_root {
                            format!("an output port connected to `{{{name}}}`, a `blackboard:` value, or an input (`--set {name}=...`)")
                        } else {
                            format!("an output port connected to `{{{name}}}` in this subtree, a remap from the caller, or a `blackboard:` value")
                        })
                        .suggest(suggestion.clone()),
                );
            }
        }
    }

    /// [`did_you_mean`] within the walk's budget of comparisons: a file with thousands of
    /// mistakes against thousands of names gets suggestions for the first of them only.
    pub(super) fn suggest<'c>(
        &self,
        word: &str,
        candidates: impl IntoIterator<Item = &'c str>,
    ) -> Option<String> {
        let left = self.suggestions_left.get();
        let mut taken = 0;
        let found = did_you_mean(
            word,
            candidates.into_iter().take(left).inspect(|_| taken += 1),
        );
        self.suggestions_left.set(left - taken);
        found
    }

    /// The checks of the whole tree: data flow, then every literal that waited for its key's
    /// type, every key's initial value, each kind's own checks and the doubles' outputs. Reports
    /// into `diags` and returns the resolved tree (only meaningful when `diags` is empty).
    pub(super) fn finish(&mut self, root: Option<NodeId>) -> Checked<'a> {
        self.check_dataflow();
        let types: Vec<TypeInfo> = self
            .slots
            .iter()
            .map(|m| m.ty.clone().unwrap_or_else(TypeInfo::any))
            .collect();
        let mut keys = Vec::with_capacity(self.slots.len());
        for (i, meta) in self.slots.iter().enumerate() {
            let initial =
                meta.initial
                    .as_ref()
                    .and_then(|(value, loc)| match (types[i].parse)(value) {
                        Ok(v) => Some(v),
                        Err(e) => {
                            self.diags.push(Diagnostic::new(
                                innermost(loc, &e),
                                format!("value of `{}` is not a {}: {e}", meta.name, types[i].name),
                            ));
                            None
                        }
                    });
            keys.push(CheckedKey {
                name: meta.name.clone(),
                scope: self.scopes[meta.scope].path.clone(),
                ty: types[i].clone(),
                initial,
            });
        }
        let follow: HashMap<(NodeId, usize), SlotId> = self
            .deferred_follow
            .iter()
            .map(|&(n, p, s)| ((n, p), s))
            .collect();
        for id in 0..self.plans.len() {
            let node = NodeId(id as u32);
            let Plan { kind, ports, .. } = self.plans[id];
            for i in 0..kind.ports.len() {
                let PlanPort::Deferred(value, loc) = &self.plan_ports[ports + i] else {
                    continue;
                };
                let ty = follow
                    .get(&(node, i))
                    .map(|s| &types[s.index()])
                    .unwrap_or(&kind.ports[i].ty);
                self.plan_ports[ports + i] = match (ty.parse)(value) {
                    Ok(v) => PlanPort::Value(v),
                    Err(mut e) => {
                        e.message = format!("{} (the key holds {})", e.message, ty.name);
                        let path = self.info.node(node).path();
                        let d = literal_error(&kind.ports[i], kind, value, &e, loc, path);
                        self.diags.push(d);
                        PlanPort::Unset
                    }
                };
            }
            self.kind_checks(node);
            self.double_outputs(node, &types);
        }
        Checked {
            root,
            info: std::mem::take(&mut self.info),
            plans: std::mem::take(&mut self.plans),
            plan_ports: std::mem::take(&mut self.plan_ports),
            keys,
        }
    }

    /// The node kind's own checks of its literals and children.
    fn kind_checks(&mut self, node: NodeId) {
        let Plan {
            kind,
            ports,
            children_written,
            ..
        } = self.plans[node.index()];
        let Some(check) = &kind.check else { return };
        if self.info.child_count(node) != children_written {
            // A child that could not be checked is reported already; counting without it would
            // only add a false problem.
            return;
        }
        let ctx = CheckCtx {
            specs: &kind.ports,
            ports: &self.plan_ports[ports..ports + kind.ports.len()],
            children: self.info.child_count(node),
        };
        if let Err(e) = check(&ctx) {
            let info = self.info.node(node);
            let d = Diagnostic::new(info.location, format!("`{}`: {e}", kind.name))
                .at_node(info.path());
            self.diags.push(d);
        }
    }

    /// A double's outputs: ports the node has, values of their keys' types.
    fn double_outputs(&mut self, node: NodeId, types: &[TypeInfo]) {
        let Plan { kind, ports, .. } = self.plans[node.index()];
        let Some(d) = self.plans[node.index()].double.as_ref().map(|(d, _)| *d) else {
            return;
        };
        let path = self.info.node(node).path();
        let mut outputs = Vec::new();
        for (port, value, loc) in &d.outputs {
            let Some(i) = kind
                .ports
                .iter()
                .position(|p| p.name == port && p.direction.writes())
            else {
                let outs: Vec<&str> = kind
                    .ports
                    .iter()
                    .filter(|p| p.direction.writes())
                    .map(|p| p.name)
                    .collect();
                self.diags.push(
                    Diagnostic::new(*loc, format!("`{}` has no output port `{port}`", kind.name))
                        .at_node(path)
                        .suggest(self.suggest(port, outs)),
                );
                continue;
            };
            if let PlanPort::Slot(s) = &self.plan_ports[ports + i] {
                match (types[s.index()].parse)(value) {
                    Ok(v) => outputs.push((*s, v)),
                    Err(e) => self
                        .diags
                        .push(Diagnostic::new(*loc, format!("output `{port}`: {e}")).at_node(path)),
                }
            }
        }
        if let Some((_, out)) = &mut self.plans[node.index()].double {
            *out = outputs;
        }
    }
}
