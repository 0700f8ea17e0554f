//! How the checker words what it finds: who gave a key its type, where in a literal a
//! conversion failed, a node's ports as written.

use crate::diagnostics::{Diagnostic, Location};
use crate::doubles::Double;
use crate::ports::PortSpec;
use crate::registry::NodeKind;
use crate::yaml::{AttrValue, NodeDef, YamlValue};

/// "double `x` matches no node".
pub(super) fn unmatched_double(d: &Double) -> Diagnostic {
    Diagnostic::new(
        d.location,
        format!("double `{}` matches no node", d.pattern),
    )
}

/// Who gave a key its type, named in the message when another user disagrees; formatted only
/// then.
pub(super) enum TypedBy<'a> {
    /// "port `goal` of `approach`".
    Port(&'static str, &'a str),
    /// "`{key}`" (a key whose type a SetBlackboard-like port copies).
    Key(String),
}

impl std::fmt::Display for TypedBy<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TypedBy::Port(port, kind) => write!(f, "port `{port}` of `{kind}`"),
            TypedBy::Key(key) => write!(f, "`{{{key}}}`"),
        }
    }
}

/// Where a conversion error is: at the innermost node of the literal when it has a position (an
/// element of a list), else where the literal is.
pub(super) fn innermost(loc: &Location, e: &rosie_yaml::Error) -> Location {
    if e.line == 0 {
        return *loc;
    }
    Location {
        line: e.line as usize,
        column: e.column as usize,
        ..*loc
    }
}

pub(super) fn literal_error(
    spec: &PortSpec,
    kind: &NodeKind,
    value: &YamlValue,
    err: &rosie_yaml::Error,
    loc: &Location,
    path: &str,
) -> Diagnostic {
    Diagnostic::new(
        innermost(loc, err),
        format!(
            "`{value}` is not a valid value for port `{}` of `{}`: {err}",
            spec.name, kind.name
        ),
    )
    .at_node(path)
    .expected(format!("a {} ({})", spec.ty.name, spec.description))
}

/// `goal={grasp} speed=0.1`: a node's ports as written, for display.
pub(super) fn ports_text(def: &NodeDef, out: &mut String) {
    use std::fmt::Write as _;
    out.clear();
    for a in &def.attrs {
        if !out.is_empty() {
            out.push(' ');
        }
        out.push_str(a.key);
        out.push('=');
        match &a.value {
            AttrValue::Ref(k) => {
                out.push('{');
                out.push_str(k);
                out.push('}');
            }
            AttrValue::Literal(value) => {
                let _ = write!(out, "{value}");
            }
        }
    }
}
