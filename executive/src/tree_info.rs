//! Static facts about a built tree's nodes: identity, path, kind and where in which file each came
//! from. Observers, `rosie show` and error messages read these; the hot tick path never does.

use crate::diagnostics::Location;

/// Index of a node in its tree, stable for the tree's life (pre-order).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
pub struct NodeId(pub(crate) u32);

impl NodeId {
    /// Pre-order index.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// What kind of node this is, as BehaviorTree.CPP classifies them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Category {
    /// A leaf that does something.
    Action,
    /// A leaf that checks something and never runs.
    Condition,
    /// A composite with several children.
    Control,
    /// A node with exactly one child.
    Decorator,
    /// The root of an instantiated subtree.
    SubTree,
}

impl Category {
    /// Lower-case name.
    pub fn as_str(self) -> &'static str {
        match self {
            Category::Action => "action",
            Category::Condition => "condition",
            Category::Control => "control",
            Category::Decorator => "decorator",
            Category::SubTree => "subtree",
        }
    }
}

/// One node's static description.
#[derive(Clone)]
pub struct NodeInfo {
    /// Pre-order id.
    pub id: NodeId,
    /// Parent node (`None` for the root).
    pub parent: Option<NodeId>,
    /// Node kind (`Sequence`, `approach`).
    pub kind: &'static str,
    /// Classification.
    pub category: Category,
    /// Where the node is written.
    pub location: Location,
    /// Set when a test double replaced this node's behaviour.
    pub double: bool,
    /// Path, name and ports, one after the other in one allocation (a tree has thousands of
    /// nodes and is built on every load).
    text: Box<str>,
    /// Lengths of the path and of the name in `text`.
    path_len: u32,
    name_len: Option<u32>,
}

impl std::fmt::Debug for NodeInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NodeInfo")
            .field("id", &self.id)
            .field("parent", &self.parent)
            .field("kind", &self.kind)
            .field("path", &self.path())
            .field("name", &self.name())
            .field("ports", &self.ports())
            .field("category", &self.category)
            .field("location", &self.location)
            .field("double", &self.double)
            .finish()
    }
}

impl NodeInfo {
    /// A node's description; `path`, `name` and `ports` are copied.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        id: NodeId,
        parent: Option<NodeId>,
        kind: &'static str,
        category: Category,
        location: Location,
        path: &str,
        name: Option<&str>,
        ports: &str,
    ) -> NodeInfo {
        let name_text = name.unwrap_or_default();
        let mut text = String::with_capacity(path.len() + name_text.len() + ports.len());
        text.push_str(path);
        text.push_str(name_text);
        text.push_str(ports);
        let len = |s: &str| u32::try_from(s.len()).expect("node text shorter than 4 GiB");
        NodeInfo {
            id,
            parent,
            kind,
            category,
            location,
            double: false,
            text: text.into_boxed_str(),
            path_len: len(path),
            name_len: name.map(len),
        }
    }

    /// Path in the tree: `main/Sequence/2:Fallback/0:approach` (a named node uses its name).
    pub fn path(&self) -> &str {
        &self.text[..self.path_len as usize]
    }

    /// The `name:` given in YAML, if any.
    pub fn name(&self) -> Option<&str> {
        let start = self.path_len as usize;
        self.name_len.map(|n| &self.text[start..start + n as usize])
    }

    /// The node's ports as written (`goal={grasp}`), for display.
    pub fn ports(&self) -> &str {
        let start = self.path_len as usize + self.name_len.unwrap_or(0) as usize;
        &self.text[start..]
    }

    /// Kind, plus the name in quotes when there is one.
    pub fn label(&self) -> String {
        match self.name() {
            Some(n) => format!("{} \"{}\"", self.kind, n),
            None => self.kind.to_string(),
        }
    }
}

/// Every node of a tree, indexed by [`NodeId`].
#[derive(Clone, Debug, Default)]
pub struct TreeInfo {
    name: String,
    nodes: Vec<NodeInfo>,
    /// Per node: first child, last child and next sibling (no allocation per node).
    links: Vec<Links>,
}

#[derive(Clone, Copy, Debug, Default)]
struct Links {
    first: Option<NodeId>,
    last: Option<NodeId>,
    next: Option<NodeId>,
}

impl TreeInfo {
    pub(crate) fn new(name: String) -> TreeInfo {
        TreeInfo {
            name,
            nodes: Vec::new(),
            links: Vec::new(),
        }
    }

    pub(crate) fn reserve(&mut self, n: usize) {
        self.nodes.reserve(n);
        self.links.reserve(n);
    }

    pub(crate) fn push(&mut self, info: NodeInfo) -> NodeId {
        let id = info.id;
        if let Some(p) = info.parent {
            let parent = &mut self.links[p.index()];
            match parent.last.replace(id) {
                Some(prev) => self.links[prev.index()].next = Some(id),
                None => parent.first = Some(id),
            }
        }
        self.nodes.push(info);
        self.links.push(Links::default());
        id
    }

    pub(crate) fn shrink_to_fit(&mut self) {
        self.nodes.shrink_to_fit();
        self.links.shrink_to_fit();
    }

    pub(crate) fn next_id(&self) -> NodeId {
        NodeId(self.nodes.len() as u32)
    }

    pub(crate) fn first_child(&self, id: NodeId) -> Option<NodeId> {
        self.links[id.index()].first
    }

    pub(crate) fn next_sibling(&self, id: NodeId) -> Option<NodeId> {
        self.links[id.index()].next
    }

    pub(crate) fn child_count(&self, id: NodeId) -> usize {
        self.children(id).count()
    }

    pub(crate) fn node_mut(&mut self, id: NodeId) -> &mut NodeInfo {
        &mut self.nodes[id.index()]
    }

    /// The tree's name (the main tree of the file).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// No nodes?
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// One node.
    pub fn node(&self, id: NodeId) -> &NodeInfo {
        &self.nodes[id.index()]
    }

    /// A node's children, in order.
    pub fn children(&self, id: NodeId) -> impl Iterator<Item = NodeId> + '_ {
        std::iter::successors(self.links[id.index()].first, |c| self.links[c.index()].next)
    }

    /// All nodes in pre-order.
    pub fn nodes(&self) -> &[NodeInfo] {
        &self.nodes
    }

    /// The first node whose path is `path`.
    pub fn find(&self, path: &str) -> Option<&NodeInfo> {
        self.nodes.iter().find(|n| n.path() == path)
    }
}
