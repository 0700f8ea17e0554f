//! A reader for the YAML that tree files use, with the line and column of every node.
//!
//! Tree files are YAML, and a general YAML library (yaml-rust2 through marked-yaml) spent over a
//! millisecond on a 1000-node tree, more than the whole load budget, allocating a hash map per
//! mapping. This reader covers the YAML a tree file needs: block mappings and sequences (with
//! compact `- key: value` items and sequences at their key's indentation), flow `{...}` and
//! `[...]` over several lines (one-pair mappings as list items too: `[ Sleep: { msec: 5 } ]`),
//! plain, single- and double-quoted scalars, `|` and `>` block scalars, comments and a leading
//! `---`. It says clearly what it does not support (anchors, aliases, tags, multi-line plain
//! scalars) instead of misreading them. Every error has a line and column.
//!
//! The nodes live in an [`Arena`] the caller provides: plain scalars borrow the text, and every
//! list, mapping and unescaped string is one bump allocation, so reading a file costs a few
//! allocations instead of one per list, and dropping the nodes costs nothing.

/// Where [`read`] puts the nodes; they live as long as it does.
#[derive(Default)]
pub struct Arena(bumpalo::Bump);

impl Arena {
    /// An empty arena.
    pub fn new() -> Arena {
        Arena::default()
    }

    /// An arena sized for the nodes of a `text_len`-byte file, so that reading it rarely needs
    /// a second chunk: a mission-like tree file takes under 3 bytes of nodes per byte of text
    /// (a test checks that one fits).
    pub fn for_text(text_len: usize) -> Arena {
        Arena(bumpalo::Bump::with_capacity(text_len * 3 + 1024))
    }
}

/// A YAML node and where it starts (1-based line and column, in characters).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Yaml<'s> {
    /// What it is.
    pub kind: Kind<'s>,
    /// 1-based line.
    pub line: u32,
    /// 1-based column.
    pub column: u32,
}

/// The three kinds of YAML node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind<'s> {
    /// A scalar; `plain` when unquoted (so `1.5` is a number and `"1.5"` text).
    Scalar {
        /// The text, unescaped.
        text: &'s str,
        /// Unquoted?
        plain: bool,
    },
    /// A sequence.
    Seq(&'s [Yaml<'s>]),
    /// A mapping with scalar keys, in order.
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

    /// A plain empty scalar, `~` or `null`.
    pub fn is_null(&self) -> bool {
        matches!(self.kind, Kind::Scalar { text, plain: true } if matches!(text, "" | "~" | "null" | "Null" | "NULL"))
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

/// A syntax error.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReadError {
    /// 1-based line.
    pub line: u32,
    /// 1-based column.
    pub column: u32,
    /// What is wrong.
    pub message: String,
}

/// Reads one YAML document into `arena`.
pub fn read<'s>(src: &'s str, arena: &'s Arena) -> Result<Yaml<'s>, ReadError> {
    let mut r = Reader {
        src,
        pos: 0,
        line: 1,
        line_start: 0,
        ascii: src.is_ascii(),
        arena: &arena.0,
        items: Vec::new(),
        entries: Vec::new(),
    };
    r.skip_bom_and_directives()?;
    r.skip_blank_lines();
    let node = if r.at_end() {
        r.null_here()
    } else {
        let indent = r.indent();
        r.block_node_at(indent, 0)?
    };
    r.skip_blank_lines();
    if r.rest().starts_with("...") {
        r.pos += 3;
        r.skip_blank_lines();
    }
    if !r.at_end() {
        return Err(r.error("unexpected content after the document (check the indentation)"));
    }
    Ok(node)
}

struct Reader<'s> {
    src: &'s str,
    pos: usize,
    line: u32,
    line_start: usize,
    /// The whole text is ASCII: columns are byte offsets.
    ascii: bool,
    arena: &'s bumpalo::Bump,
    /// The items of the lists being read, innermost last; each list moves its own into the
    /// arena when it ends.
    items: Vec<Yaml<'s>>,
    /// The same for mappings.
    entries: Vec<(Yaml<'s>, Yaml<'s>)>,
}

const UNCLOSED_QUOTE: &str = "a quoted value is not closed";

fn not_closed(close: u8, line: u32, column: u32) -> ReadError {
    let open = if close == b']' { '[' } else { '{' };
    ReadError {
        line,
        column,
        message: format!("`{open}` is not closed"),
    }
}

fn scalar(text: &str, plain: bool, line: u32, column: u32) -> Yaml<'_> {
    Yaml {
        kind: Kind::Scalar { text, plain },
        line,
        column,
    }
}

impl<'s> Reader<'s> {
    fn rest(&self) -> &'s str {
        &self.src[self.pos..]
    }

    fn at_end(&self) -> bool {
        self.pos >= self.src.len()
    }

    fn peek(&self) -> Option<u8> {
        self.src.as_bytes().get(self.pos).copied()
    }

    fn peek_at(&self, offset: usize) -> Option<u8> {
        self.src.as_bytes().get(self.pos + offset).copied()
    }

    fn column(&self) -> u32 {
        let end = self.pos.min(self.src.len());
        let start = self.line_start.min(end);
        let n = if self.ascii {
            end - start
        } else {
            self.src.get(start..end).map_or(0, |p| p.chars().count())
        };
        n as u32 + 1
    }

    fn error(&self, message: &str) -> ReadError {
        ReadError {
            line: self.line,
            column: self.column(),
            message: message.to_string(),
        }
    }

    fn null_here(&self) -> Yaml<'s> {
        scalar("", true, self.line, self.column())
    }

    fn newline(&mut self) {
        // At a '\n', "\r\n" or a lone '\r'.
        if self.peek() == Some(b'\r') {
            self.pos += 1;
            if self.peek() == Some(b'\n') {
                self.pos += 1;
            }
        } else {
            self.pos += 1;
        }
        self.line += 1;
        self.line_start = self.pos;
    }

    fn skip_spaces(&mut self) {
        while self.peek() == Some(b' ') {
            self.pos += 1;
        }
    }

    /// Skips spaces, tabs and a comment up to the end of the line (not the newline itself).
    fn skip_to_eol(&mut self) {
        while matches!(self.peek(), Some(b' ' | b'\t')) {
            self.pos += 1;
        }
        if self.peek() == Some(b'#') {
            while !matches!(self.peek(), None | Some(b'\n')) {
                self.pos += 1;
            }
        }
    }

    fn at_eol(&self) -> bool {
        matches!(self.peek(), None | Some(b'\n') | Some(b'\r'))
    }

    /// Moves to the first character of the next line with content (or stays at content that
    /// follows on the current line).
    fn skip_blank_lines(&mut self) {
        loop {
            if self.pos == self.line_start {
                self.skip_spaces();
            }
            let content = self.pos;
            self.skip_to_eol();
            if self.at_end() {
                return;
            }
            if self.at_eol() {
                self.newline();
                continue;
            }
            self.pos = content;
            return;
        }
    }

    fn skip_bom_and_directives(&mut self) -> Result<(), ReadError> {
        if self.rest().starts_with('\u{feff}') {
            self.pos += 3;
            self.line_start = self.pos;
        }
        self.skip_blank_lines();
        if self.rest().starts_with('%') {
            return Err(self.error("YAML directives (`%...`) are not supported"));
        }
        if self.rest().starts_with("---")
            && matches!(self.peek_at(3), None | Some(b' ' | b'\n' | b'\r'))
        {
            self.pos += 3;
            self.skip_to_eol();
        }
        Ok(())
    }

    /// Indentation of the current line (the cursor is at its first content character).
    fn indent(&self) -> usize {
        self.pos - self.line_start
    }

    /// Moves to the next content (a no-op when already there) and returns its indentation.
    /// Every caller can continue from that position, so nothing is scanned twice.
    fn next_indent(&mut self) -> Option<usize> {
        self.skip_blank_lines();
        (!self.at_end()).then(|| self.indent())
    }

    fn check_unsupported(&self) -> Result<(), ReadError> {
        match self.peek() {
            Some(b'&') => Err(self.error("YAML anchors (`&name`) are not supported")),
            Some(b'*') => Err(self.error("YAML aliases (`*name`) are not supported")),
            Some(b'!') => Err(self.error("YAML tags (`!tag`) are not supported")),
            Some(b'\t') => Err(self.error("tabs are not allowed in indentation")),
            Some(b'@' | b'`') => {
                Err(self.error("`@` and `` ` `` cannot start a plain value; quote it"))
            }
            _ => Ok(()),
        }
    }

    fn is_seq_entry(&self) -> bool {
        self.peek() == Some(b'-') && matches!(self.peek_at(1), None | Some(b' ' | b'\n' | b'\r'))
    }

    /// A node whose first character is at the cursor, in block context, at column `indent`.
    /// `parent` is the indentation a block scalar's lines must exceed.
    fn block_node_at(&mut self, indent: usize, parent: usize) -> Result<Yaml<'s>, ReadError> {
        self.check_unsupported()?;
        if self.is_seq_entry() {
            return self.block_seq(indent);
        }
        if self.line_has_key()? {
            return self.block_map(indent);
        }
        self.inline_value(parent)
    }

    /// After `key:` or `-` with nothing else on the line: the value on the next lines.
    fn block_value_below(
        &mut self,
        parent: usize,
        seq_at_parent: bool,
    ) -> Result<Yaml<'s>, ReadError> {
        let here = self.null_here();
        match self.next_indent() {
            Some(n) if n > parent => self.block_node_at(n, parent),
            Some(n) if n == parent && seq_at_parent && self.is_seq_entry() => self.block_seq(n),
            _ => Ok(here),
        }
    }

    fn block_seq(&mut self, indent: usize) -> Result<Yaml<'s>, ReadError> {
        let (line, column) = (self.line, self.column());
        let first = self.items.len();
        loop {
            // At '-'.
            self.pos += 1;
            self.skip_spaces();
            self.skip_to_eol_if_comment();
            let item = if self.at_eol() {
                self.block_value_below(indent, false)?
            } else {
                let col = self.indent();
                self.block_node_at(col, indent)?
            };
            self.items.push(item);
            match self.next_indent() {
                Some(n) if n == indent => {
                    if !self.is_seq_entry() {
                        // A mapping key at the sequence's indentation: the caller's next key.
                        self.rewind_to_line_start();
                        break;
                    }
                }
                Some(n) if n > indent => {
                    return Err(self.error(
                        "bad indentation: this line is deeper than the list item above it",
                    ));
                }
                _ => break,
            }
        }
        Ok(Yaml {
            kind: Kind::Seq(self.take_items(first)),
            line,
            column,
        })
    }

    /// Moves the items from `first` on into the arena.
    fn take_items(&mut self, first: usize) -> &'s [Yaml<'s>] {
        let items = self.arena.alloc_slice_copy(&self.items[first..]);
        self.items.truncate(first);
        items
    }

    /// Moves the entries from `first` on into the arena.
    fn take_entries(&mut self, first: usize) -> &'s [(Yaml<'s>, Yaml<'s>)] {
        let entries = self.arena.alloc_slice_copy(&self.entries[first..]);
        self.entries.truncate(first);
        entries
    }

    /// A duplicate-key error when the mapping whose entries start at `first` has `key`.
    fn check_duplicate(&self, first: usize, key: &Yaml<'s>) -> Result<(), ReadError> {
        match self.entries[first..]
            .iter()
            .find(|(k, _)| k.as_str() == key.as_str())
        {
            Some((prev, _)) => Err(ReadError {
                line: key.line,
                column: key.column,
                message: format!(
                    "duplicate key `{}` (first at {}:{})",
                    key.as_str().unwrap_or_default(),
                    prev.line,
                    prev.column
                ),
            }),
            None => Ok(()),
        }
    }

    fn skip_to_eol_if_comment(&mut self) {
        if self.peek() == Some(b'#') {
            self.skip_to_eol();
        }
    }

    fn rewind_to_line_start(&mut self) {
        self.pos = self.line_start;
    }

    /// Does the text from the cursor start with a mapping key (`key:` then space or end)?
    fn line_has_key(&self) -> Result<bool, ReadError> {
        let bytes = self.rest().as_bytes();
        let mut i = 0;
        match bytes.first() {
            Some(b'"' | b'\'') => {
                let q = bytes[0];
                i = 1;
                while i < bytes.len() && bytes[i] != b'\n' {
                    if bytes[i] == b'\\' && q == b'"' {
                        i += 2;
                        continue;
                    }
                    if bytes[i] == q {
                        if q == b'\'' && bytes.get(i + 1) == Some(&b'\'') {
                            i += 2;
                            continue;
                        }
                        break;
                    }
                    i += 1;
                }
                i += 1;
                while bytes.get(i) == Some(&b' ') {
                    i += 1;
                }
                return Ok(bytes.get(i) == Some(&b':')
                    && matches!(bytes.get(i + 1), None | Some(b' ' | b'\n' | b'\r')));
            }
            Some(b'{' | b'[' | b'|' | b'>') => return Ok(false),
            _ => {}
        }
        while i < bytes.len() {
            match bytes[i] {
                b'\n' | b'\r' => return Ok(false),
                b'#' if i > 0 && bytes[i - 1] == b' ' => return Ok(false),
                b':' if matches!(bytes.get(i + 1), None | Some(b' ' | b'\n' | b'\r')) => {
                    return Ok(true);
                }
                _ => i += 1,
            }
        }
        Ok(false)
    }

    fn block_map(&mut self, indent: usize) -> Result<Yaml<'s>, ReadError> {
        let (line, column) = (self.line, self.column());
        let first = self.entries.len();
        loop {
            self.check_unsupported()?;
            let key = self.key()?;
            self.check_duplicate(first, &key)?;
            if self.peek() != Some(b':') {
                return Err(self.error("expected `:` after the key"));
            }
            self.pos += 1;
            self.skip_spaces();
            self.skip_to_eol_if_comment();
            let value = if self.at_eol() {
                self.block_value_below(indent, true)?
            } else {
                if self.is_seq_entry() {
                    return Err(self.error(
                        "a list cannot start on its key's line; start it on the next line",
                    ));
                }
                if self.line_has_key()? {
                    return Err(self.error("a mapping cannot start on its key's line; start it on the next line or use `{ ... }`"));
                }
                self.inline_value(indent)?
            };
            self.entries.push((key, value));
            match self.next_indent() {
                Some(n) if n == indent => {
                    if self.is_seq_entry() {
                        self.rewind_to_line_start();
                        break;
                    }
                }
                Some(n) if n > indent => {
                    return Err(self.error("bad indentation: this line is deeper than the key above it (a value that continues on a second line must be quoted)"));
                }
                _ => break,
            }
        }
        Ok(Yaml {
            kind: Kind::Map(self.take_entries(first)),
            line,
            column,
        })
    }

    fn key(&mut self) -> Result<Yaml<'s>, ReadError> {
        let (line, column) = (self.line, self.column());
        match self.peek() {
            Some(b'"') => {
                let text = self.double_quoted()?;
                self.skip_spaces();
                Ok(scalar(text, false, line, column))
            }
            Some(b'\'') => {
                let text = self.single_quoted()?;
                self.skip_spaces();
                Ok(scalar(text, false, line, column))
            }
            _ => {
                let start = self.pos;
                let bytes = self.src.as_bytes();
                while self.pos < bytes.len()
                    && !(bytes[self.pos] == b':'
                        && matches!(bytes.get(self.pos + 1), None | Some(b' ' | b'\n' | b'\r')))
                {
                    self.pos += 1;
                }
                let text = self.src[start..self.pos].trim_end();
                Ok(scalar(text, true, line, column))
            }
        }
    }

    /// A value that starts on the current line: flow collection, quoted, block or plain scalar.
    fn inline_value(&mut self, parent: usize) -> Result<Yaml<'s>, ReadError> {
        self.check_unsupported()?;
        let (line, column) = (self.line, self.column());
        let node = match self.peek() {
            Some(b'{' | b'[') => self.flow_node()?,
            Some(b'"') => scalar(self.double_quoted()?, false, line, column),
            Some(b'\'') => scalar(self.single_quoted()?, false, line, column),
            Some(b'|' | b'>') => return self.block_scalar(parent),
            _ => {
                let start = self.pos;
                let bytes = self.src.as_bytes();
                while self.pos < bytes.len() && !matches!(bytes[self.pos], b'\n' | b'\r') {
                    if bytes[self.pos] == b'#' && bytes[self.pos - 1] == b' ' {
                        break;
                    }
                    if bytes[self.pos] == b':' && matches!(bytes.get(self.pos + 1), Some(b' ')) {
                        return Err(self.error("`: ` inside a plain value; quote the value"));
                    }
                    self.pos += 1;
                }
                let text = self.src[start..self.pos].trim_end();
                scalar(text, true, line, column)
            }
        };
        self.skip_to_eol();
        if !self.at_eol() {
            return Err(self.error("unexpected text after the value"));
        }
        Ok(node)
    }

    fn double_quoted(&mut self) -> Result<&'s str, ReadError> {
        let (line, column) = (self.line, self.column());
        self.pos += 1;
        let start = self.pos;
        let bytes = self.src.as_bytes();
        // Fast path: no escapes and no line breaks.
        let mut i = self.pos;
        while i < bytes.len() && !matches!(bytes[i], b'"' | b'\\' | b'\n') {
            i += 1;
        }
        if bytes.get(i) == Some(&b'"') {
            self.pos = i + 1;
            return Ok(&self.src[start..i]);
        }
        let mut out = String::new();
        loop {
            let c = self.quoted_char(line, column)?;
            match c {
                '"' => {
                    self.pos += 1;
                    return Ok(self.arena.alloc_str(&out));
                }
                '\\' => {
                    self.pos += 1;
                    let e = self
                        .rest()
                        .chars()
                        .next()
                        .ok_or_else(|| self.error("escape at the end of the file"))?;
                    self.pos += e.len_utf8();
                    match e {
                        'n' => out.push('\n'),
                        't' => out.push('\t'),
                        'r' => out.push('\r'),
                        '0' => out.push('\0'),
                        '"' => out.push('"'),
                        '\\' => out.push('\\'),
                        '/' => out.push('/'),
                        ' ' => out.push(' '),
                        'x' | 'u' | 'U' => {
                            let n = match e {
                                'x' => 2,
                                'u' => 4,
                                _ => 8,
                            };
                            let hex = self
                                .rest()
                                .get(..n)
                                .ok_or_else(|| self.error("short escape"))?;
                            let ch = u32::from_str_radix(hex, 16)
                                .ok()
                                .and_then(char::from_u32)
                                .ok_or_else(|| self.error("invalid escape"))?;
                            self.pos += n;
                            out.push(ch);
                        }
                        '\n' => {
                            self.line += 1;
                            self.line_start = self.pos;
                            self.skip_spaces();
                        }
                        _ => return Err(self.error(&format!("unknown escape `\\{e}`"))),
                    }
                }
                '\n' => {
                    self.newline();
                    self.skip_spaces();
                    out.push(' ');
                }
                c => {
                    self.pos += c.len_utf8();
                    out.push(c);
                }
            }
        }
    }

    /// The next character inside a quoted scalar opened at (`line`, `column`); the end of the
    /// text there is an unclosed quote.
    fn quoted_char(&self, line: u32, column: u32) -> Result<char, ReadError> {
        self.rest().chars().next().ok_or_else(|| ReadError {
            line,
            column,
            message: UNCLOSED_QUOTE.into(),
        })
    }

    fn single_quoted(&mut self) -> Result<&'s str, ReadError> {
        let (line, column) = (self.line, self.column());
        self.pos += 1;
        let start = self.pos;
        let mut out: Option<String> = None;
        loop {
            let c = self.quoted_char(line, column)?;
            match c {
                '\'' if self.peek_at(1) == Some(b'\'') => {
                    let s = out.get_or_insert_with(|| self.src[start..self.pos].to_string());
                    s.push('\'');
                    self.pos += 2;
                }
                '\'' => {
                    let end = self.pos;
                    self.pos += 1;
                    return Ok(match out {
                        Some(s) => self.arena.alloc_str(&s),
                        None => &self.src[start..end],
                    });
                }
                '\n' => {
                    let s = out.get_or_insert_with(|| self.src[start..self.pos].to_string());
                    s.push(' ');
                    self.newline();
                    self.skip_spaces();
                }
                c => {
                    if let Some(s) = &mut out {
                        s.push(c);
                    }
                    self.pos += c.len_utf8();
                }
            }
        }
    }

    fn block_scalar(&mut self, parent: usize) -> Result<Yaml<'s>, ReadError> {
        let (line, column) = (self.line, self.column());
        let folded = self.peek() == Some(b'>');
        self.pos += 1;
        let mut chomp = ' ';
        while let Some(c) = self.peek() {
            match c {
                b'-' | b'+' => chomp = c as char,
                b'1'..=b'9' => {}
                _ => break,
            }
            self.pos += 1;
        }
        self.skip_to_eol();
        if !self.at_eol() {
            return Err(self.error("unexpected text after `|` or `>`"));
        }
        let mut lines: Vec<&'s str> = Vec::new();
        let mut block_indent = None;
        while !self.at_end() {
            // At the newline ending the previous line.
            let save = (self.pos, self.line, self.line_start);
            self.newline();
            let line_text_end = self
                .rest()
                .find('\n')
                .map_or(self.src.len(), |i| self.pos + i);
            let text = self.src[self.pos..line_text_end].trim_end_matches('\r');
            let ind = text.len() - text.trim_start_matches(' ').len();
            if text.trim().is_empty() {
                lines.push("");
                self.pos = line_text_end;
                continue;
            }
            let want = *block_indent.get_or_insert(ind);
            if ind <= parent || ind < want {
                (self.pos, self.line, self.line_start) = save;
                break;
            }
            lines.push(&text[want..]);
            self.pos = line_text_end;
        }
        // Trailing empty lines belong to the chomping, not the content; put the cursor back.
        while lines.last() == Some(&"") {
            lines.pop();
        }
        let mut text = if folded {
            lines.join(" ")
        } else {
            lines.join("\n")
        };
        if chomp != '-' && !text.is_empty() {
            text.push('\n');
        }
        Ok(scalar(self.arena.alloc_str(&text), false, line, column))
    }

    fn skip_flow_space(&mut self) {
        loop {
            match self.peek() {
                Some(b' ' | b'\t') => self.pos += 1,
                Some(b'\n' | b'\r') => self.newline(),
                Some(b'#') => self.skip_to_eol(),
                _ => return,
            }
        }
    }

    fn flow_node(&mut self) -> Result<Yaml<'s>, ReadError> {
        self.skip_flow_space();
        self.check_unsupported()?;
        let (line, column) = (self.line, self.column());
        match self.peek() {
            Some(b'[') => {
                self.pos += 1;
                let first = self.items.len();
                while !self.flow_closed(b']', line, column)? {
                    let item = self.flow_node()?;
                    let item = self.flow_pair(item)?;
                    self.items.push(item);
                    self.flow_separator(b']', line, column)?;
                }
                Ok(Yaml {
                    kind: Kind::Seq(self.take_items(first)),
                    line,
                    column,
                })
            }
            Some(b'{') => {
                self.pos += 1;
                let first = self.entries.len();
                while !self.flow_closed(b'}', line, column)? {
                    let key = self.flow_scalar(true)?;
                    if key.as_str().is_none() {
                        return Err(ReadError {
                            line: key.line,
                            column: key.column,
                            message: "mapping keys must be plain text".into(),
                        });
                    }
                    self.check_duplicate(first, &key)?;
                    self.skip_flow_space();
                    let value = if self.peek() == Some(b':') {
                        self.pos += 1;
                        self.skip_flow_space();
                        if matches!(self.peek(), Some(b',' | b'}')) {
                            self.null_here()
                        } else {
                            self.flow_node()?
                        }
                    } else {
                        self.null_here()
                    };
                    self.entries.push((key, value));
                    self.flow_separator(b'}', line, column)?;
                }
                Ok(Yaml {
                    kind: Kind::Map(self.take_entries(first)),
                    line,
                    column,
                })
            }
            _ => self.flow_scalar(false),
        }
    }

    /// After an item of a flow sequence: `key: value` there is a mapping of that one pair
    /// (`[ Sleep: { msec: 5 }, AlwaysSuccess ]`); anything else is the item itself.
    fn flow_pair(&mut self, key: Yaml<'s>) -> Result<Yaml<'s>, ReadError> {
        self.skip_flow_space();
        if self.peek() != Some(b':') {
            return Ok(key);
        }
        if key.as_str().is_none() {
            return Err(self.error("mapping keys must be plain text"));
        }
        self.pos += 1;
        self.skip_flow_space();
        let value = if matches!(self.peek(), Some(b',' | b']')) {
            self.null_here()
        } else {
            self.flow_node()?
        };
        Ok(Yaml {
            kind: Kind::Map(self.arena.alloc_slice_copy(&[(key, value)])),
            line: key.line,
            column: key.column,
        })
    }

    /// Before an item of a flow collection opened at (`line`, `column`): true (and consumed)
    /// at its `close`, an error at the end of the text.
    fn flow_closed(&mut self, close: u8, line: u32, column: u32) -> Result<bool, ReadError> {
        self.skip_flow_space();
        match self.peek() {
            Some(c) if c == close => {
                self.pos += 1;
                Ok(true)
            }
            None => Err(not_closed(close, line, column)),
            _ => Ok(false),
        }
    }

    /// After an item: a `,`, or the `close` (left for [`Reader::flow_closed`]).
    fn flow_separator(&mut self, close: u8, line: u32, column: u32) -> Result<(), ReadError> {
        self.skip_flow_space();
        match self.peek() {
            Some(b',') => {
                self.pos += 1;
                Ok(())
            }
            Some(c) if c == close => Ok(()),
            None => Err(not_closed(close, line, column)),
            _ => Err(self.error(&format!("expected `,` or `{}`", close as char))),
        }
    }

    /// A scalar inside `[...]` or `{...}`; a key stops at `:`.
    fn flow_scalar(&mut self, key: bool) -> Result<Yaml<'s>, ReadError> {
        self.check_unsupported()?;
        let (line, column) = (self.line, self.column());
        match self.peek() {
            Some(b'"') => return Ok(scalar(self.double_quoted()?, false, line, column)),
            Some(b'\'') => return Ok(scalar(self.single_quoted()?, false, line, column)),
            Some(b'{' | b'[') if !key => return self.flow_node(),
            Some(b'{' | b'[') => return Err(self.error("mapping keys must be plain text")),
            _ => {}
        }
        let start = self.pos;
        let bytes = self.src.as_bytes();
        while self.pos < bytes.len() {
            let b = bytes[self.pos];
            let next = bytes.get(self.pos + 1).copied();
            let stop = match b {
                b',' | b']' | b'}' | b'[' | b'{' | b'\n' | b'\r' => true,
                b':' => {
                    key || matches!(next, None | Some(b' ' | b',' | b']' | b'}' | b'\n' | b'\r'))
                }
                b'#' => self.pos > start && bytes[self.pos - 1] == b' ',
                _ => false,
            };
            if stop {
                break;
            }
            self.pos += 1;
        }
        let text = self.src[start..self.pos].trim_end();
        Ok(scalar(text, true, line, column))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The node without positions, as JSON-ish text, for comparisons.
    fn shape(y: &Yaml<'_>) -> String {
        match &y.kind {
            Kind::Scalar { text, plain: true } => text.to_string(),
            Kind::Scalar { text, plain: false } => format!("'{text}'"),
            Kind::Seq(items) => format!(
                "[{}]",
                items.iter().map(shape).collect::<Vec<_>>().join(", ")
            ),
            Kind::Map(m) => format!(
                "{{{}}}",
                m.iter()
                    .map(|(k, v)| format!("{}: {}", shape(k), shape(v)))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        }
    }

    fn parse(text: &str) -> String {
        let arena = Arena::new();
        shape(&read(text, &arena).unwrap_or_else(|e| panic!("{e:?} in\n{text}")))
    }

    fn read_err(text: &str) -> ReadError {
        read(text, &Arena::new()).unwrap_err()
    }

    #[test]
    fn block_and_flow_structure() {
        assert_eq!(
            parse("a: 1\nb:\n  c: x y\n  d: [1, 2]\n"),
            "{a: 1, b: {c: x y, d: [1, 2]}}"
        );
        assert_eq!(
            parse("- a\n- b: 1\n  c: 2\n-\n  - x\n"),
            "[a, {b: 1, c: 2}, [x]]"
        );
        assert_eq!(parse("k:\n- a\n- b\nl: 3\n"), "{k: [a, b], l: 3}");
        assert_eq!(
            parse("a: { x: 1, y: [p, {q}], z: }\n"),
            "{a: {x: 1, y: [p, {q: }], z: }}"
        );
        assert_eq!(parse("a: [1,\n  2, # two\n  3]\n"), "{a: [1, 2, 3]}");
        assert_eq!(
            parse("a: [ Sleep: { msec: 5 }, b, \"c\": 1, d: , e:f ]\n"),
            "{a: [{Sleep: {msec: 5}}, b, {'c': 1}, {d: }, e:f]}"
        );
        assert_eq!(
            parse("# c\n---\na: 1 # note\n\n\nb: 'it''s'\n"),
            "{a: 1, b: 'it's'}"
        );
        assert_eq!(
            parse("a: \"x\\ty \\\"q\\\" \\u00e9\"\n"),
            "{a: 'x\ty \"q\" é'}"
        );
        assert_eq!(
            parse("a: |\n  one\n  two\nb: >-\n  x\n  y\n"),
            "{a: 'one\ntwo\n', b: 'x y'}"
        );
        assert_eq!(
            parse("a: \"{key}\"\nb: {key}\n"),
            "{a: '{key}', b: {key: }}"
        );
        assert_eq!(
            parse("a: http://x.y/z\nb: 1:2\n"),
            "{a: http://x.y/z, b: 1:2}"
        );
        assert_eq!(parse(""), "");
    }

    #[test]
    fn nested_collections_keep_their_own_items_and_keys() {
        assert_eq!(
            parse("a:\n  x: 1\n  y: [1, {x: 2}]\nx: 3\n"),
            "{a: {x: 1, y: [1, {x: 2}]}, x: 3}"
        );
        assert_eq!(
            parse("- - a\n  - b\n- c\n- - - d\n    - e\n  - f\n"),
            "[[a, b], c, [[d, e], f]]"
        );
        // A duplicate is a key seen before in the same mapping, not in an inner or outer one.
        let dup = |t: &str| {
            let e = read_err(t);
            (e.line, e.column, e.message)
        };
        assert_eq!(
            dup("a:\n  b: 1\nc: 2\na: 3\n"),
            (4, 1, "duplicate key `a` (first at 1:1)".to_string())
        );
        assert_eq!(
            dup("k: {a: {b: 1, b: 2}}\n"),
            (1, 15, "duplicate key `b` (first at 1:9)".to_string())
        );
        assert_eq!(
            dup("k: {a: {a: 1, b: 2}, b: {a: 3}, c: [a, {a: 1}], a: 4}\n"),
            (1, 49, "duplicate key `a` (first at 1:5)".to_string())
        );
    }

    #[test]
    fn a_tree_file_is_read_into_one_arena_chunk() {
        // A mission-like file: groups of a named fallback, a condition, a sequence of actions
        // with flow-style ports, and a decorator.
        let mut text = String::from("main: m\ntrees:\n  m:\n    root:\n      Sequence:\n");
        for g in 0..100 {
            text.push_str(&format!(
                "        - Fallback:\n            name: group_{g}\n            children:\n\
                 \u{20}             - Holds\n              - Sequence:\n\
                 \u{20}                 - AddOne: {{ input: \"{{x}}\", output: \"{{y{g}}}\" }}\n\
                 \u{20}                 - AddOne: {{ name: step_{g}, input: 2.5, output: \"{{z}}\" }}\n\
                 \u{20}             - RetryUntilSuccessful:\n                  num_attempts: 3\n\
                 \u{20}                 child: Succeed\n"
            ));
        }
        let arena = Arena::for_text(text.len());
        let chunk = arena.0.allocated_bytes();
        let root = read(&text, &arena).unwrap();
        assert_eq!(
            root.get("trees").and_then(|t| t.get("m")).map(|m| m.line),
            Some(4)
        );
        assert_eq!(
            arena.0.allocated_bytes(),
            chunk,
            "the arena needed a second chunk"
        );
    }

    #[test]
    fn crlf_comments_and_blank_lines_between_items() {
        let text = "k:\r\n  # note\r\n\r\n  - a   \r\n    # deeper note\r\n  - b: 1\r\n    c: [x,\r\n      y]\r\n";
        assert_eq!(parse(text), "{k: [a, {b: 1, c: [x, y]}]}");
        let arena = Arena::new();
        let y = read(text, &arena).unwrap();
        let items = y.get("k").unwrap().as_seq().unwrap();
        assert_eq!((items[1].line, items[1].column), (6, 5));
    }

    #[test]
    fn positions_are_one_based_characters() {
        let arena = Arena::new();
        let y = read("trees:\n  é: { Sleep: x }\n", &arena).unwrap();
        let (k, v) = &y.get("trees").unwrap().as_map().unwrap()[0];
        assert_eq!((k.line, k.column), (2, 3));
        assert_eq!((v.line, v.column), (2, 6));
        let inner = &v.as_map().unwrap()[0].1;
        assert_eq!((inner.line, inner.column), (2, 15));
    }

    #[test]
    fn errors_say_where_and_what() {
        let e = read_err;
        assert_eq!(e("a: [1, 2\n").message, "`[` is not closed");
        let d = e("a: 1\nb: 2\na: 3\n");
        assert_eq!(
            (d.line, d.column, d.message.as_str()),
            (3, 1, "duplicate key `a` (first at 1:1)")
        );
        assert!(e("a: &x 1\n").message.contains("anchors"));
        assert!(e("a: !t 1\n").message.contains("tags"));
        assert!(e("a: 1\n  b: 2\n").message.contains("bad indentation"));
        assert!(e("a: b: c\n").message.contains("mapping cannot start"));
        assert!(e("a: 'x\n").message.contains("not closed"));
        let d = e("a:\n  - x\n   - y\n");
        assert_eq!(d.line, 3, "{d:?}");
    }
}
