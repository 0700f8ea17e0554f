//! Positioned YAML nodes, kept in an arena: reading a file costs a few allocations instead of one
//! per list or mapping, and dropping the nodes costs nothing (the tree loader walks them once and
//! keeps only what it needs).

/// Where [`crate::read`] puts the nodes; they live as long as it does.
#[derive(Default)]
pub struct Arena(pub(crate) bumpalo::Bump);

impl Arena {
    /// An empty arena.
    pub fn new() -> Arena {
        Arena::default()
    }

    /// An arena sized for the nodes of a `text_len`-byte file, so that reading it rarely needs
    /// a second chunk: 3 bytes of nodes per byte of text, which the shipped mission files stay
    /// under (a test in `read.rs` reads them).
    pub fn for_text(text_len: usize) -> Arena {
        Arena(bumpalo::Bump::with_capacity(
            text_len.saturating_mul(3).saturating_add(1024),
        ))
    }

    /// Bytes the arena holds (for tests of its sizing).
    pub fn allocated_bytes(&self) -> usize {
        self.0.allocated_bytes()
    }
}

/// A YAML node and where it starts (1-based line and column, in characters).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Yaml<'s> {
    /// What it is.
    pub kind: Kind<'s>,
    /// 1-based line.
    pub line: u32,
    /// 1-based column, in characters.
    pub column: u32,
}

/// The three kinds of YAML node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind<'s> {
    /// A scalar; `plain` when unquoted and untagged (so `1.5` is a number and `"1.5"` text), or
    /// tagged with a core-schema type other than `!!str`.
    Scalar {
        /// The text, unescaped and folded.
        text: &'s str,
        /// Resolved by the core schema (see [`crate::resolve`])?
        plain: bool,
    },
    /// A sequence.
    Seq(&'s [Yaml<'s>]),
    /// A mapping, in order, merge keys applied.
    Map(&'s [(Yaml<'s>, Yaml<'s>)]),
}

impl<'s> Yaml<'s> {
    /// The scalar text, if this is a scalar.
    pub fn as_str(&self) -> Option<&'s str> {
        match self.kind {
            Kind::Scalar { text, .. } => Some(text),
            _ => None,
        }
    }

    /// A plain scalar that the core schema reads as null (empty, `~`, `null`).
    pub fn is_null(&self) -> bool {
        matches!(self.kind, Kind::Scalar { text, plain: true } if crate::schema::is_null(text))
    }

    /// The entries, if this is a mapping.
    pub fn as_map(&self) -> Option<&'s [(Yaml<'s>, Yaml<'s>)]> {
        match self.kind {
            Kind::Map(m) => Some(m),
            _ => None,
        }
    }

    /// The items, if this is a sequence.
    pub fn as_seq(&self) -> Option<&'s [Yaml<'s>]> {
        match self.kind {
            Kind::Seq(s) => Some(s),
            _ => None,
        }
    }

    /// A mapping's value by key.
    pub fn get(&self, key: &str) -> Option<&'s Yaml<'s>> {
        self.as_map()?
            .iter()
            .find(|(k, _)| k.as_str() == Some(key))
            .map(|(_, v)| v)
    }
}
