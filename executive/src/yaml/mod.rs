//! Reading tree files: YAML with a position on every node, so each error can say
//! `file:line:column`.
//!
//! The YAML itself is read by [`rosie_yaml`] (a maintained YAML 1.2 parser's event stream, with
//! aliases, merge keys, the core schema and limits); this module turns its nodes into tree and
//! node definitions and follows `include`s. Literals stay [`YamlValue`]s until the type of their
//! port is known, so `1.50` can still be text for a `String` port.

mod document;

pub use document::{
    Attr, AttrValue, Document, NodeDef, TreeDef, load_file, load_file_with, load_str, load_str_with,
};
pub use rosie_yaml::{Arena, Kind, Limits as YamlLimits, Yaml, YamlNode, YamlValue};

use crate::diagnostics::{Diagnostic, FileName, Location};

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
}

/// Reads one YAML text that is not a tree file (a doubles file, a `--set` value): its top node
/// as an owned value, or every problem found, located in `name`.
pub fn read_value(
    name: &str,
    text: &str,
    limits: &YamlLimits,
) -> Result<YamlValue, Vec<Diagnostic>> {
    let file: FileName = name.into();
    let at = |line: u32, column: u32| Location {
        file,
        line: line as usize,
        column: column as usize,
    };
    let arena = Arena::for_text(text.len());
    match rosie_yaml::read(text, &arena, limits) {
        Ok(r) if r.problems.is_empty() => Ok(YamlValue::from_yaml(&r.root)),
        Ok(r) => Err(r
            .problems
            .into_iter()
            .map(|p| Diagnostic::new(at(p.line, p.column), p.message))
            .collect()),
        Err(e) => Err(vec![Diagnostic::new(at(e.line, e.column), e.message)]),
    }
}
