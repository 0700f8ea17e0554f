//! Load-time errors that say where and what: `file:line:column`, the node's path in the tree,
//! what was expected, and a suggestion where one exists. The loader collects every error in a
//! file before it gives up, so a user fixes them all in one pass.

pub use crate::interned::FileName;
use std::fmt;

/// A place in a tree file (line and column are 1-based). Plain data: copying one is free.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct Location {
    /// File as it was named (relative paths stay relative).
    pub file: FileName,
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub column: usize,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file, self.line, self.column)
    }
}

/// One problem found in a tree file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// Where.
    pub location: Location,
    /// The node's path in the tree, when the problem belongs to a node.
    pub node_path: Option<String>,
    /// What is wrong.
    pub message: String,
    /// What would have been right.
    pub expected: Option<String>,
    /// A likely fix (`did you mean `approach`?`).
    pub suggestion: Option<String>,
}

impl Diagnostic {
    /// A problem at a location.
    pub fn new(location: Location, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            location,
            node_path: None,
            message: message.into(),
            expected: None,
            suggestion: None,
        }
    }

    /// Names the node the problem belongs to.
    pub fn at_node(mut self, path: impl AsRef<str>) -> Diagnostic {
        self.node_path = Some(path.as_ref().to_string());
        self
    }

    /// Says what was expected.
    pub fn expected(mut self, e: impl Into<String>) -> Diagnostic {
        self.expected = Some(e.into());
        self
    }

    /// Adds a suggestion, if there is one.
    pub fn suggest(mut self, s: Option<String>) -> Diagnostic {
        if s.is_some() {
            self.suggestion = s;
        }
        self
    }
}

impl fmt::Display for Diagnostic {
    /// `trees/x.yaml:12:7: unknown node kind `aproach` (in main/Sequence/1:aproach); expected a
    /// registered node kind; did you mean `approach`?` — one line, so editors and grep work.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.location, self.message)?;
        if let Some(p) = &self.node_path {
            write!(f, " (in {p})")?;
        }
        if let Some(e) = &self.expected {
            write!(f, "; expected {e}")?;
        }
        if let Some(s) = &self.suggestion {
            write!(f, "; {s}")?;
        }
        Ok(())
    }
}

/// Every problem found in one load, in file order.
#[derive(Clone, Debug, Default, PartialEq, Eq, thiserror::Error)]
pub struct Diagnostics(pub Vec<Diagnostic>);

impl Diagnostics {
    /// Adds one.
    pub fn push(&mut self, d: Diagnostic) {
        self.0.push(d);
    }
    /// None found?
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
    /// How many.
    pub fn len(&self) -> usize {
        self.0.len()
    }
    /// Iterates in order.
    pub fn iter(&self) -> impl Iterator<Item = &Diagnostic> {
        self.0.iter()
    }
    /// Sorts by location and drops exact duplicates (a subtree used twice reports once).
    pub fn sort_dedup(&mut self) {
        // By message too, so that the copies of a subtree's problems end up side by side.
        self.0.sort_by(|a, b| {
            (a.location, &a.message, &a.node_path).cmp(&(b.location, &b.message, &b.node_path))
        });
        self.0
            .dedup_by(|a, b| a.location == b.location && a.message == b.message);
    }
}

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{d}")?;
        }
        Ok(())
    }
}

/// The longest word [`did_you_mean`] compares.
const MAX_SUGGESTED: usize = 64;

/// `did you mean `x`?` for the candidate closest to `word`, when one is close enough.
pub fn did_you_mean<'a>(
    word: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<String> {
    // Names are short; comparing long text costs its length squared and suggests nothing.
    if word.len() > MAX_SUGGESTED {
        return None;
    }
    let lower = word.to_ascii_lowercase();
    let mut best: Option<(f64, &str)> = None;
    for c in candidates.into_iter().filter(|c| c.len() <= MAX_SUGGESTED) {
        let score = strsim::jaro_winkler(&lower, &c.to_ascii_lowercase());
        let distance = strsim::levenshtein(&lower, &c.to_ascii_lowercase());
        let close = score > 0.85 || distance <= (word.len().max(3) / 3);
        // Ties go to the first in name order, so the suggestion does not depend on the order
        // the candidates come in (often a hash map's).
        if close && best.is_none_or(|(s, b)| score > s || (score == s && c < b)) {
            best = Some((score, c));
        }
    }
    best.map(|(_, c)| format!("did you mean `{c}`?"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggests_close_names_only() {
        let kinds = ["approach", "perceive", "Sequence", "Fallback"];
        assert_eq!(
            did_you_mean("aproach", kinds).as_deref(),
            Some("did you mean `approach`?")
        );
        assert_eq!(
            did_you_mean("sequence", kinds).as_deref(),
            Some("did you mean `Sequence`?")
        );
        assert_eq!(did_you_mean("zzzzzz", kinds), None);
        assert_eq!(
            did_you_mean("q", ["f", "e", "a"]).as_deref(),
            Some("did you mean `a`?"),
            "equally close: the first by name, whatever the order given"
        );
    }

    #[test]
    fn sorted_by_file_name_line_column_and_deduplicated() {
        // Interned in the opposite order of their names: the order is by name, not by id.
        let z = FileName::intern("z_sorted_second.yaml");
        let a = FileName::intern("a_sorted_first.yaml");
        let at = |file, line, column| Location { file, line, column };
        let d = |loc, msg: &str, node: &str| Diagnostic::new(loc, msg).at_node(node);
        let mut all = Diagnostics(vec![
            d(at(z, 1, 2), "second", "main/x"),
            d(at(z, 1, 1), "first", "main/0:t/y"),
            d(at(z, 1, 1), "other", "main/0:t/y"),
            d(at(a, 9, 9), "earliest", "main"),
            d(at(z, 1, 1), "first", "main/1:t/y"),
            d(at(z, 1, 1), "other", "main/1:t/y"),
        ]);
        all.sort_dedup();
        let got: Vec<String> = all.iter().map(ToString::to_string).collect();
        assert_eq!(
            got,
            [
                "a_sorted_first.yaml:9:9: earliest (in main)",
                "z_sorted_second.yaml:1:1: first (in main/0:t/y)",
                "z_sorted_second.yaml:1:1: other (in main/0:t/y)",
                "z_sorted_second.yaml:1:2: second (in main/x)",
            ]
        );
    }

    #[test]
    fn one_line_display() {
        let d = Diagnostic::new(
            Location {
                file: "trees/x.yaml".into(),
                line: 12,
                column: 7,
            },
            "unknown node kind `aproach`",
        )
        .at_node("main/Sequence/1:aproach")
        .expected("a registered node kind")
        .suggest(Some("did you mean `approach`?".into()));
        assert_eq!(
            d.to_string(),
            "trees/x.yaml:12:7: unknown node kind `aproach` (in main/Sequence/1:aproach); \
             expected a registered node kind; did you mean `approach`?"
        );
    }
}
