//! Checking a tree file: everything `run` would refuse, found before anything is built.
//!
//! A tree is checked by walking it from its root, subtrees instantiated in their own blackboard
//! scopes, node by node: kinds, ports, literals against port types, required ports, children
//! counts, expressions, subtree names, remaps and cycles, and each kind's own checks of its
//! literals (a `Switch`'s cases against its children, a `Parallel`'s thresholds). Every key gets a
//! slot and a record of who reads and writes it. Then the whole tree at once: every key has one
//! type (ports that take any type follow the key), every key read is written by some node, set in
//! `blackboard:` or given as an input, and every literal whose type waited for its key's converts.
//! Every problem is reported, each with file, line, column and the node's path; nothing stops at
//! the first.
//!
//! Checking needs no robot: it never calls a node factory. What it produces, a [`Checked`] tree
//! (every port resolved, every literal converted, every key typed), is what
//! [`crate::build()`] instantiates; checks that need a robot resource belong there.
//!
//! [`validate`] checks every tree of a file and its includes, called or not: the main tree as a
//! mission (every key it reads must be written or given), the others as library trees (their
//! own keys may be inputs).

use crate::blackboard::SlotId;
use crate::diagnostics::{Diagnostic, Diagnostics, Location};
use crate::doubles::Double;
use crate::expr::Expr;
use crate::limits::Limits;
use crate::node::Guards;
use crate::ports::PortKind;
use crate::registry::{NodeKind, Registry};
use crate::tree_info::{Category, NodeId, NodeInfo, TreeInfo};
use crate::value::{TypeInfo, Value};
use crate::yaml::{AttrValue, Document, NodeDef, TreeDef, YamlValue};

use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};

mod messages;
mod whole_tree;

use messages::{TypedBy, literal_error, ports_text, unmatched_double};

/// Checks a whole document: the main tree as a mission (with `doubles`, each of which must match
/// a node), and every other tree as a library tree. Returns all problems, sorted by location.
pub fn validate(registry: &Registry, doc: &Document, doubles: &[Double]) -> Diagnostics {
    validate_with(registry, doc, doubles, &Limits::default())
}

/// [`validate`] with other limits.
pub fn validate_with(
    registry: &Registry,
    doc: &Document,
    doubles: &[Double],
    limits: &Limits,
) -> Diagnostics {
    let mut all = Diagnostics::default();
    let main = doc.main_tree();
    match &main {
        Ok(t) => {
            if let Err(d) = check_tree(registry, doc, t, doubles, &[], limits) {
                all.0.extend(d.0);
            }
        }
        Err(d) => {
            if doc.main.is_some() {
                all.push((**d).clone());
            }
            for d in doubles {
                all.push(
                    unmatched_double(d)
                        .expected("a file with a main tree for the doubles to replace nodes of"),
                );
            }
        }
    }
    // A problem of a tree the mission calls is reported once, from the mission (with the node
    // path a run would show); the library checks add what the mission does not reach.
    let mut seen: HashSet<(Location, String)> = all
        .iter()
        .map(|d| (d.location, d.message.clone()))
        .collect();
    let main_name = main.as_ref().ok().map(|t| t.name.as_str());
    let mut budget = Budget::of(limits, true);
    // Suggestions too are one allowance for all the library trees, like the node budget.
    let mut suggestions = MAX_SUGGESTION_COMPARISONS;
    for t in &doc.trees {
        if Some(t.name.as_str()) == main_name {
            continue;
        }
        if budget.nodes == 0 || budget.text == 0 {
            break;
        }
        let mut c = Checker::new(registry, doc, &[], true, limits);
        c.budget = budget;
        c.suggestions_left.set(suggestions);
        let root = c.plan_tree(t, &[]);
        c.finish(root);
        budget = c.budget;
        suggestions = c.suggestions_left.get();
        for d in c.diags.0 {
            if seen.insert((d.location, d.message.clone())) {
                all.push(d);
            }
        }
    }
    all.sort_dedup();
    all
}

/// Checks one tree as a mission: `Ok` only when nothing is wrong.
pub(crate) fn check_tree<'a>(
    registry: &'a Registry,
    doc: &'a Document,
    tree: &'a TreeDef,
    doubles: &'a [Double],
    inputs: &[(String, YamlValue)],
    limits: &Limits,
) -> Result<Checked<'a>, Diagnostics> {
    let mut c = Checker::new(registry, doc, doubles, false, limits);
    let root = c.plan_tree(tree, inputs);
    for (i, d) in doubles.iter().enumerate() {
        if !c.double_used[i] {
            // The closest node name to the pattern's last part, within the suggestion budget.
            let last = d.pattern.rsplit('/').next().unwrap_or(&d.pattern);
            let names = c.info.nodes().iter().map(|n| n.name().unwrap_or(n.kind));
            let near = c.suggest(last, names);
            c.diags.push(unmatched_double(d).suggest(near));
        }
    }
    let checked = c.finish(root);
    if root.is_none() && c.diags.is_empty() {
        // Without diagnostics, only a tree with no root has no plan: the loader reports that,
        // and a caller that builds regardless hears it again instead of a panic.
        c.diags.push(
            Diagnostic::new(tree.location, format!("tree `{}` has no `root`", tree.name))
                .expected("`root:` with the tree's top node"),
        );
    }
    if !c.diags.is_empty() {
        c.diags.sort_dedup();
        return Err(c.diags);
    }
    Ok(checked)
}

/// A tree that passed every check: what the builder instantiates. Every port is resolved (a
/// converted literal, a slot, an expression) and every key typed.
pub(crate) struct Checked<'a> {
    /// The root (`None` only when there were problems).
    pub(crate) root: Option<NodeId>,
    pub(crate) info: TreeInfo,
    pub(crate) plans: Vec<Plan<'a>>,
    pub(crate) plan_ports: Vec<PlanPort>,
    pub(crate) keys: Vec<CheckedKey>,
}

/// A blackboard key of a checked tree.
pub(crate) struct CheckedKey {
    pub(crate) name: String,
    pub(crate) scope: String,
    pub(crate) ty: TypeInfo,
    pub(crate) initial: Option<Box<dyn Value>>,
}

/// What checking may still spend: node instances and bytes of node text (paths, names, ports as
/// written: a literal copied into every instance of a subtree costs its length each time). A
/// mission's check has its own; the library trees of one validation share one, so a file of many
/// trees costs at most one budget more than its mission.
#[derive(Clone, Copy, Debug)]
struct Budget {
    nodes: usize,
    text: usize,
    /// Shared by the library trees of a validation (the message says so).
    shared: bool,
}

impl Budget {
    fn of(limits: &Limits, shared: bool) -> Budget {
        Budget {
            nodes: limits.max_nodes,
            text: limits.max_text_bytes,
            shared,
        }
    }
}

/// Name comparisons one check spends on suggestions (about a second's worth at most); the
/// library trees of a validation share one allowance.
const MAX_SUGGESTION_COMPARISONS: usize = 1_000_000;

struct SlotMeta<'a> {
    name: String,
    scope: usize,
    ty: Option<TypeInfo>,
    /// Where and by whom the type was first given.
    ty_at: Option<(Location, TypedBy<'a>)>,
    /// Where the key is read, and by which node.
    readers: Vec<(Location, NodeId)>,
    written: bool,
    initial: Option<(YamlValue, Location)>,
}

struct Scope {
    path: String,
    /// Every key of the scope (its own, remapped and auto-remapped ones).
    keys: HashMap<String, ScopeKey>,
    parent: Option<usize>,
    autoremap: bool,
}

#[derive(Clone, Copy)]
struct ScopeKey {
    slot: SlotId,
    /// A node of the scope reads or writes it (a remap nothing uses is an error).
    used: bool,
}

/// What a port is connected to.
pub(crate) enum PlanPort {
    Unset,
    Value(Box<dyn Value>),
    /// A literal whose type is only known once every key's type is (SameTypeAs ports); converted
    /// by [`Checker::finish`].
    Deferred(YamlValue, Location),
    Slot(SlotId),
    /// A parsed expression port.
    Expr(Expr),
}

/// What checking decided for a node; kept in a flat list indexed by [`NodeId`] (the children are
/// the node's children in [`TreeInfo`], its ports a range of [`Checker::plan_ports`]), so
/// checking allocates nothing per node.
pub(crate) struct Plan<'a> {
    pub(crate) kind: &'a NodeKind,
    /// First of the node's `kind.ports.len()` entries in `plan_ports`.
    pub(crate) ports: usize,
    pub(crate) guards: Option<Box<Guards>>,
    /// The test double that replaces the node, with its outputs converted.
    pub(crate) double: Option<(&'a Double, Outputs)>,
    /// Children as written (some may not have been checked: an unknown kind, a limit).
    pub(crate) children_written: usize,
}

/// A double's outputs: the slots it writes and the values, of the slots' types.
pub(crate) type Outputs = Vec<(SlotId, Box<dyn Value>)>;

struct Checker<'a> {
    reg: &'a Registry,
    doc: &'a Document,
    doubles: &'a [Double],
    double_used: Vec<bool>,
    diags: Diagnostics,
    info: TreeInfo,
    slots: Vec<SlotMeta<'a>>,
    scopes: Vec<Scope>,
    stack: Vec<String>,
    same_type: Vec<(SlotId, SlotId, Location, NodeId)>,
    deferred_follow: Vec<(NodeId, usize, SlotId)>,
    library: bool,
    /// One plan per node, by id.
    plans: Vec<Plan<'a>>,
    /// Every node's ports, in node order.
    plan_ports: Vec<PlanPort>,
    /// Reused to format node paths and port summaries.
    path_buf: String,
    ports_buf: String,
    limits: Limits,
    /// Depth of the node being checked, subtrees included.
    depth: usize,
    /// The node-count limit was reported (expansion stopped).
    over_limit: bool,
    /// What the walk may still spend.
    budget: Budget,
    /// Name comparisons left for "did you mean" suggestions.
    suggestions_left: std::cell::Cell<usize>,
    /// Where unknown kinds were reported (once each, for every copy of a subtree).
    unknown_reported: HashSet<Location>,
}

const GUARDS: [(&str, &str); 7] = [
    ("_skip_if", "_skip_if"),
    ("_skipIf", "_skip_if"),
    ("_success_if", "_success_if"),
    ("_successIf", "_success_if"),
    ("_failure_if", "_failure_if"),
    ("_failureIf", "_failure_if"),
    ("_while", "_while"),
];

impl<'a> Checker<'a> {
    fn new(
        reg: &'a Registry,
        doc: &'a Document,
        doubles: &'a [Double],
        library: bool,
        limits: &Limits,
    ) -> Self {
        Checker {
            reg,
            doc,
            doubles,
            double_used: vec![false; doubles.len()],
            diags: Diagnostics::default(),
            info: TreeInfo::default(),
            slots: Vec::new(),
            scopes: Vec::new(),
            stack: Vec::new(),
            same_type: Vec::new(),
            deferred_follow: Vec::new(),
            library,
            plans: Vec::new(),
            plan_ports: Vec::new(),
            path_buf: String::new(),
            ports_buf: String::new(),
            limits: *limits,
            depth: 0,
            over_limit: false,
            budget: Budget::of(limits, false),
            suggestions_left: std::cell::Cell::new(MAX_SUGGESTION_COMPARISONS),
            unknown_reported: HashSet::default(),
        }
    }

    /// A new key of a scope (`used` when a node of the scope is what asks for it).
    fn new_slot(&mut self, scope: usize, name: &str, used: bool) -> SlotId {
        let id = SlotId(self.slots.len() as u32);
        self.slots.push(SlotMeta {
            name: name.to_string(),
            scope,
            ty: None,
            ty_at: None,
            readers: Vec::new(),
            written: false,
            initial: None,
        });
        self.scopes[scope]
            .keys
            .insert(name.to_string(), ScopeKey { slot: id, used });
        id
    }

    /// The slot a key names in a scope, following auto-remapping, creating it if needed; marks
    /// the key used.
    fn lookup(&mut self, scope: usize, key: &str) -> SlotId {
        if let Some(k) = self.scopes[scope].keys.get_mut(key) {
            k.used = true;
            return k.slot;
        }
        match (self.scopes[scope].autoremap, self.scopes[scope].parent) {
            (true, Some(parent)) => {
                let slot = self.lookup(parent, key);
                self.scopes[scope]
                    .keys
                    .insert(key.to_string(), ScopeKey { slot, used: true });
                slot
            }
            _ => self.new_slot(scope, key, true),
        }
    }

    /// Gives a slot its type, or reports a conflict; `what` names the user of the type.
    fn unify(
        &mut self,
        slot: SlotId,
        ty: &TypeInfo,
        loc: &Location,
        what: TypedBy<'a>,
        node: NodeId,
    ) {
        let meta = &mut self.slots[slot.index()];
        match &meta.ty {
            None => {
                meta.ty = Some(ty.clone());
                meta.ty_at = Some((*loc, what));
            }
            Some(t) if t.same(ty) => {}
            Some(t) => {
                let msg = match &meta.ty_at {
                    Some((at, by)) => format!(
                        "key `{{{}}}` is used as a {} here, but as a {} by {by} at {at}",
                        meta.name, ty.name, t.name
                    ),
                    None => format!(
                        "key `{{{}}}` is used as a {} here, but holds a {}",
                        meta.name, ty.name, t.name
                    ),
                };
                self.diags.push(
                    Diagnostic::new(*loc, msg)
                        .at_node(self.info.node(node).path())
                        .expected("one type per blackboard key"),
                );
            }
        }
    }

    /// Pass one over a tree; the root's id when it could be planned.
    fn plan_tree(&mut self, tree: &'a TreeDef, inputs: &[(String, YamlValue)]) -> Option<NodeId> {
        self.info = TreeInfo::new(tree.name.clone());
        // The main tree's own nodes (subtrees add more): enough to avoid most regrowth.
        let nodes = tree.root.as_ref().map_or(0, NodeDef::count);
        self.info.reserve(nodes);
        self.plans.reserve(nodes);
        self.scopes.push(Scope {
            path: tree.name.clone(),
            keys: HashMap::default(),
            parent: None,
            autoremap: false,
        });
        self.stack.push(tree.name.clone());
        for (key, loc, value) in &tree.blackboard {
            let s = self.new_slot(0, key, false);
            self.slots[s.index()].initial = Some((value.clone(), *loc));
        }
        self.path_buf.clear();
        self.path_buf.push_str(&tree.name);
        let root = tree.root.as_ref().and_then(|r| self.node(r, 0, None, None));
        for (key, value) in inputs {
            let loc = Location {
                file: "--set".into(),
                line: 1,
                column: 1,
            };
            match self.scopes[0].keys.get(key).map(|k| k.slot) {
                Some(s) => self.slots[s.index()].initial = Some((value.clone(), loc)),
                None => {
                    let keys: Vec<String> = self.scopes[0].keys.keys().cloned().collect();
                    self.diags.push(
                        Diagnostic::new(
                            loc,
                            format!("input `{key}` is not a key of tree `{}`", tree.name),
                        )
                        .suggest(self.suggest(key, keys.iter().map(String::as_str))),
                    );
                }
            }
        }
        self.stack.pop();
        root
    }

    /// A node's path segment: its name, else `index:label` (`label` alone for a root).
    fn push_segment(out: &mut String, def: &NodeDef, index: Option<usize>, label: &str) {
        match (&def.name, index) {
            (Some(n), _) => out.push_str(n),
            (None, Some(i)) => {
                out.push_str(itoa::Buffer::new().format(i));
                out.push(':');
                out.push_str(label);
            }
            (None, None) => out.push_str(label),
        }
    }

    /// Plans a node and its children. `path_buf` holds the parent's path (the tree's name for a
    /// root) and is restored before returning.
    fn node(
        &mut self,
        def: &'a NodeDef,
        scope: usize,
        parent: Option<NodeId>,
        index: Option<usize>,
    ) -> Option<NodeId> {
        if self.budget.nodes == 0 || self.budget.text == 0 {
            if !self.over_limit {
                self.over_limit = true;
                let d = self.over_budget(def);
                self.diags.push(d);
            }
            return None;
        }
        if self.depth >= self.limits.max_tree_depth {
            self.diags.push(
                Diagnostic::new(
                    def.location,
                    format!(
                        "the tree nests deeper than {} levels here, subtrees included (the limit \
                         on tree depth)",
                        self.limits.max_tree_depth
                    ),
                )
                .at_node(&self.path_buf),
            );
            return None;
        }
        self.depth += 1;
        let id = self.node_within_limits(def, scope, parent, index);
        self.depth -= 1;
        id
    }

    /// The message when the walk ran out of budget at `def`.
    fn over_budget(&self, def: &NodeDef) -> Diagnostic {
        let what = if self.budget.nodes == 0 {
            format!("{} node instances", self.limits.max_nodes)
        } else {
            format!(
                "{} bytes of node paths and port texts",
                self.limits.max_text_bytes
            )
        };
        let message = if self.budget.shared {
            format!(
                "the library trees of this file expand to more than {what} in all, subtrees \
                 included (the limit on checking); from tree `{}` on they are not checked",
                self.info.name()
            )
        } else {
            format!(
                "tree `{}` expands to more than {what}, subtrees included (the limit on tree \
                 size); the nodes past it are not checked",
                self.info.name()
            )
        };
        Diagnostic::new(def.location, message).expected("fewer subtree calls, or a higher limit")
    }

    fn node_within_limits(
        &mut self,
        def: &'a NodeDef,
        scope: usize,
        parent: Option<NodeId>,
        index: Option<usize>,
    ) -> Option<NodeId> {
        let reg = self.reg;
        let parent_len = self.path_buf.len();
        self.path_buf.push('/');
        let Some(kind) = reg.get(def.kind) else {
            Self::push_segment(&mut self.path_buf, def, index, def.kind);
            // An unknown node costs the budget like any other, and is reported once for all the
            // copies of its subtree (the copies' reports would be dropped as duplicates anyway).
            self.budget.nodes -= 1;
            self.budget.text = self.budget.text.saturating_sub(self.path_buf.len());
            if self.unknown_reported.insert(def.location) {
                let mut d =
                    Diagnostic::new(def.location, format!("unknown node kind `{}`", def.kind))
                        .at_node(&self.path_buf)
                        .suggest(self.suggest(def.kind, self.reg.names()));
                if d.suggestion.is_none() && self.doc.tree(def.kind).is_some() {
                    d = d.suggest(Some(format!(
                        "`{}` is a tree: run it with `SubTree: {{ tree: {} }}`",
                        def.kind, def.kind
                    )));
                }
                self.diags
                    .push(d.expected("a registered node kind (`rosie schema` lists them)"));
            }
            for c in &def.children {
                self.node(c, scope, None, Some(c.index));
            }
            self.path_buf.truncate(parent_len);
            return None;
        };
        let is_subtree = kind.category == Category::SubTree;
        let tree_name = if is_subtree {
            self.subtree_name(def)
        } else {
            None
        };
        let label: &str = tree_name.as_deref().unwrap_or(def.kind);
        Self::push_segment(&mut self.path_buf, def, index, label);
        let id = self.info.next_id();
        ports_text(def, &mut self.ports_buf);
        self.budget.nodes -= 1;
        let text =
            self.path_buf.len() + self.ports_buf.len() + def.name.as_ref().map_or(0, String::len);
        self.budget.text = self.budget.text.saturating_sub(text);
        self.info.push(NodeInfo::new(
            id,
            parent,
            kind.name,
            kind.category,
            def.location,
            &self.path_buf,
            def.name.as_deref(),
            &self.ports_buf,
        ));
        let double = self.doubles.iter().position(|d| d.matches(&self.path_buf));
        if let Some(i) = double {
            self.double_used[i] = true;
            self.info.node_mut(id).double = true;
        }
        let double = double.map(|i| (&self.doubles[i], Vec::new()));
        if is_subtree && !def.children.is_empty() {
            self.diags.push(
                Diagnostic::new(def.children[0].location, "`SubTree` takes no children")
                    .at_node(&self.path_buf)
                    .expected("the subtree's nodes in the tree it names"),
            );
        }
        if !is_subtree && !def.incomplete && !kind.children.accepts(def.children.len()) {
            self.diags.push(
                Diagnostic::new(
                    def.location,
                    format!(
                        "`{}` takes {}, it has {}",
                        def.kind,
                        kind.children.describe(),
                        def.children.len()
                    ),
                )
                .at_node(&self.path_buf),
            );
        }
        let guards = self.guards(def, scope, id, is_subtree).map(Box::new);
        let ports = self.plan_ports.len();
        self.plan_ports
            .extend((0..kind.ports.len()).map(|_| PlanPort::Unset));
        debug_assert_eq!(self.plans.len(), id.index());
        self.plans.push(Plan {
            kind,
            ports,
            guards,
            double,
            children_written: def.children.len(),
        });
        if is_subtree {
            self.subtree(def, id, scope, tree_name);
        } else {
            self.ports(def, id, scope);
            for c in &def.children {
                self.node(c, scope, Some(id), Some(c.index));
            }
        }
        self.path_buf.truncate(parent_len);
        Some(id)
    }

    fn subtree_name(&mut self, def: &NodeDef) -> Option<String> {
        match def.attr("tree").map(|a| &a.value) {
            Some(AttrValue::Literal(v)) => v.as_str().map(str::to_string),
            _ => None,
        }
    }

    fn guards(
        &mut self,
        def: &NodeDef,
        scope: usize,
        node: NodeId,
        is_subtree: bool,
    ) -> Option<Guards> {
        if !def.attrs.iter().any(|a| a.key.starts_with('_')) {
            return None;
        }
        let mut g = Guards::default();
        let mut any = false;
        for attr in def.attrs.iter().filter(|a| a.key.starts_with('_')) {
            let Some((_, canonical)) = GUARDS.iter().find(|(k, _)| *k == &*attr.key) else {
                if is_subtree && attr.key == "_autoremap" {
                    continue;
                }
                let names = GUARDS.iter().map(|(k, _)| *k).chain(["_autoremap"]);
                self.diags.push(
                    Diagnostic::new(
                        attr.key_location,
                        format!("unknown attribute `{}`", attr.key),
                    )
                    .at_node(self.info.node(node).path())
                    .expected("`_skip_if`, `_success_if`, `_failure_if` or `_while`")
                    .suggest(self.suggest(attr.key, names)),
                );
                continue;
            };
            let Some(e) = self.expression(attr, scope, node) else {
                continue;
            };
            any = true;
            match *canonical {
                "_skip_if" => g.skip_if = Some(e),
                "_success_if" => g.success_if = Some(e),
                "_failure_if" => g.failure_if = Some(e),
                _ => g.while_ = Some(e),
            }
        }
        any.then_some(g)
    }

    fn expression(&mut self, attr: &crate::yaml::Attr, scope: usize, node: NodeId) -> Option<Expr> {
        let (text, plain) = match &attr.value {
            AttrValue::Literal(v) => (v.to_string(), v.is_plain()),
            AttrValue::Ref(k) => (format!("{{{k}}}"), true),
        };
        // A column inside the value only where the text is as written: one line, no escapes
        // (else the value's start). Offsets are bytes, columns characters.
        let as_written = !text.contains(['\n', '\\', '\'', '"']);
        let at = |offset: usize| Location {
            column: if as_written {
                let chars = text.get(..offset).map_or(0, |t| t.chars().count());
                attr.value_location.column + chars + usize::from(!plain)
            } else {
                attr.value_location.column
            },
            ..attr.value_location
        };
        match Expr::parse(&text) {
            Ok(mut e) => {
                let mut reads = Vec::new();
                e.resolve(&mut |k, off| {
                    let s = self.lookup(scope, k);
                    reads.push((s, off));
                    s
                });
                for (s, off) in reads {
                    self.slots[s.index()].readers.push((at(off), node));
                }
                Some(e)
            }
            Err(err) => {
                self.diags.push(
                    Diagnostic::new(
                        at(err.offset),
                        format!("in expression `{text}`: {}", err.message),
                    )
                    .at_node(self.info.node(node).path())
                    .expected("an expression like `battery > 0.2 && mode == 'pick'`"),
                );
                None
            }
        }
    }

    fn ports(&mut self, def: &'a NodeDef, id: NodeId, scope: usize) {
        let kind = self.plans[id.index()].kind;
        let base = self.plans[id.index()].ports;
        for attr in def.attrs.iter().filter(|a| !a.key.starts_with('_')) {
            let Some(i) = kind.ports.iter().position(|p| p.name == &*attr.key) else {
                let names: Vec<&str> = kind.ports.iter().map(|p| p.name).collect();
                let expected = if names.is_empty() {
                    format!("`{}` has no ports", kind.name)
                } else {
                    format!(
                        "one of {}",
                        names
                            .iter()
                            .map(|n| format!("`{n}`"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                };
                self.diags.push(
                    Diagnostic::new(
                        attr.key_location,
                        format!("unknown port `{}` of `{}`", attr.key, kind.name),
                    )
                    .at_node(self.info.node(id).path())
                    .expected(expected)
                    .suggest(self.suggest(attr.key, names)),
                );
                continue;
            };
            let spec = &kind.ports[i];
            if spec.kind == PortKind::Expression {
                if let Some(e) = self.expression(attr, scope, id) {
                    self.plan_ports[base + i] = PlanPort::Expr(e);
                }
                continue;
            }
            self.plan_ports[base + i] = match &attr.value {
                AttrValue::Ref(key) => {
                    if spec.literal_only {
                        self.diags.push(
                            Diagnostic::new(
                                attr.value_location,
                                format!(
                                    "port `{}` of `{}` must be a literal, not a blackboard key",
                                    spec.name, kind.name
                                ),
                            )
                            .at_node(self.info.node(id).path())
                            .expected(format!("a {} literal", spec.ty.name)),
                        );
                        continue;
                    }
                    let slot = self.lookup(scope, key);
                    let meta = &mut self.slots[slot.index()];
                    if spec.direction.reads() {
                        meta.readers.push((attr.value_location, id));
                    }
                    if spec.direction.writes() {
                        meta.written = true;
                    }
                    if spec.ty.id.is_some() && !matches!(spec.kind, PortKind::SameTypeAs(_)) {
                        let what = TypedBy::Port(spec.name, kind.name);
                        self.unify(slot, &spec.ty, &attr.value_location, what, id);
                    }
                    PlanPort::Slot(slot)
                }
                AttrValue::Literal(value) => {
                    if spec.direction == crate::ports::Direction::Out {
                        self.diags.push(
                            Diagnostic::new(
                                attr.value_location,
                                format!(
                                    "output port `{}` of `{}` needs a blackboard key",
                                    spec.name, kind.name
                                ),
                            )
                            .at_node(self.info.node(id).path())
                            .expected(format!("`{}: \"{{key}}\"`", spec.name)),
                        );
                        continue;
                    }
                    if matches!(spec.kind, PortKind::SameTypeAs(_)) || spec.ty.id.is_none() {
                        PlanPort::Deferred(value.clone(), attr.value_location)
                    } else {
                        match (spec.ty.parse)(value) {
                            Ok(v) => PlanPort::Value(v),
                            Err(e) => {
                                self.diags.push(literal_error(
                                    spec,
                                    kind,
                                    value,
                                    &e,
                                    &attr.value_location,
                                    self.info.node(id).path(),
                                ));
                                continue;
                            }
                        }
                    }
                }
            };
        }
        for (i, spec) in kind.ports.iter().enumerate() {
            let given = !matches!(self.plan_ports[base + i], PlanPort::Unset);
            if given || def.attr(spec.name).is_some() {
                continue;
            }
            if let Some(default) = &spec.default_literal {
                match (spec.ty.parse)(default) {
                    Ok(v) => self.plan_ports[base + i] = PlanPort::Value(v),
                    Err(e) => self.diags.push(
                        Diagnostic::new(
                            def.location,
                            format!("default of port `{}` is invalid: {e}", spec.name),
                        )
                        .at_node(self.info.node(id).path()),
                    ),
                }
            } else if spec.required {
                self.diags.push(
                    Diagnostic::new(
                        def.location,
                        format!(
                            "`{}` is missing its required port `{}`",
                            kind.name, spec.name
                        ),
                    )
                    .at_node(self.info.node(id).path())
                    .expected(format!(
                        "`{}: <{}>` ({})",
                        spec.name, spec.ty.name, spec.description
                    )),
                );
            }
        }
        // Ports typed like another port: relate the slots, or convert the literal later.
        for (i, spec) in kind.ports.iter().enumerate() {
            let PortKind::SameTypeAs(other) = spec.kind else {
                continue;
            };
            let Some(j) = kind.ports.iter().position(|p| p.name == other) else {
                continue;
            };
            if let PlanPort::Slot(target) = self.plan_ports[base + j] {
                match &self.plan_ports[base + i] {
                    PlanPort::Slot(s) => self.same_type.push((*s, target, def.location, id)),
                    PlanPort::Deferred(..) => self.deferred_follow.push((id, i, target)),
                    _ => {}
                }
            }
        }
    }

    fn subtree(&mut self, def: &'a NodeDef, id: NodeId, scope: usize, tree_name: Option<String>) {
        let path = self.info.node(id).path().to_string();
        let Some(name) = tree_name else {
            self.diags.push(
                Diagnostic::new(def.location, "`SubTree` needs the name of a tree")
                    .at_node(&path)
                    .expected("`SubTree: { tree: <name> }`"),
            );
            return;
        };
        let Some(tree) = self.doc.tree(&name) else {
            let loc = def
                .attr("tree")
                .map(|a| a.value_location)
                .unwrap_or(def.location);
            self.diags.push(
                Diagnostic::new(loc, format!("no tree named `{name}`"))
                    .at_node(&path)
                    .expected("the name of a tree under `trees:`")
                    .suggest(self.suggest(&name, self.doc.trees.iter().map(|t| t.name.as_str()))),
            );
            return;
        };
        if let Some(first) = self.stack.iter().position(|t| *t == name) {
            // From the tree that repeats, so the message is the same wherever the walk began.
            let cycle = self.stack[first..]
                .iter()
                .chain([&name])
                .cloned()
                .collect::<Vec<_>>()
                .join(" -> ");
            self.diags.push(
                Diagnostic::new(def.location, format!("subtree cycle: {cycle}"))
                    .at_node(&path)
                    .expected("trees that do not include themselves"),
            );
            return;
        }
        let autoremap = match def.attr("_autoremap").map(|a| &a.value) {
            None => false,
            Some(AttrValue::Literal(v)) if let Ok(b) = rosie_yaml::from_value::<bool>(v) => b,
            Some(_) => {
                let loc = def
                    .attr("_autoremap")
                    .map(|a| a.value_location)
                    .unwrap_or_default();
                self.diags.push(
                    Diagnostic::new(loc, "`_autoremap` must be true or false").at_node(&path),
                );
                false
            }
        };
        let child = self.scopes.len();
        self.scopes.push(Scope {
            path: path.to_string(),
            keys: HashMap::default(),
            parent: Some(scope),
            autoremap,
        });
        let mut remapped = Vec::new();
        for attr in def
            .attrs
            .iter()
            .filter(|a| !a.key.starts_with('_') && a.key != "tree")
        {
            match &attr.value {
                AttrValue::Ref(parent_key) => {
                    let s = self.lookup(scope, parent_key);
                    let remap = ScopeKey {
                        slot: s,
                        used: false,
                    };
                    self.scopes[child].keys.insert(attr.key.to_string(), remap);
                }
                AttrValue::Literal(value) => {
                    let s = self.new_slot(child, attr.key, false);
                    self.slots[s.index()].initial = Some((value.clone(), attr.value_location));
                }
            }
            remapped.push(attr);
        }
        for (key, loc, value) in &tree.blackboard {
            if remapped.iter().any(|a| *a.key == **key) {
                continue;
            }
            let s = self.new_slot(child, key, false);
            self.slots[s.index()].initial = Some((value.clone(), *loc));
        }
        self.stack.push(name.clone());
        if let Some(root) = &tree.root {
            self.node(root, child, Some(id), None);
        }
        self.stack.pop();
        for attr in remapped {
            if !self.scopes[child]
                .keys
                .get(attr.key)
                .is_some_and(|k| k.used)
            {
                let used: Vec<String> = self.scopes[child]
                    .keys
                    .iter()
                    .filter(|(_, k)| k.used)
                    .map(|(name, _)| name.clone())
                    .collect();
                self.diags.push(
                    Diagnostic::new(
                        attr.key_location,
                        format!("tree `{name}` has no key `{}`", attr.key),
                    )
                    .at_node(&path)
                    .expected(if used.is_empty() {
                        format!("tree `{name}` uses no keys")
                    } else {
                        let mut u = used.clone();
                        u.sort();
                        format!("one of its keys: {}", u.join(", "))
                    })
                    .suggest(self.suggest(attr.key, used.iter().map(String::as_str))),
                );
            }
        }
    }
}
