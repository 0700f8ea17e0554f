//! The tree file format: parsing YAML into tree and node definitions, following `include`s.
//!
//! ```yaml
//! include: [skills.yaml]          # other tree files, relative to this one
//! main: pick_and_place            # the tree `rosie run` starts (default: `main`)
//! trees:
//!   pick_and_place:
//!     blackboard: { drop_pose: [0.5, -0.3, 0.9] }   # initial values of this tree's keys
//!     root:
//!       Sequence:
//!         - SubTree: { tree: clear_view }
//!         - RetryUntilSuccessful:
//!             num_attempts: 3
//!             child: { SubTree: { tree: grasp, target: "{object}" } }
//! ```
//!
//! A node is a mapping with one key, its kind. The value is nothing (`- AlwaysSuccess`), a list
//! of children (`Sequence: [...]`), or a mapping of ports and attributes: `name`, `children`
//! (composites), `child` (decorators), `_skip_if`/`_success_if`/`_failure_if`/`_while`, and the
//! ports. A port takes a literal or a blackboard reference, written `"{key}"` or `{key}`.

use super::Sources;
use crate::diagnostics::{Diagnostic, Diagnostics, Location, did_you_mean};
use rosie_yaml::{Arena, Kind, Limits, Yaml, YamlValue};
use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};
use std::path::{Path, PathBuf};

/// A port or attribute value as written.
#[derive(Debug, Clone, PartialEq)]
pub enum AttrValue {
    /// `{key}`: a blackboard reference.
    Ref(String),
    /// Any other YAML value, converted to the port's type once that is known.
    Literal(YamlValue),
}

/// One `key: value` of a node.
#[derive(Debug, Clone)]
pub struct Attr {
    /// Port or attribute name (interned: the same few names repeat in every tree).
    pub key: &'static str,
    /// Where the key is.
    pub key_location: Location,
    /// The value.
    pub value: AttrValue,
    /// Where the value is.
    pub value_location: Location,
}

/// A node as written.
#[derive(Debug, Clone)]
pub struct NodeDef {
    /// Kind (`Sequence`, `approach`; interned, like port names).
    pub kind: &'static str,
    /// Where the kind is written.
    pub location: Location,
    /// `name:`.
    pub name: Option<String>,
    /// Ports and `_` attributes, in order.
    pub attrs: Vec<Attr>,
    /// Children, in order.
    pub children: Vec<NodeDef>,
    /// Its place among its siblings as written, so that node paths keep their numbers when a
    /// sibling before it could not be read.
    pub index: usize,
    /// Some child could not be read (already reported): its count is not checked.
    pub incomplete: bool,
}

impl NodeDef {
    /// An attribute by key.
    pub fn attr(&self, key: &str) -> Option<&Attr> {
        self.attrs.iter().find(|a| a.key == key)
    }

    /// Number of nodes in this subtree (itself included).
    pub fn count(&self) -> usize {
        1 + self.children.iter().map(NodeDef::count).sum::<usize>()
    }
}

/// A tree as written under `trees:`.
#[derive(Debug, Clone)]
pub struct TreeDef {
    /// Name.
    pub name: String,
    /// Where its name is.
    pub location: Location,
    /// `description:`.
    pub description: Option<String>,
    /// `blackboard:` initial values, in order.
    pub blackboard: Vec<(String, Location, YamlValue)>,
    /// `root:`.
    pub root: Option<NodeDef>,
}

/// Every tree of a file and its includes.
#[derive(Debug, Clone, Default)]
pub struct Document {
    /// The file names of the load.
    pub sources: Sources,
    /// Trees in file order (included files first).
    pub trees: Vec<TreeDef>,
    /// `main:` of the top file.
    pub main: Option<(String, Location)>,
    /// The top file's name.
    pub path: String,
    /// Trees by name (the loader keeps it; a file may hold many trees, and every subtree call
    /// looks one up).
    index: HashMap<String, usize>,
}

impl Document {
    /// A tree by name.
    pub fn tree(&self, name: &str) -> Option<&TreeDef> {
        if self.index.len() == self.trees.len() {
            return self.index.get(name).map(|&i| &self.trees[i]);
        }
        // Trees added by hand, not by the loader.
        self.trees.iter().find(|t| t.name == name)
    }

    fn push_tree(&mut self, tree: TreeDef) {
        self.index.insert(tree.name.clone(), self.trees.len());
        self.trees.push(tree);
    }

    /// The tree `rosie run` starts: `main:`, else the tree named `main`, else the only tree.
    pub fn main_tree(&self) -> Result<&TreeDef, Box<Diagnostic>> {
        if let Some((name, loc)) = &self.main {
            return self.tree(name).ok_or_else(|| {
                let names = self.trees.iter().map(|t| t.name.as_str());
                Box::new(
                    Diagnostic::new(*loc, format!("`main: {name}` names no tree"))
                        .expected("the name of a tree under `trees:`")
                        .suggest(did_you_mean(name, names)),
                )
            });
        }
        if let Some(t) = self.tree("main") {
            return Ok(t);
        }
        match self.trees.as_slice() {
            [only] => Ok(only),
            _ => Err(Box::new(
                Diagnostic::new(
                    Location {
                        file: self.path.as_str().into(),
                        line: 1,
                        column: 1,
                    },
                    "no main tree: the file has no `main:` and no tree named `main`",
                )
                .expected("`main: <tree name>` at the top of the file"),
            )),
        }
    }
}

/// Reads a tree file and everything it includes. Returns the document and every problem found
/// (the document holds what could be read even when there are problems).
pub fn load_file(path: &Path) -> (Document, Diagnostics) {
    load_file_with(path, &Limits::default())
}

/// [`load_file`] with other limits.
pub fn load_file_with(path: &Path, limits: &Limits) -> (Document, Diagnostics) {
    let mut loader = Loader::new(limits);
    loader.doc.path = path.display().to_string();
    loader.file(path, None);
    (loader.doc, loader.diags)
}

/// Reads tree YAML from a string; `name` is used in locations, includes are relative to the
/// current directory.
pub fn load_str(name: &str, text: &str) -> (Document, Diagnostics) {
    load_str_with(name, text, &Limits::default())
}

/// [`load_str`] with other limits.
pub fn load_str_with(name: &str, text: &str, limits: &Limits) -> (Document, Diagnostics) {
    let mut loader = Loader::new(limits);
    loader.doc.path = name.to_string();
    loader.text(name, text, Path::new("."), true);
    (loader.doc, loader.diags)
}

struct Loader {
    doc: Document,
    diags: Diagnostics,
    limits: Limits,
    /// Every file read, so a file included twice (a diamond) is read once.
    seen: HashSet<PathBuf>,
    /// The files being read, outermost first: an include of one of them is a cycle.
    reading: Vec<(PathBuf, String)>,
    /// Set by `children` when one could not be read; taken by the parent.
    incomplete: bool,
    /// The file being read.
    source: usize,
    /// Node kinds and port names, shared: a tree repeats the same few many times.
    names: HashSet<&'static str>,
}

/// The longest node kind or port name kept whole (longer text cannot be either).
const MAX_NAME: usize = 64;

/// Deepest chain of includes: reading an include recurses, and a hand-written project has a
/// few levels (a mission, its skills, their common trees).
const MAX_INCLUDE_DEPTH: usize = 32;

const FILE_KEYS: [&str; 3] = ["include", "main", "trees"];
const TREE_KEYS: [&str; 3] = ["description", "blackboard", "root"];

impl Loader {
    fn new(limits: &Limits) -> Loader {
        Loader {
            doc: Document::default(),
            diags: Diagnostics::default(),
            limits: *limits,
            seen: HashSet::default(),
            reading: Vec::new(),
            incomplete: false,
            source: 0,
            names: HashSet::default(),
        }
    }

    /// Reads a file (the top file, or an include written at `included_from`). Includes are
    /// trusted like the file that names them: any path the user can read, relative to the
    /// including file's directory or absolute.
    fn file(&mut self, path: &Path, included_from: Option<Location>) {
        let name = path.display().to_string();
        let canonical = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
        if let Some(i) = self.reading.iter().position(|(p, _)| *p == canonical) {
            let cycle: Vec<&str> = self.reading[i..]
                .iter()
                .map(|(_, n)| n.as_str())
                .chain([name.as_str()])
                .collect();
            let loc = included_from.unwrap_or_default();
            self.diags.push(
                Diagnostic::new(loc, format!("include cycle: {}", cycle.join(" -> ")))
                    .expected("files that include each other without a cycle"),
            );
            return;
        }
        if !self.seen.insert(canonical.clone()) {
            return;
        }
        if self.reading.len() >= MAX_INCLUDE_DEPTH {
            let loc = included_from.unwrap_or_default();
            self.diags.push(Diagnostic::new(
                loc,
                format!(
                    "includes nest deeper than {MAX_INCLUDE_DEPTH} files here (the limit on \
                     include depth)"
                ),
            ));
            return;
        }
        match rosie_yaml::read_file(path, self.limits.max_file_bytes) {
            Ok(text) => {
                let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
                let top = included_from.is_none();
                self.reading.push((canonical, name.clone()));
                self.text(&name, &text, &dir, top);
                self.reading.pop();
            }
            Err(e) => {
                let loc = included_from.unwrap_or(Location {
                    file: name.as_str().into(),
                    line: 1,
                    column: 1,
                });
                self.diags.push(Diagnostic::new(loc, e.to_string()));
            }
        }
    }

    /// A node kind or port name, interned (see `crate::interned`). The table keeps what it is
    /// given for the life of the process, so text too long to be a name (a stray scalar where a
    /// node was expected) is cut to its first [`MAX_NAME`] bytes, which is all an error message
    /// about it needs.
    fn intern(&mut self, s: &str) -> &'static str {
        if let Some(&a) = self.names.get(s) {
            return a;
        }
        let a = if s.len() <= MAX_NAME {
            crate::interned::intern(s)
        } else {
            let mut end = MAX_NAME;
            while !s.is_char_boundary(end) {
                end -= 1;
            }
            crate::interned::intern(&format!("{}...", &s[..end]))
        };
        self.names.insert(a);
        a
    }

    /// A mapping key's text; a key that is a list or a mapping is an error (and reads as empty).
    fn key_text<'y>(&mut self, key: &Yaml<'y>) -> &'y str {
        match key.as_str() {
            Some(text) => text,
            None => {
                let d = self
                    .error(key, "a key must be text, not a list or a mapping")
                    .expected("`name: value`");
                self.diags.push(d);
                ""
            }
        }
    }

    fn loc(&self, node: &Yaml<'_>) -> Location {
        self.doc.sources.at(self.source, node.line, node.column)
    }

    fn error(&mut self, node: &Yaml<'_>, msg: impl Into<String>) -> Diagnostic {
        Diagnostic::new(self.loc(node), msg)
    }

    fn text(&mut self, name: &str, text: &str, dir: &Path, top: bool) {
        let source = self.doc.sources.add(name);
        let outer = std::mem::replace(&mut self.source, source);
        let arena = Arena::for_text(text.len());
        match rosie_yaml::read(text, &arena, &self.limits) {
            Ok(read) => {
                for p in read.problems {
                    let loc = self.doc.sources.at(source, p.line, p.column);
                    self.diags.push(Diagnostic::new(loc, p.message));
                }
                self.file_body(&read.root, dir, top);
            }
            Err(e) => self.diags.push(Diagnostic::new(
                self.doc.sources.at(source, e.line, e.column),
                e.message,
            )),
        }
        self.source = outer;
    }

    fn file_body(&mut self, root: &Yaml<'_>, dir: &Path, top: bool) {
        let Some(map) = root.as_map() else {
            let d = self
                .error(root, "a tree file is a mapping")
                .expected("`trees:` (and optionally `include:` and `main:`)");
            self.diags.push(d);
            return;
        };
        for (key, value) in map {
            let key_loc = self.loc(key);
            match self.key_text(key) {
                "include" => self.includes(value, dir),
                "main" => match value.as_str() {
                    Some(s) if top => self.doc.main = Some((s.to_string(), self.loc(value))),
                    Some(_) => {}
                    None => {
                        let d = self.error(value, "`main` must be a tree name");
                        self.diags.push(d);
                    }
                },
                "trees" => self.trees(value),
                other => self.diags.push(
                    Diagnostic::new(key_loc, format!("unknown top-level key `{other}`"))
                        .expected("one of `include`, `main`, `trees`")
                        .suggest(did_you_mean(other, FILE_KEYS)),
                ),
            }
        }
    }

    fn includes(&mut self, value: &Yaml<'_>, dir: &Path) {
        let items: Vec<&Yaml<'_>> = match &value.kind {
            Kind::Seq(s) => s.iter().collect(),
            Kind::Scalar { .. } => vec![value],
            Kind::Map(_) => {
                let d = self.error(value, "`include` must be a file name or a list of them");
                self.diags.push(d);
                return;
            }
        };
        for item in items {
            match item.as_str() {
                Some(s) => {
                    let loc = self.loc(item);
                    self.file(&dir.join(s), Some(loc));
                }
                None => {
                    let d = self.error(item, "an include is a file name");
                    self.diags.push(d);
                }
            }
        }
    }

    fn trees(&mut self, value: &Yaml<'_>) {
        let Some(map) = value.as_map() else {
            let d = self
                .error(value, "`trees` must map tree names to trees")
                .expected("`trees: { name: { root: ... } }`");
            self.diags.push(d);
            return;
        };
        for (name_node, body) in map {
            let location = self.loc(name_node);
            let name = self.key_text(name_node);
            if let Some(prev) = self.doc.tree(name) {
                let d = Diagnostic::new(
                    location,
                    format!(
                        "tree `{name}` is defined twice (first at {})",
                        prev.location
                    ),
                );
                self.diags.push(d);
                continue;
            }
            let tree = self.tree(name, location, body);
            self.doc.push_tree(tree);
        }
    }

    fn tree(&mut self, name: &str, location: Location, body: &Yaml<'_>) -> TreeDef {
        let mut tree = TreeDef {
            name: name.to_string(),
            location,
            description: None,
            blackboard: Vec::new(),
            root: None,
        };
        let Some(map) = body.as_map() else {
            let d = self
                .error(body, format!("tree `{name}` must be a mapping"))
                .expected("`root:` (and optionally `description:`, `blackboard:`)");
            self.diags.push(d);
            return tree;
        };
        for (key, value) in map {
            match self.key_text(key) {
                "description" => {
                    tree.description = value.as_str().map(str::to_string);
                }
                "blackboard" => match value.as_map() {
                    Some(m) => {
                        for (k, v) in m {
                            let loc = self.loc(v);
                            let k = self.key_text(k).to_string();
                            tree.blackboard.push((k, loc, YamlValue::from_yaml(v)));
                        }
                    }
                    None => {
                        let d = self
                            .error(value, "`blackboard` must map keys to values")
                            .expected("`blackboard: { key: value }`");
                        self.diags.push(d);
                    }
                },
                "root" => tree.root = self.node(value),
                other => {
                    let loc = self.loc(key);
                    self.diags.push(
                        Diagnostic::new(loc, format!("unknown key `{other}` in tree `{name}`"))
                            .expected("one of `root`, `description`, `blackboard`")
                            .suggest(did_you_mean(other, TREE_KEYS)),
                    );
                }
            }
        }
        if tree.root.is_none() && body.get("root").is_none() {
            self.diags.push(
                Diagnostic::new(location, format!("tree `{name}` has no `root`"))
                    .expected("`root:` with the tree's top node"),
            );
        }
        tree
    }

    fn node(&mut self, value: &Yaml<'_>) -> Option<NodeDef> {
        match &value.kind {
            Kind::Scalar { text, .. } if !value.is_null() => Some(NodeDef {
                kind: self.intern(text),
                location: self.loc(value),
                name: None,
                attrs: Vec::new(),
                children: Vec::new(),
                index: 0,
                incomplete: false,
            }),
            Kind::Map(m) if m.len() == 1 => {
                let (kind, body) = &m[0];
                let mut def = NodeDef {
                    kind: {
                        let text = self.key_text(kind);
                        self.intern(text)
                    },
                    location: self.loc(kind),
                    name: None,
                    attrs: Vec::new(),
                    children: Vec::new(),
                    index: 0,
                    incomplete: false,
                };
                self.body(&mut def, body);
                Some(def)
            }
            Kind::Map(m) if !m.is_empty() => {
                let keys: Vec<&str> = m
                    .iter()
                    .map(|(k, _)| k.as_str().unwrap_or_default())
                    .collect();
                let d = self
                    .error(
                        value,
                        format!(
                            "a node is a mapping with one key, its kind; this one has {} ({})",
                            keys.len(),
                            keys.iter()
                                .map(|k| format!("`{k}`"))
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    )
                    .expected("`Kind: { port: value, ... }`")
                    .suggest(Some(format!(
                        "indent the ports under `{}:`, or start each child with `- `",
                        keys[0]
                    )));
                self.diags.push(d);
                None
            }
            _ => {
                let d = self
                    .error(value, "expected a node")
                    .expected("a node kind, or `Kind: { ports }`, or `Kind: [children]`");
                self.diags.push(d);
                None
            }
        }
    }

    fn children(&mut self, value: &Yaml<'_>) -> Vec<NodeDef> {
        match &value.kind {
            Kind::Seq(seq) => {
                let before = self.diags.len();
                let mut out = Vec::with_capacity(seq.len());
                out.extend(seq.iter().enumerate().filter_map(|(i, c)| {
                    let mut def = self.node(c)?;
                    def.index = i;
                    Some(def)
                }));
                if out.len() < seq.len() || self.diags.len() > before {
                    self.incomplete = true;
                }
                out
            }
            _ => {
                let d = self
                    .error(value, "children must be a list of nodes")
                    .expected("`- Kind: ...` items");
                self.diags.push(d);
                Vec::new()
            }
        }
    }

    fn body(&mut self, def: &mut NodeDef, body: &Yaml<'_>) {
        match &body.kind {
            _ if body.is_null() => {}
            Kind::Seq(_) => {
                def.children = self.children(body);
                def.incomplete = std::mem::take(&mut self.incomplete);
            }
            Kind::Map(m) => {
                def.attrs.reserve_exact(m.len());
                for (key, value) in m.iter() {
                    let key_location = self.loc(key);
                    match self.key_text(key) {
                        "name" => match value.as_str() {
                            Some(s) => def.name = Some(s.to_string()),
                            None => {
                                let d = self.error(value, "`name` must be text");
                                self.diags.push(d);
                            }
                        },
                        "children" => {
                            let children = self.children(value);
                            if def.children.is_empty() {
                                def.children = children;
                            } else {
                                def.children.extend(children);
                            }
                            def.incomplete |= std::mem::take(&mut self.incomplete);
                        }
                        "child" => match self.node(value) {
                            Some(c) => def.children.push(c),
                            None => def.incomplete = true,
                        },
                        k => def.attrs.push(Attr {
                            key: self.intern(k),
                            key_location,
                            value: attr_value(value),
                            value_location: self.loc(value),
                        }),
                    }
                }
            }
            _ => {
                let d = self
                    .error(
                        body,
                        format!(
                            "`{}` is followed by a value that is not a node body",
                            def.kind
                        ),
                    )
                    .expected("a mapping of ports, or a list of children");
                self.diags.push(d);
            }
        }
    }
}

/// `"{key}"`, or the flow mapping `{key}` (a one-key map without value), is a reference.
fn attr_value(node: &Yaml<'_>) -> AttrValue {
    match &node.kind {
        Kind::Scalar { text, .. } => {
            let t = text.trim();
            if let Some(inner) = t.strip_prefix('{').and_then(|r| r.strip_suffix('}'))
                && is_key(inner)
            {
                return AttrValue::Ref(inner.to_string());
            }
        }
        Kind::Map(m) if m.len() == 1 => {
            let (k, v) = &m[0];
            let key = k.as_str().unwrap_or_default();
            if v.is_null() && v.as_str() == Some("") && is_key(key) {
                return AttrValue::Ref(key.to_string());
            }
        }
        _ => {}
    }
    AttrValue::Literal(YamlValue::from_yaml(node))
}

fn is_key(s: &str) -> bool {
    let mut chars = s.chars();
    chars
        .next()
        .is_some_and(|c| c.is_alphabetic() || c == '_' || c == '@')
        && chars.all(|c| c.is_alphanumeric() || c == '_' || c == '.')
}
