//! The bounds on what a tree file may ask of the loader, so that a hostile or mistaken file ends
//! in an error that names the limit, never in a stack overflow, a hang or an allocation without
//! end.

/// Limits on one load: the YAML text, then the tree it expands to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Nesting, alias expansion and file size of the YAML (see [`rosie_yaml::Limits`]).
    pub yaml: rosie_yaml::Limits,
    /// Deepest nesting of nodes, subtrees included. Ticking, halting and dropping a tree recurse
    /// once per level; at 256 levels that stays far inside a 2 MiB thread stack (a test ticks,
    /// halts, renders and drops a tree at the limit on one), and a mission of the seed's shape is
    /// under 20 levels deep.
    pub max_tree_depth: usize,
    /// Most nodes a tree may expand to, subtrees included (a tree that calls a subtree twice
    /// holds two copies of it). At about 260 bytes a node, 100,000 nodes are 26 MB; the mission
    /// trees this project ships have a few hundred.
    pub max_nodes: usize,
    /// Most bytes of node text a tree may expand to: each node's path, name and ports as written
    /// (shown by `rosie show` and in errors). A literal or a long name is copied into every
    /// instance of its subtree, so this bounds the memory and time those copies cost. A path
    /// grows with its depth, so a deep tree reaches this sooner than a flat one of as many
    /// nodes.
    pub max_text_bytes: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            yaml: rosie_yaml::Limits::default(),
            max_tree_depth: 256,
            max_nodes: 100_000,
            max_text_bytes: 64 << 20,
        }
    }
}
