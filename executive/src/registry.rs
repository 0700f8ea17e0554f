//! The node registry: every node kind the loader knows, with its ports, its children rule and the
//! factory that builds it. The JSON Schema, `rosie show` and the validator all read it, so a
//! kind registered once is checked, documented and completed in editors everywhere.

use crate::check::PlanPort;
use crate::error::BuildError;
use crate::leaf::{AsyncAction, AsyncLeaf, Condition, ConditionLeaf, SyncAction, SyncLeaf};
use crate::node::Behavior;
use crate::ports::{NodeConfig, PortSpec};
use crate::tree_info::Category;
use crate::value::{PortValue, TypeInfo};
use rustc_hash::FxHashMap;
use std::sync::Arc;

/// Builds the behaviour of one node from its resolved ports.
pub type Factory =
    Arc<dyn Fn(&mut NodeConfig<'_>) -> Result<Box<dyn Behavior>, BuildError> + Send + Sync>;

/// A kind's own checks of a node's literals and children, run when the tree is checked (by
/// `rosie validate` too, which has no robot), before any factory.
pub type Check = Arc<dyn Fn(&CheckCtx<'_>) -> Result<(), BuildError> + Send + Sync>;

/// What a kind's [`Check`] sees of a node: its literals, converted to the ports' types, and its
/// number of children.
pub struct CheckCtx<'a> {
    pub(crate) specs: &'a [PortSpec],
    pub(crate) ports: &'a [PlanPort],
    pub(crate) children: usize,
}

impl CheckCtx<'_> {
    fn index(&self, name: &str) -> Result<usize, BuildError> {
        self.specs
            .iter()
            .position(|p| p.name == name)
            .ok_or_else(|| BuildError::UndeclaredPort(name.to_string()))
    }

    /// The literal a port was given (or its default); `None` when it reads a key or is unset.
    pub fn literal<T: PortValue>(&self, name: &str) -> Result<Option<&T>, BuildError> {
        let i = self.index(name)?;
        let spec = &self.specs[i];
        if spec.ty.id.is_some() && !spec.ty.same(&TypeInfo::of::<T>()) {
            return Err(BuildError::PortType {
                port: name.to_string(),
                declared: spec.ty.name,
                requested: TypeInfo::of::<T>().name,
            });
        }
        Ok(match &self.ports[i] {
            PlanPort::Value(v) => v.as_any().downcast_ref::<T>(),
            _ => None,
        })
    }

    /// Does the port read or write a blackboard key?
    pub fn is_key(&self, name: &str) -> Result<bool, BuildError> {
        Ok(matches!(self.ports[self.index(name)?], PlanPort::Slot(_)))
    }

    /// Number of children.
    pub fn children(&self) -> usize {
        self.children
    }
}

/// How many children a kind takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Children {
    /// A leaf.
    None,
    /// A decorator.
    One,
    /// A composite: at least `min`, at most `max` (when given).
    Range {
        /// Fewest.
        min: usize,
        /// Most.
        max: Option<usize>,
    },
}

impl Children {
    /// Composite with at least one child.
    pub const MANY: Children = Children::Range { min: 1, max: None };

    /// Does `n` children fit?
    pub fn accepts(self, n: usize) -> bool {
        match self {
            Children::None => n == 0,
            Children::One => n == 1,
            Children::Range { min, max } => n >= min && max.is_none_or(|m| n <= m),
        }
    }

    /// "no children", "exactly one child", "2 to 3 children".
    pub fn describe(self) -> String {
        match self {
            Children::None => "no children".into(),
            Children::One => "exactly one child".into(),
            Children::Range { min, max: None } => format!("at least {min} child{}", plural(min)),
            Children::Range { min, max: Some(m) } if m == min => format!("exactly {m} children"),
            Children::Range { min, max: Some(m) } => format!("{min} to {m} children"),
        }
    }
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "ren" }
}

/// One registered node kind.
#[derive(Clone)]
pub struct NodeKind {
    /// Name as written in YAML (interned: node infos and tree files share it).
    pub name: &'static str,
    /// Classification.
    pub category: Category,
    /// One paragraph for the schema and docs.
    pub description: &'static str,
    /// Declared ports.
    pub ports: Vec<PortSpec>,
    /// Children rule.
    pub children: Children,
    pub(crate) check: Option<Check>,
    pub(crate) factory: Factory,
}

impl std::fmt::Debug for NodeKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NodeKind")
            .field("name", &self.name)
            .field("category", &self.category)
            .field(
                "ports",
                &self.ports.iter().map(|p| p.name).collect::<Vec<_>>(),
            )
            .finish()
    }
}

impl NodeKind {
    /// Starts a kind declaration (finished by the builder's `behavior`, `condition`,
    /// `sync_action` or `async_action`).
    #[allow(clippy::new_ret_no_self)]
    pub fn new(name: &str, category: Category, description: &'static str) -> KindBuilder {
        let children = match category {
            Category::Action | Category::Condition => Children::None,
            Category::Decorator | Category::SubTree => Children::One,
            Category::Control => Children::MANY,
        };
        KindBuilder {
            name: crate::interned::intern(name),
            category,
            description,
            ports: Vec::new(),
            children,
            check: None,
        }
    }

    /// A port by name.
    pub fn port(&self, name: &str) -> Option<&PortSpec> {
        self.ports.iter().find(|p| p.name == name)
    }
}

/// Declares a kind's ports and children, then its behaviour.
pub struct KindBuilder {
    name: &'static str,
    category: Category,
    description: &'static str,
    ports: Vec<PortSpec>,
    children: Children,
    check: Option<Check>,
}

impl KindBuilder {
    /// Adds the kind's own checks of a node's literals and children (run by `rosie validate`,
    /// without a robot). A factory may assume they passed.
    pub fn check<F>(mut self, f: F) -> Self
    where
        F: Fn(&CheckCtx<'_>) -> Result<(), BuildError> + Send + Sync + 'static,
    {
        self.check = Some(Arc::new(f));
        self
    }

    /// Adds a port.
    pub fn port(mut self, p: PortSpec) -> Self {
        self.ports.push(p);
        self
    }

    /// Sets the children rule.
    pub fn children(mut self, c: Children) -> Self {
        self.children = c;
        self
    }

    /// Finishes with a factory of any behaviour (composites, decorators).
    pub fn behavior<B, F>(self, f: F) -> NodeKind
    where
        B: Behavior + 'static,
        F: Fn(&mut NodeConfig<'_>) -> Result<B, BuildError> + Send + Sync + 'static,
    {
        NodeKind {
            name: self.name,
            category: self.category,
            description: self.description,
            ports: self.ports,
            children: self.children,
            check: self.check,
            factory: Arc::new(move |cfg| Ok(Box::new(f(cfg)?) as Box<dyn Behavior>)),
        }
    }

    /// Finishes with a condition factory.
    pub fn condition<C, F>(self, f: F) -> NodeKind
    where
        C: Condition,
        F: Fn(&mut NodeConfig<'_>) -> Result<C, BuildError> + Send + Sync + 'static,
    {
        self.behavior(move |cfg| Ok(ConditionLeaf(f(cfg)?)))
    }

    /// Finishes with a sync action factory.
    pub fn sync_action<A, F>(self, f: F) -> NodeKind
    where
        A: SyncAction,
        F: Fn(&mut NodeConfig<'_>) -> Result<A, BuildError> + Send + Sync + 'static,
    {
        self.behavior(move |cfg| Ok(SyncLeaf(f(cfg)?)))
    }

    /// Finishes with an async action factory.
    pub fn async_action<A, F>(self, f: F) -> NodeKind
    where
        A: AsyncAction,
        F: Fn(&mut NodeConfig<'_>) -> Result<A, BuildError> + Send + Sync + 'static,
    {
        self.behavior(move |cfg| Ok(AsyncLeaf::new(f(cfg)?)))
    }
}

/// A second registration under a taken name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("node kind `{0}` is already registered")]
pub struct DuplicateKind(pub String);

/// The set of node kinds a loader accepts.
///
/// Kinds are kept in name order (for the schema and suggestions) with a hash index beside them:
/// the loader looks up every node's kind, and a 1000-node tree is a thousand lookups.
#[derive(Clone, Debug, Default)]
pub struct Registry {
    kinds: Vec<NodeKind>,
    index: FxHashMap<&'static str, usize>,
}

impl Registry {
    /// No kinds at all (not even the built-ins).
    pub fn empty() -> Registry {
        Registry::default()
    }

    /// The built-in nodes (BehaviorTree.CPP v4's standard library).
    pub fn with_builtins() -> Registry {
        let mut r = Registry::empty();
        crate::nodes::register_builtins(&mut r);
        r
    }

    /// Adds a kind.
    pub fn register(&mut self, kind: NodeKind) -> Result<(), DuplicateKind> {
        if self.index.contains_key(kind.name) {
            return Err(DuplicateKind(kind.name.to_string()));
        }
        self.replace(kind);
        Ok(())
    }

    /// Adds or replaces a kind.
    pub fn replace(&mut self, kind: NodeKind) {
        match self.kinds.binary_search_by(|k| k.name.cmp(kind.name)) {
            Ok(i) => self.kinds[i] = kind,
            Err(i) => {
                self.kinds.insert(i, kind);
                // Registration is rare and a registry small: re-index everything.
                self.index = self
                    .kinds
                    .iter()
                    .enumerate()
                    .map(|(i, k)| (k.name, i))
                    .collect();
            }
        }
    }

    /// A kind by name.
    pub fn get(&self, name: &str) -> Option<&NodeKind> {
        self.index.get(name).map(|&i| &self.kinds[i])
    }

    /// All kinds, by name.
    pub fn kinds(&self) -> impl Iterator<Item = &NodeKind> {
        self.kinds.iter()
    }

    /// All names, in order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.kinds.iter().map(|k| k.name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::context::TickCtx;
    use crate::error::NodeError;
    use crate::status::Status;

    struct Done;

    impl SyncAction for Done {
        fn tick(&mut self, _ctx: &mut TickCtx<'_>) -> Result<Status, NodeError> {
            Ok(Status::Success)
        }
    }

    fn kind(name: &str, description: &'static str) -> NodeKind {
        NodeKind::new(name, Category::Action, description).sync_action(|_| Ok(Done))
    }

    #[test]
    fn kinds_are_found_by_name_and_listed_in_name_order() {
        let mut r = Registry::empty();
        for name in ["b", "a", "c"] {
            r.register(kind(name, "first")).unwrap();
        }
        assert_eq!(r.names().collect::<Vec<_>>(), ["a", "b", "c"]);
        for name in ["a", "b", "c"] {
            assert_eq!(r.get(name).map(|k| k.name), Some(name));
        }
        assert!(r.get("d").is_none());

        r.replace(kind("b", "second"));
        assert_eq!(r.names().collect::<Vec<_>>(), ["a", "b", "c"]);
        assert_eq!(r.get("b").map(|k| k.description), Some("second"));
        assert_eq!(
            r.register(kind("a", "again")),
            Err(DuplicateKind("a".into()))
        );
        r.replace(kind("aa", "new"));
        assert_eq!(r.names().collect::<Vec<_>>(), ["a", "aa", "b", "c"]);
        assert_eq!(r.get("c").map(|k| k.description), Some("first"));
    }
}
