//! The bounds that keep a hostile file from exhausting the stack, the memory or the time.

/// Limits on what one YAML text may ask for. Each has an error that names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Deepest nesting of sequences and mappings. A mission tree nests about three YAML levels
    /// per tree level (node, child list, child), so the default allows trees 100 levels deep
    /// with room to spare; every recursive walk over the nodes (here and in the tree loader) is
    /// bounded by it.
    pub max_depth: usize,
    /// Most nodes that aliases may add to the document in total (an alias to a 10-node mapping
    /// adds 10). The default is far beyond any hand-written file's reuse, and far below what a
    /// "billion laughs" file asks for.
    pub max_alias_nodes: u64,
    /// Largest file [`crate::read_file`] reads. Tree files are hand-written: the 1000-node bench
    /// tree is 46 KB, so 16 MiB is hundreds of such trees.
    pub max_file_bytes: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_depth: 400,
            max_alias_nodes: 1_000_000,
            max_file_bytes: 16 << 20,
        }
    }
}
