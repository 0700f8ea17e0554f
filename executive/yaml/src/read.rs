//! From the parser's events to positioned nodes, in a loop with an explicit stack.
//!
//! `saphyr-parser` emits one event per scalar, alias, collection start and end, each with its
//! span. Each open collection is a [`Frame`]; its items wait in one shared buffer (the innermost
//! collection's items last) and move into the arena when it ends, so reading costs a few
//! allocations per file. Anchored nodes are remembered by the parser's anchor id; an alias is a
//! copy of the node (nodes are plain references into the arena, so a copy is free), and its
//! expanded size counts against [`Limits::max_alias_nodes`].
//!
//! Fatal problems (syntax, limits, a second document) end the read with an [`Error`]; the rest
//! (duplicate keys, unsupported tags, bad merges) are [`Error`]s collected while reading on, so
//! a user sees every one of them at once.

use crate::error::Error;
use crate::limits::Limits;
use crate::node::{Arena, Kind, Yaml};
use crate::schema::{Resolved, resolve};
use rustc_hash::{FxHashMap, FxHashSet};
use saphyr_parser::{Event, Parser, ScalarStyle, Span, Tag};
use std::borrow::Cow;

/// A read document.
#[derive(Debug)]
pub struct Read<'s> {
    /// The document's top node (a null scalar for an empty text).
    pub root: Yaml<'s>,
    /// Problems that did not stop the read, in text order.
    pub problems: Vec<Error>,
}

/// Reads one YAML document into `arena`.
pub fn read<'s>(src: &'s str, arena: &'s Arena, limits: &Limits) -> Result<Read<'s>, Error> {
    let mut b = Builder {
        arena: &arena.0,
        limits,
        frames: Vec::new(),
        items: Vec::new(),
        entries: Vec::new(),
        anchors: FxHashMap::default(),
        aliased: 0,
        problems: Vec::new(),
        root: None,
        documents: 0,
    };
    let mut parser = Parser::new_from_str(src);
    while let Some(event) = parser.next_event() {
        let (event, span) = event.map_err(|e| Error {
            line: to_u32(e.marker().line()),
            column: to_u32(e.marker().col() + 1),
            message: match e.info() {
                // The parser counts flow levels in a byte.
                "recursion limit exceeded" => "flow collections (`[`, `{`) nest deeper than 255 \
                                               levels (the parser's limit on nesting)"
                    .into(),
                info if info.starts_with("while parsing a flow") => match b.frames.last() {
                    Some(f) => format!(
                        "YAML syntax error: {info}; the collection opened at line {}, column {} \
                         is not closed",
                        f.line, f.column
                    ),
                    None => format!("YAML syntax error: {info}"),
                },
                info => format!("YAML syntax error: {info}"),
            },
        })?;
        if b.event(event, span)? {
            break;
        }
    }
    let root = b.root.unwrap_or(Yaml {
        kind: Kind::Scalar {
            text: "",
            plain: true,
        },
        line: 1,
        column: 1,
    });
    Ok(Read {
        root,
        problems: b.problems,
    })
}

fn to_u32(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

/// What a node costs where an alias copies it: its size (each node 1, a scalar one more per
/// 64 bytes of text, since copies of long text cost memory too) and its nesting height.
#[derive(Clone, Copy, Debug)]
struct Size {
    weight: u64,
    height: u32,
}

impl Size {
    fn scalar(text: &str) -> Size {
        Size {
            weight: 1 + text.len() as u64 / 64,
            height: 0,
        }
    }
}

impl Frame<'_> {
    fn size(&self) -> Size {
        Size {
            weight: self.weight,
            height: self.height.saturating_add(1),
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum FrameKind {
    Seq,
    Map,
}

/// An open collection.
struct Frame<'s> {
    kind: FrameKind,
    /// Where its items start in the shared buffer (`items` or `entries`).
    start: usize,
    line: u32,
    column: u32,
    anchor: usize,
    /// Its size so far, aliases expanded (itself included).
    weight: u64,
    /// Deepest nesting below it so far (0: only scalars in it).
    height: u32,
    /// A mapping's key waiting for its value.
    key: Option<Yaml<'s>>,
    /// A mapping with a `<<` key.
    merges: bool,
}

struct Builder<'s, 'l> {
    arena: &'s bumpalo::Bump,
    limits: &'l Limits,
    frames: Vec<Frame<'s>>,
    items: Vec<Yaml<'s>>,
    entries: Vec<(Yaml<'s>, Yaml<'s>)>,
    anchors: FxHashMap<usize, (Yaml<'s>, Size)>,
    aliased: u64,
    problems: Vec<Error>,
    root: Option<Yaml<'s>>,
    documents: u32,
}

fn position(span: &Span) -> (u32, u32) {
    (to_u32(span.start.line()), to_u32(span.start.col() + 1))
}

impl<'s> Builder<'s, '_> {
    fn fatal(&self, span: &Span, message: String) -> Error {
        let (line, column) = position(span);
        Error {
            line,
            column,
            message,
        }
    }

    fn problem(&mut self, line: u32, column: u32, message: String) {
        self.problems.push(Error {
            line,
            column,
            message,
        });
    }

    /// Handles one event; `true` at the end of the stream.
    fn event(&mut self, event: Event<'_>, span: Span) -> Result<bool, Error> {
        match event {
            Event::StreamEnd => return Ok(true),
            Event::Nothing | Event::StreamStart | Event::DocumentEnd => {}
            Event::DocumentStart(_) => {
                self.documents += 1;
                if self.documents > 1 {
                    return Err(self.fatal(
                        &span,
                        "a second YAML document starts here; a file holds one document (remove \
                         the `---` or split the file)"
                            .into(),
                    ));
                }
            }
            Event::Scalar(text, style, anchor, tag) => {
                let (line, column) = position(&span);
                let plain = self.scalar_tag(style, tag.as_deref(), &text, line, column);
                let text: &'s str = self.arena.alloc_str(&text);
                let node = Yaml {
                    kind: Kind::Scalar { text, plain },
                    line,
                    column,
                };
                self.complete(node, Size::scalar(text), anchor);
            }
            Event::Alias(id) => {
                let Some(&(node, size)) = self.anchors.get(&id) else {
                    return Err(self.fatal(
                        &span,
                        "this alias refers to a node that contains it (a recursive alias)".into(),
                    ));
                };
                // The anchored node nests as deep here as where it was written, on top of the
                // collections open here.
                if self.frames.len() + size.height as usize > self.limits.max_depth {
                    return Err(self.fatal(
                        &span,
                        format!(
                            "this alias nests the YAML deeper than {} levels (the limit on nesting)",
                            self.limits.max_depth
                        ),
                    ));
                }
                self.aliased = self.aliased.saturating_add(size.weight);
                if self.aliased > self.limits.max_alias_nodes {
                    return Err(self.fatal(
                        &span,
                        format!(
                            "aliases expand to more than {} nodes (the limit on alias expansion)",
                            self.limits.max_alias_nodes
                        ),
                    ));
                }
                self.complete(node, size, 0);
            }
            Event::SequenceStart(anchor, tag) => self.open(FrameKind::Seq, &span, anchor, tag)?,
            Event::MappingStart(anchor, tag) => self.open(FrameKind::Map, &span, anchor, tag)?,
            Event::SequenceEnd => {
                let frame = self.frames.pop().expect("the parser balances collections");
                let items = self.arena.alloc_slice_copy(&self.items[frame.start..]);
                self.items.truncate(frame.start);
                let node = Yaml {
                    kind: Kind::Seq(items),
                    line: frame.line,
                    column: frame.column,
                };
                self.complete(node, frame.size(), frame.anchor);
            }
            Event::MappingEnd => {
                let frame = self.frames.pop().expect("the parser balances collections");
                let entries = self.finish_map(&frame);
                let node = Yaml {
                    kind: Kind::Map(entries),
                    line: frame.line,
                    column: frame.column,
                };
                self.complete(node, frame.size(), frame.anchor);
            }
        }
        Ok(false)
    }

    fn open(
        &mut self,
        kind: FrameKind,
        span: &Span,
        anchor: usize,
        tag: Option<Cow<'_, Tag>>,
    ) -> Result<(), Error> {
        if self.frames.len() >= self.limits.max_depth {
            return Err(self.fatal(
                span,
                format!(
                    "the YAML nests deeper than {} levels (the limit on nesting)",
                    self.limits.max_depth
                ),
            ));
        }
        let (line, column) = position(span);
        if let Some(tag) = tag.as_deref() {
            let wanted = if kind == FrameKind::Seq { "seq" } else { "map" };
            if !(tag.is_yaml_core_schema() && tag.suffix == wanted) {
                self.problem(
                    line,
                    column,
                    format!("tag `{tag}` is not supported here (only `!!{wanted}`)"),
                );
            }
        }
        let start = match kind {
            FrameKind::Seq => self.items.len(),
            FrameKind::Map => self.entries.len(),
        };
        self.frames.push(Frame {
            kind,
            start,
            line,
            column,
            anchor,
            weight: 1,
            height: 0,
            key: None,
            merges: false,
        });
        Ok(())
    }

    /// Whether a scalar is resolved by the core schema (`plain`), after its tag.
    fn scalar_tag(
        &mut self,
        style: ScalarStyle,
        tag: Option<&Tag>,
        text: &str,
        line: u32,
        column: u32,
    ) -> bool {
        let plain = style == ScalarStyle::Plain;
        let Some(tag) = tag else {
            return plain;
        };
        // `! text`: the non-specific tag, a string.
        if (tag.handle == "!" && tag.suffix.is_empty())
            || (tag.handle.is_empty() && tag.suffix == "!")
        {
            return false;
        }
        if !tag.is_yaml_core_schema() {
            self.problem(
                line,
                column,
                format!("tag `{tag}` is not supported (only the core schema's `!!str`, `!!int`, `!!float`, `!!bool`, `!!null`)"),
            );
            return plain;
        }
        let fits = match (tag.suffix.as_str(), resolve(text)) {
            ("str", _) => return false,
            ("int", Resolved::Int(_))
            | ("float", Resolved::Float(_) | Resolved::Int(_))
            | ("bool", Resolved::Bool(_))
            | ("null", Resolved::Null) => true,
            ("int" | "float" | "bool" | "null", _) => false,
            _ => {
                self.problem(
                    line,
                    column,
                    format!("tag `{tag}` is not supported on a scalar (only `!!str`, `!!int`, `!!float`, `!!bool`, `!!null`)"),
                );
                return plain;
            }
        };
        if !fits {
            self.problem(
                line,
                column,
                format!("`{text}` is not a valid `!!{}`", tag.suffix),
            );
        }
        true
    }

    /// A node is complete: it joins its parent (or becomes the document).
    fn complete(&mut self, node: Yaml<'s>, size: Size, anchor: usize) {
        if anchor != 0 {
            self.anchors.insert(anchor, (node, size));
        }
        let Some(frame) = self.frames.last_mut() else {
            self.root = Some(node);
            return;
        };
        frame.weight = frame.weight.saturating_add(size.weight);
        frame.height = frame.height.max(size.height);
        match frame.kind {
            FrameKind::Seq => self.items.push(node),
            FrameKind::Map => match frame.key.take() {
                None => {
                    if matches!(
                        node.kind,
                        Kind::Scalar {
                            text: "<<",
                            plain: true
                        }
                    ) {
                        frame.merges = true;
                    }
                    frame.key = Some(node);
                }
                Some(key) => self.entries.push((key, node)),
            },
        }
    }

    /// Moves a mapping's entries into the arena: merge keys applied, duplicates reported (the
    /// first of each key is kept).
    fn finish_map(&mut self, frame: &Frame<'s>) -> &'s [(Yaml<'s>, Yaml<'s>)] {
        let own = &self.entries[frame.start..];
        let merges = frame.merges;
        let dropped = duplicates(own, merges);
        for &(i, first) in &dropped {
            let (k, f) = (own[i].0, own[first].0);
            self.problems.push(Error {
                line: k.line,
                column: k.column,
                message: format!(
                    "duplicate key `{}` (first at line {}, column {}); the first is kept",
                    k.as_str().unwrap_or_default(),
                    f.line,
                    f.column
                ),
            });
        }
        let out: &'s [(Yaml<'s>, Yaml<'s>)] = if !frame.merges && dropped.is_empty() {
            self.arena.alloc_slice_copy(own)
        } else {
            let mut keep = vec![true; own.len()];
            for &(i, _) in &dropped {
                keep[i] = false;
            }
            let mut taken: FxHashSet<&'s str> = own
                .iter()
                .filter(|(k, _)| !is_merge_key(k, merges))
                .filter_map(|(k, _)| k.as_str())
                .collect();
            let mut merged: Vec<(Yaml<'s>, Yaml<'s>)> = Vec::with_capacity(own.len());
            let mut problems = Vec::new();
            for (i, &(k, v)) in own.iter().enumerate() {
                if !keep[i] {
                    continue;
                }
                if !is_merge_key(&k, merges) {
                    merged.push((k, v));
                    continue;
                }
                let sources: &[Yaml<'s>] = match &v.kind {
                    Kind::Seq(items) => items,
                    _ => std::slice::from_ref(&v),
                };
                for source in sources {
                    let Some(entries) = source.as_map() else {
                        problems.push(Error {
                            line: source.line,
                            column: source.column,
                            message: "`<<` merges a mapping or a list of mappings".into(),
                        });
                        continue;
                    };
                    for &(mk, mv) in entries {
                        if let Some(text) = mk.as_str()
                            && taken.insert(text)
                        {
                            merged.push((mk, mv));
                        }
                    }
                }
            }
            self.problems.extend(problems);
            self.arena.alloc_slice_copy(&merged)
        };
        self.entries.truncate(frame.start);
        out
    }
}

fn is_merge_key(k: &Yaml<'_>, merges: bool) -> bool {
    merges
        && matches!(
            k.kind,
            Kind::Scalar {
                text: "<<",
                plain: true
            }
        )
}

/// The entries whose scalar key an earlier entry already has, each with that first entry's index.
/// Small mappings (nearly all) are compared pairwise, without allocating.
fn duplicates(entries: &[(Yaml<'_>, Yaml<'_>)], merges: bool) -> Vec<(usize, usize)> {
    let key = |i: usize| {
        let k = &entries[i].0;
        if is_merge_key(k, merges) {
            None
        } else {
            k.as_str()
        }
    };
    let mut out = Vec::new();
    if entries.len() <= 16 {
        for i in 1..entries.len() {
            let Some(text) = key(i) else { continue };
            if let Some(first) = (0..i).find(|&j| key(j) == Some(text)) {
                out.push((i, first));
            }
        }
        return out;
    }
    let mut firsts: FxHashMap<&str, usize> = FxHashMap::default();
    for i in 0..entries.len() {
        let Some(text) = key(i) else { continue };
        match firsts.get(text) {
            Some(&first) => out.push((i, first)),
            None => {
                firsts.insert(text, i);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mission_file_fits_the_arena_sized_for_its_text() {
        // `Arena::for_text` promises one chunk for a mission-like tree file: reading one adds
        // no second chunk.
        for text in [
            include_str!("../../../trees/demo.yaml"),
            include_str!("../../../trees/demo.doubles.yaml"),
        ] {
            let arena = Arena::for_text(text.len());
            let sized = arena.allocated_bytes();
            let r = read(text, &arena, &Limits::default()).unwrap();
            assert!(r.problems.is_empty(), "{:?}", r.problems);
            assert_eq!(arena.allocated_bytes(), sized, "the arena grew");
        }
    }

    fn ok(text: &str) -> String {
        let arena = Arena::new();
        let r = read(text, &arena, &Limits::default()).unwrap();
        assert!(r.problems.is_empty(), "{:?}", r.problems);
        show(&r.root)
    }

    fn show(y: &Yaml<'_>) -> String {
        match y.kind {
            Kind::Scalar { text, plain: true } => text.to_string(),
            Kind::Scalar { text, plain: false } => format!("{text:?}"),
            Kind::Seq(s) => format!("[{}]", s.iter().map(show).collect::<Vec<_>>().join(", ")),
            Kind::Map(m) => format!(
                "{{{}}}",
                m.iter()
                    .map(|(k, v)| format!("{}: {}", show(k), show(v)))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        }
    }

    fn err(text: &str) -> Error {
        let arena = Arena::new();
        read(text, &arena, &Limits::default()).unwrap_err()
    }

    fn problems(text: &str) -> Vec<String> {
        let arena = Arena::new();
        let r = read(text, &arena, &Limits::default()).unwrap();
        r.problems
            .iter()
            .map(|p| format!("{}:{}: {}", p.line, p.column, p.message))
            .collect()
    }

    #[test]
    fn positions_are_one_based_in_characters() {
        let arena = Arena::new();
        let r = read("a:\n  - é: x\n    b: y\n", &arena, &Limits::default()).unwrap();
        let seq = r.root.get("a").unwrap().as_seq().unwrap();
        let (k, v) = seq[0].as_map().unwrap()[1];
        assert_eq!((k.line, k.column), (3, 5));
        let (k0, v0) = seq[0].as_map().unwrap()[0];
        assert_eq!((k0.line, k0.column, v0.column), (2, 5, 8));
        assert_eq!(v.as_str(), Some("y"));
    }

    #[test]
    fn block_scalars_follow_the_spec() {
        assert_eq!(ok("a: |+\n  x\n\n\nb: 1\n"), "{a: \"x\\n\\n\\n\", b: 1}");
        assert_eq!(
            ok("a: >\n  one\n  two\n\n  three\n"),
            "{a: \"one two\\nthree\\n\"}"
        );
        assert_eq!(ok("a: |2\n    x\n"), "{a: \"  x\\n\"}");
        assert_eq!(ok("a: \"one\n  two\"\n"), "{a: \"one two\"}");
        assert_eq!(
            ok("a: 'x'\r\nb: \"y\r\n  z\"\r\n"),
            "{a: \"x\", b: \"y z\"}"
        );
        assert_eq!(ok("a: 1\rb: 2\r"), "{a: 1, b: 2}");
        assert_eq!(
            ok("a: |\r  x\r# note\rb: 2 # two\rc: 3\r"),
            "{a: \"x\\n\", b: 2, c: 3}"
        );
    }

    #[test]
    fn flow_mappings_need_a_space_after_the_colon() {
        assert_eq!(ok("{a:1}"), "{a:1: ~}".replace(" ~", " "));
    }

    #[test]
    fn aliases_and_merge_keys() {
        assert_eq!(ok("a: &x [1, 2]\nb: *x\n"), "{a: [1, 2], b: [1, 2]}");
        assert_eq!(
            ok("base: &b {msec: 5, name: w}\nnode: {<<: *b, name: v}\n"),
            "{base: {msec: 5, name: w}, node: {msec: 5, name: v}}"
        );
        assert_eq!(
            ok("a: &a {x: 1}\nb: &b {x: 2, y: 2}\nc: {<<: [*a, *b]}\n"),
            "{a: {x: 1}, b: {x: 2, y: 2}, c: {x: 1, y: 2}}"
        );
        assert_eq!(ok("? a\n: 1\n"), "{a: 1}");
        assert_eq!(ok("a: 1\n...\n"), "{a: 1}");
        assert_eq!(ok("--- \na: 1\n"), "{a: 1}");
    }

    #[test]
    fn every_duplicate_key_is_reported() {
        let p = problems("a: 1\nb: 2\na: 3\nb: 4\na: 5\n");
        assert_eq!(p.len(), 3, "{p:?}");
        assert!(p[0].starts_with("3:1: duplicate key `a` (first at line 1, column 1)"));
        assert!(p[1].starts_with("4:1: duplicate key `b`"));
        assert!(p[2].starts_with("5:1: duplicate key `a`"));
    }

    #[test]
    fn fatal_problems_name_themselves() {
        assert!(
            err("a: 1\n---\nb: 2\n")
                .message
                .contains("second YAML document")
        );
        let flow = "[".repeat(200_000);
        assert!(err(&flow).message.contains("limit on nesting"));
        let block = "- ".repeat(200_000);
        assert!(err(&block).message.contains("limit on nesting"));
        let mut bomb = String::from("a: &a [x, x, x, x, x, x, x, x, x, x]\n");
        for i in 0..9 {
            let p = if i == 0 {
                "a".to_string()
            } else {
                format!("l{i}")
            };
            bomb.push_str(&format!(
                "l{}: &l{} [*{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}]\n",
                i + 1,
                i + 1
            ));
        }
        assert!(err(&bomb).message.contains("limit on alias expansion"));
        // Aliases of deep nodes inside deep nodes: the copies nest past the limit.
        let mut chain = String::from("l0: &l0 x\n");
        for i in 1..30 {
            chain.push_str(&format!(
                "l{i}: &l{i} {}*l{}{}\n",
                "[".repeat(100),
                i - 1,
                "]".repeat(100)
            ));
        }
        assert!(
            err(&chain)
                .message
                .contains("this alias nests the YAML deeper than")
        );
        // A long scalar copied many times weighs its length.
        let long = format!(
            "a: &a {}\nb: [{}]\n",
            "x".repeat(1 << 20),
            vec!["*a"; 5000].join(", ")
        );
        assert!(err(&long).message.contains("limit on alias expansion"));
        let e = err("a: [1, 2\nb: 3\n");
        assert!(e.message.starts_with("YAML syntax error"), "{e:?}");
        assert!(
            err("a: *nothing\n")
                .message
                .starts_with("YAML syntax error")
        );
    }

    #[test]
    fn tags_of_the_core_schema() {
        assert_eq!(
            ok("a: !!str 1\nb: !!int \"3\"\nc: ! x\n"),
            "{a: \"1\", b: 3, c: \"x\"}"
        );
        let p = problems("a: !custom 1\nb: !!int x\n");
        assert_eq!(p.len(), 2, "{p:?}");
        assert!(p[0].contains("tag `!custom` is not supported"));
        assert!(p[1].contains("`x` is not a valid `!!int`"));
    }

    #[test]
    fn an_empty_text_is_a_null_document() {
        assert_eq!(ok(""), "");
        assert_eq!(ok("# only a comment\n"), "");
    }
}
