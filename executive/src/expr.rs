//! A small expression language for preconditions: `battery > 0.2 && mode == 'pick'`.
//!
//! Names are blackboard keys (as in BehaviorTree.CPP scripts; `{key}` is accepted too). The text
//! is parsed when the tree loads, so a syntax error is a load error with its column, and every
//! key an expression reads counts in the static data-flow check.
//!
//! Parsing, resolution, evaluation and even dropping an expression recurse over its syntax tree,
//! so the tree's depth is bounded when it is parsed ([`MAX_DEPTH`]): a file with ten thousand
//! nested parentheses or a thirty-thousand-term sum is a load error, not a stack overflow.

use crate::blackboard::{Blackboard, SlotId};
use std::fmt;

/// A parse error, with the byte offset into the expression text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParseError {
    /// Byte offset.
    pub offset: usize,
    /// What is wrong.
    pub message: String,
}

/// How deeply an expression may nest. A literal or a key is one level; each parenthesis, `!`,
/// unary `-` and binary operator adds one over its deepest operand, so `a + b + c` is three (the
/// parser builds chains left-deep, `(a + b) + c`).
///
/// Real preconditions nest a handful of levels (`!(a > 1 && (b || c))` is six) and chain a few
/// conditions; 64 is ten times that. The bound is what keeps the recursions cheap: the parser
/// spends a few KiB of stack per level (an expression at the limit parses in a 256 KiB stack,
/// measured in the dev profile), an eighth of the 2 MiB of a test thread or a tokio worker, and
/// the parse may run deep inside the loader's own recursion over the tree.
pub const MAX_DEPTH: usize = 64;

/// Binary operators, by precedence group.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum BinOp {
    Or,
    And,
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
    Add,
    Sub,
    Mul,
    Div,
}

#[derive(Debug, Clone)]
enum Ast {
    Num(f64),
    Str(String),
    Bool(bool),
    Null,
    Key(String, usize),
    Slot(SlotId, String),
    Not(Box<Ast>),
    Neg(Box<Ast>),
    Bin(BinOp, Box<Ast>, Box<Ast>),
}

/// A value during evaluation.
#[derive(Debug, Clone, PartialEq)]
enum Val {
    Null,
    Bool(bool),
    Num(f64),
    Str(String),
    Other(serde_json::Value),
}

impl fmt::Display for Val {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Val::Null => f.write_str("null"),
            Val::Bool(b) => write!(f, "{b}"),
            Val::Num(n) => write!(f, "{n}"),
            Val::Str(s) => write!(f, "'{s}'"),
            Val::Other(v) => write!(f, "{v}"),
        }
    }
}

/// A parsed expression.
#[derive(Debug, Clone)]
pub struct Expr {
    text: String,
    ast: Ast,
}

impl Expr {
    /// Parses `text`; names stay unresolved until [`Expr::resolve`].
    pub fn parse(text: &str) -> Result<Expr, ParseError> {
        let mut p = Parser {
            src: text,
            pos: 0,
            open: 0,
        };
        let (ast, _) = p.or()?;
        p.skip_ws();
        if p.pos < text.len() {
            return Err(p.err("unexpected text after the expression"));
        }
        Ok(Expr {
            text: text.to_string(),
            ast,
        })
    }

    /// The expression as written.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The keys it reads, with their byte offsets, before resolution.
    pub fn keys(&self) -> Vec<(String, usize)> {
        let mut out = Vec::new();
        collect_keys(&self.ast, &mut out);
        out
    }

    /// Binds every key to a slot; `lookup` gets the key and its offset.
    pub fn resolve(&mut self, lookup: &mut dyn FnMut(&str, usize) -> SlotId) {
        resolve(&mut self.ast, lookup);
    }

    /// Evaluates to a boolean.
    pub fn eval_bool(&self, bb: &Blackboard) -> Result<bool, String> {
        match eval(&self.ast, bb)? {
            Val::Bool(b) => Ok(b),
            v => Err(format!("evaluates to {v}, not to true or false")),
        }
    }
}

fn collect_keys(a: &Ast, out: &mut Vec<(String, usize)>) {
    match a {
        Ast::Key(k, off) => out.push((k.clone(), *off)),
        Ast::Not(x) | Ast::Neg(x) => collect_keys(x, out),
        Ast::Bin(_, l, r) => {
            collect_keys(l, out);
            collect_keys(r, out);
        }
        _ => {}
    }
}

fn resolve(a: &mut Ast, lookup: &mut dyn FnMut(&str, usize) -> SlotId) {
    match a {
        Ast::Key(k, off) => {
            let slot = lookup(k, *off);
            *a = Ast::Slot(slot, std::mem::take(k));
        }
        Ast::Not(x) | Ast::Neg(x) => resolve(x, lookup),
        Ast::Bin(_, l, r) => {
            resolve(l, lookup);
            resolve(r, lookup);
        }
        _ => {}
    }
}

fn from_json(v: serde_json::Value) -> Val {
    match v {
        serde_json::Value::Null => Val::Null,
        serde_json::Value::Bool(b) => Val::Bool(b),
        serde_json::Value::Number(n) => n.as_f64().map(Val::Num).unwrap_or(Val::Null),
        serde_json::Value::String(s) => Val::Str(s),
        other => Val::Other(other),
    }
}

fn eval(a: &Ast, bb: &Blackboard) -> Result<Val, String> {
    Ok(match a {
        Ast::Num(n) => Val::Num(*n),
        Ast::Str(s) => Val::Str(s.clone()),
        Ast::Bool(b) => Val::Bool(*b),
        Ast::Null => Val::Null,
        Ast::Key(k, _) => return Err(format!("key `{k}` was not resolved")),
        Ast::Slot(s, name) => match bb.get(*s) {
            Some(v) => from_json(v.to_json()),
            None => return Err(format!("key `{name}` has no value yet")),
        },
        Ast::Not(x) => match eval(x, bb)? {
            Val::Bool(b) => Val::Bool(!b),
            v => return Err(format!("`!` needs true or false, got {v}")),
        },
        Ast::Neg(x) => match eval(x, bb)? {
            Val::Num(n) => Val::Num(-n),
            v => return Err(format!("`-` needs a number, got {v}")),
        },
        Ast::Bin(BinOp::And, l, r) => match eval(l, bb)? {
            Val::Bool(false) => Val::Bool(false),
            Val::Bool(true) => match eval(r, bb)? {
                Val::Bool(b) => Val::Bool(b),
                v => return Err(format!("`&&` needs true or false, got {v}")),
            },
            v => return Err(format!("`&&` needs true or false, got {v}")),
        },
        Ast::Bin(BinOp::Or, l, r) => match eval(l, bb)? {
            Val::Bool(true) => Val::Bool(true),
            Val::Bool(false) => match eval(r, bb)? {
                Val::Bool(b) => Val::Bool(b),
                v => return Err(format!("`||` needs true or false, got {v}")),
            },
            v => return Err(format!("`||` needs true or false, got {v}")),
        },
        Ast::Bin(op, l, r) => binary(*op, eval(l, bb)?, eval(r, bb)?)?,
    })
}

fn binary(op: BinOp, l: Val, r: Val) -> Result<Val, String> {
    use BinOp::*;
    match (op, &l, &r) {
        (Eq, _, _) => Ok(Val::Bool(equal(&l, &r))),
        (Ne, _, _) => Ok(Val::Bool(!equal(&l, &r))),
        (Lt | Le | Gt | Ge, Val::Num(a), Val::Num(b)) => Ok(Val::Bool(compare(op, *a, *b))),
        (Lt | Le | Gt | Ge, Val::Str(a), Val::Str(b)) => {
            Ok(Val::Bool(compare(op, a.cmp(b) as i8 as f64, 0.0)))
        }
        (Add, Val::Num(a), Val::Num(b)) => Ok(Val::Num(a + b)),
        (Add, Val::Str(a), Val::Str(b)) => Ok(Val::Str(format!("{a}{b}"))),
        (Sub, Val::Num(a), Val::Num(b)) => Ok(Val::Num(a - b)),
        (Mul, Val::Num(a), Val::Num(b)) => Ok(Val::Num(a * b)),
        (Div, Val::Num(a), Val::Num(b)) => Ok(Val::Num(a / b)),
        _ => Err(format!("cannot apply {op:?} to {l} and {r}")),
    }
}

fn equal(l: &Val, r: &Val) -> bool {
    match (l, r) {
        (Val::Num(a), Val::Num(b)) => (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0),
        _ => l == r,
    }
}

fn compare(op: BinOp, a: f64, b: f64) -> bool {
    match op {
        BinOp::Lt => a < b,
        BinOp::Le => a <= b,
        BinOp::Gt => a > b,
        BinOp::Ge => a >= b,
        _ => false,
    }
}

struct Parser<'a> {
    src: &'a str,
    pos: usize,
    /// Parentheses and unary operators open around the current position: bounds the parser's own
    /// recursion before any tree is built.
    open: usize,
}

/// A parsed subexpression and its depth ([`MAX_DEPTH`] counts the same levels).
type Parsed = Result<(Ast, usize), ParseError>;

impl<'a> Parser<'a> {
    fn err(&self, msg: &str) -> ParseError {
        ParseError {
            offset: self.pos,
            message: msg.to_string(),
        }
    }

    fn too_deep(&self) -> ParseError {
        self.err(&format!("expression nests deeper than {MAX_DEPTH} levels"))
    }

    /// A binary node over two parsed operands, refused past [`MAX_DEPTH`].
    fn bin(&self, op: BinOp, (l, dl): (Ast, usize), (r, dr): (Ast, usize)) -> Parsed {
        let depth = dl.max(dr) + 1;
        if depth > MAX_DEPTH {
            return Err(self.too_deep());
        }
        Ok((Ast::Bin(op, Box::new(l), Box::new(r)), depth))
    }

    /// Enters a parenthesis or a unary operator: one more level, refused past [`MAX_DEPTH`].
    fn nested(&mut self, inner: impl FnOnce(&mut Self) -> Parsed) -> Parsed {
        if self.open + 1 > MAX_DEPTH {
            return Err(self.too_deep());
        }
        self.open += 1;
        let r = inner(self);
        self.open -= 1;
        let (ast, depth) = r?;
        if depth + 1 > MAX_DEPTH {
            return Err(self.too_deep());
        }
        Ok((ast, depth + 1))
    }

    fn skip_ws(&mut self) {
        while let Some(c) = self.peek() {
            if c.is_whitespace() {
                self.pos += c.len_utf8();
            } else {
                break;
            }
        }
    }

    fn peek(&self) -> Option<char> {
        self.src[self.pos..].chars().next()
    }

    fn eat(&mut self, tok: &str) -> bool {
        self.skip_ws();
        if self.src[self.pos..].starts_with(tok) {
            self.pos += tok.len();
            true
        } else {
            false
        }
    }

    fn or(&mut self) -> Parsed {
        let mut l = self.and()?;
        while self.eat("||") {
            let r = self.and()?;
            l = self.bin(BinOp::Or, l, r)?;
        }
        Ok(l)
    }

    fn and(&mut self) -> Parsed {
        let mut l = self.equality()?;
        while self.eat("&&") {
            let r = self.equality()?;
            l = self.bin(BinOp::And, l, r)?;
        }
        Ok(l)
    }

    fn equality(&mut self) -> Parsed {
        let l = self.relation()?;
        let op = if self.eat("==") {
            BinOp::Eq
        } else if self.eat("!=") {
            BinOp::Ne
        } else {
            return Ok(l);
        };
        let r = self.relation()?;
        self.bin(op, l, r)
    }

    fn relation(&mut self) -> Parsed {
        let l = self.sum()?;
        let op = if self.eat("<=") {
            BinOp::Le
        } else if self.eat(">=") {
            BinOp::Ge
        } else if self.eat("<") {
            BinOp::Lt
        } else if self.eat(">") {
            BinOp::Gt
        } else {
            return Ok(l);
        };
        let r = self.sum()?;
        self.bin(op, l, r)
    }

    fn sum(&mut self) -> Parsed {
        let mut l = self.product()?;
        loop {
            let op = if self.eat("+") {
                BinOp::Add
            } else if self.eat("-") {
                BinOp::Sub
            } else {
                return Ok(l);
            };
            let r = self.product()?;
            l = self.bin(op, l, r)?;
        }
    }

    fn product(&mut self) -> Parsed {
        let mut l = self.unary()?;
        loop {
            let op = if self.eat("*") {
                BinOp::Mul
            } else if self.eat("/") {
                BinOp::Div
            } else {
                return Ok(l);
            };
            let r = self.unary()?;
            l = self.bin(op, l, r)?;
        }
    }

    fn unary(&mut self) -> Parsed {
        self.skip_ws();
        if self.src[self.pos..].starts_with("!=") {
            return Err(self.err("expected a value before `!=`"));
        }
        if self.eat("!") {
            return self.nested(|p| p.unary().map(|(a, d)| (Ast::Not(Box::new(a)), d)));
        }
        if self.eat("-") {
            return self.nested(|p| p.unary().map(|(a, d)| (Ast::Neg(Box::new(a)), d)));
        }
        self.primary()
    }

    /// A parenthesised expression (one level deeper) or an atom.
    fn primary(&mut self) -> Parsed {
        self.skip_ws();
        if self.peek() == Some('(') {
            self.pos += 1;
            return self.nested(|p| {
                let e = p.or()?;
                if !p.eat(")") {
                    return Err(p.err("expected `)`"));
                }
                Ok(e)
            });
        }
        self.atom().map(|a| (a, 1))
    }

    /// A literal or a key.
    fn atom(&mut self) -> Result<Ast, ParseError> {
        self.skip_ws();
        let start = self.pos;
        let Some(c) = self.peek() else {
            return Err(self.err("expected a value, found the end of the expression"));
        };
        if c == '\'' || c == '"' {
            self.pos += 1;
            let body_start = self.pos;
            while let Some(d) = self.peek() {
                if d == c {
                    let s = self.src[body_start..self.pos].to_string();
                    self.pos += 1;
                    return Ok(Ast::Str(s));
                }
                self.pos += d.len_utf8();
            }
            self.pos = start;
            return Err(self.err("string is not closed"));
        }
        if c == '{' {
            self.pos += 1;
            let name_start = self.pos;
            let name = self.ident();
            if name.is_empty() || !self.eat("}") {
                self.pos = start;
                return Err(self.err("expected `{key}`"));
            }
            return Ok(Ast::Key(name, name_start));
        }
        if c.is_ascii_digit() || c == '.' {
            while let Some(d) = self.peek() {
                let exp_sign = (d == '-' || d == '+')
                    && matches!(self.src[..self.pos].chars().last(), Some('e' | 'E'));
                if d.is_ascii_alphanumeric() || d == '.' || d == '_' || exp_sign {
                    self.pos += 1;
                } else {
                    break;
                }
            }
            let text = self.src[start..self.pos].replace('_', "");
            return text.parse::<f64>().map(Ast::Num).map_err(|_| ParseError {
                offset: start,
                message: format!("`{text}` is not a number"),
            });
        }
        if c.is_alphabetic() || c == '_' {
            let name = self.ident();
            return Ok(match name.as_str() {
                "true" => Ast::Bool(true),
                "false" => Ast::Bool(false),
                "null" => Ast::Null,
                _ => Ast::Key(name, start),
            });
        }
        Err(self.err(&format!("unexpected `{c}`")))
    }

    fn ident(&mut self) -> String {
        let start = self.pos;
        while let Some(c) = self.peek() {
            if c.is_alphanumeric() || c == '_' || c == '.' {
                self.pos += c.len_utf8();
            } else {
                break;
            }
        }
        self.src[start..self.pos].to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blackboard::KeyInfo;

    fn board() -> (Blackboard, Vec<(String, SlotId)>) {
        let mut bb = Blackboard::default();
        let mut keys = Vec::new();
        for name in ["battery", "mode", "count"] {
            let s = bb.add_slot(KeyInfo {
                name: name.into(),
                scope: "main".into(),
                type_name: "any",
            });
            keys.push((name.to_string(), s));
        }
        bb.set_as(keys[0].1, 0.5f64);
        bb.set_as(keys[1].1, "pick".to_string());
        bb.set_as(keys[2].1, 3u32);
        (bb, keys)
    }

    fn check(text: &str) -> Result<bool, String> {
        let (bb, keys) = board();
        let mut e = Expr::parse(text).map_err(|e| e.message)?;
        e.resolve(&mut |k, _| keys.iter().find(|(n, _)| n == k).unwrap().1);
        e.eval_bool(&bb)
    }

    #[test]
    fn evaluates_comparisons_and_logic() {
        assert_eq!(check("battery > 0.2 && mode == 'pick'"), Ok(true));
        assert_eq!(check("battery > 0.2 && mode != \"pick\""), Ok(false));
        assert_eq!(check("!(count >= 3) || {battery} * 2 == 1"), Ok(true));
        assert_eq!(check("count + 1 == 4"), Ok(true));
        assert_eq!(check("-battery < 0"), Ok(true));
        assert!(
            check("battery + 1")
                .unwrap_err()
                .contains("not to true or false")
        );
        assert!(check("mode > 1").is_err());
    }

    #[test]
    fn syntax_errors_carry_an_offset() {
        let e = Expr::parse("battery > ").unwrap_err();
        assert_eq!(e.offset, 10);
        let e = Expr::parse("a == 'x").unwrap_err();
        assert_eq!((e.offset, e.message.as_str()), (5, "string is not closed"));
        let e = Expr::parse("a b").unwrap_err();
        assert_eq!(e.offset, 2);
        assert_eq!(
            Expr::parse("a && b.c > 1").unwrap().keys(),
            vec![("a".to_string(), 0), ("b.c".to_string(), 5)]
        );
    }

    /// Runs `f` on a thread with the 2 MiB stack a test thread gets by default (what CI uses), so
    /// a recursion the depth limit does not bound overflows here as it would there.
    fn on_test_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
        on_stack(2 << 20, f)
    }

    /// Runs `f` on a thread with a stack of `bytes`.
    fn on_stack<T: Send + 'static>(bytes: usize, f: impl FnOnce() -> T + Send + 'static) -> T {
        std::thread::Builder::new()
            .stack_size(bytes)
            .spawn(f)
            .unwrap()
            .join()
            .unwrap()
    }

    fn sum_of(terms: usize) -> String {
        vec!["count"; terms].join(" + ")
    }

    #[test]
    fn deep_nesting_is_a_parse_error_not_a_crash() {
        let too_deep = format!("expression nests deeper than {MAX_DEPTH} levels");
        let inputs = [
            format!("{}count{}", "(".repeat(10_000), ")".repeat(10_000)),
            format!("{}true", "!".repeat(10_000)),
            format!("{}count < 0", "-".repeat(10_000)),
            format!("{} > 0", sum_of(30_000)),
            format!("{} > 0", vec!["count"; 30_000].join(" * ")),
            vec!["true"; 30_000].join(" && "),
            vec!["!(true"; 10_000].join(" || ") + &")".repeat(10_000),
        ];
        for text in inputs {
            let head: String = text.chars().take(20).collect();
            let message =
                on_test_stack(move || Expr::parse(&text).map(|_| ()).unwrap_err().message);
            assert_eq!(message, too_deep, "for `{head}...`");
        }
    }

    #[test]
    fn expressions_at_the_depth_limit_parse_resolve_evaluate_and_drop() {
        // Each string is exactly MAX_DEPTH levels deep; one level more is refused.
        let at_limit = |extra: usize| {
            [
                // A left-deep sum of n terms is n levels; the comparison adds one.
                format!("{} > 0", sum_of(MAX_DEPTH - 1 + extra)),
                // `count > 0` is two levels, each parenthesis one more.
                format!(
                    "{}count > 0{}",
                    "(".repeat(MAX_DEPTH - 2 + extra),
                    ")".repeat(MAX_DEPTH - 2 + extra)
                ),
                format!("{}true", "!".repeat(MAX_DEPTH - 1 + extra)),
            ]
        };
        for text in at_limit(0) {
            // The 256 KiB the module docs promise.
            let result = on_stack(256 << 10, move || {
                let e = Expr::parse(&text).map_err(|e| e.message)?;
                assert_eq!(e.keys().len(), text.matches("count").count());
                drop(e);
                check(&text)
            });
            assert!(result.is_ok(), "{result:?}");
        }
        for text in at_limit(1) {
            assert!(
                Expr::parse(&text).is_err(),
                "one level over the limit parses"
            );
        }
    }
}
