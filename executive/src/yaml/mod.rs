//! Reading tree files: YAML with a position on every node, so each error can say
//! `file:line:column`.
//!
//! Trees are read by [`reader`], not `serde_yaml`: serde_yaml's `Value` forgets where each node
//! was written and its deserializer stops at the first error, while the validator must report
//! every mistake in a file, each at its own line and column, and load a 1000-node tree well
//! under a millisecond.

mod convert;
mod document;
pub mod reader;

pub use convert::{json_to_display, node_to_json};
pub use document::{Attr, AttrValue, Document, NodeDef, TreeDef, load_file, load_str};

use crate::diagnostics::{FileName, Location};

/// The files of one load, indexed by the order they were read in.
#[derive(Debug, Default, Clone)]
pub struct Sources {
    files: Vec<FileName>,
}

impl Sources {
    pub(crate) fn add(&mut self, name: &str) -> usize {
        self.files.push(name.into());
        self.files.len() - 1
    }

    /// A position in one of the files.
    pub fn at(&self, source: usize, line: u32, column: u32) -> Location {
        Location {
            file: self
                .files
                .get(source)
                .copied()
                .unwrap_or_else(|| "<unknown>".into()),
            line: line as usize,
            column: column as usize,
        }
    }

    /// Location at the start of a file.
    pub fn file_start(&self, source: usize) -> Location {
        Location {
            file: self.files[source],
            line: 1,
            column: 1,
        }
    }
}
