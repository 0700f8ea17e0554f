//! An owned YAML value that remembers where each of its nodes was written: the literals a tree
//! file gives to ports and keys, kept until the port's type is known, and converted then by serde
//! (see [`crate::from_value`]) with the position of the innermost node in any error.
//!
//! Scalars keep their text and whether they were plain: the core schema is applied when the
//! target type asks (`1.50` is the number 1.5 for an `f64` port and the text `1.50` for a
//! `String` port), so nothing is lost by reading a literal before its type is known.

use crate::node::{Kind, Yaml};
use crate::schema::{Resolved, resolve};
use std::fmt;

/// An owned YAML node with its position.
#[derive(Debug, Clone, PartialEq)]
pub struct YamlValue {
    /// What it is.
    pub node: YamlNode,
    /// 1-based line (0 when made in code).
    pub line: u32,
    /// 1-based column (0 when made in code).
    pub column: u32,
}

/// The kinds of owned YAML node.
#[derive(Debug, Clone, PartialEq)]
pub enum YamlNode {
    /// A scalar, with its text as written (unescaped); `plain` when the core schema applies.
    Scalar {
        /// Text.
        text: String,
        /// Resolved by the core schema?
        plain: bool,
    },
    /// A sequence.
    Seq(Vec<YamlValue>),
    /// A mapping, in order.
    Map(Vec<(YamlValue, YamlValue)>),
}

impl YamlValue {
    /// A value made in code (no position).
    pub fn new(node: YamlNode) -> YamlValue {
        YamlValue {
            node,
            line: 0,
            column: 0,
        }
    }

    /// A plain scalar made in code (`3`, `true`, `pick`: resolved by the core schema).
    pub fn plain(text: impl Into<String>) -> YamlValue {
        YamlValue::new(YamlNode::Scalar {
            text: text.into(),
            plain: true,
        })
    }

    /// A text scalar made in code (never resolved: `"3"` stays text).
    pub fn text(text: impl Into<String>) -> YamlValue {
        YamlValue::new(YamlNode::Scalar {
            text: text.into(),
            plain: false,
        })
    }

    /// An owned copy of a read node. The depth is bounded by the read's nesting limit.
    pub fn from_yaml(y: &Yaml<'_>) -> YamlValue {
        let node = match y.kind {
            Kind::Scalar { text, plain } => YamlNode::Scalar {
                text: text.to_string(),
                plain,
            },
            Kind::Seq(items) => YamlNode::Seq(items.iter().map(YamlValue::from_yaml).collect()),
            Kind::Map(entries) => YamlNode::Map(
                entries
                    .iter()
                    .map(|(k, v)| (YamlValue::from_yaml(k), YamlValue::from_yaml(v)))
                    .collect(),
            ),
        };
        YamlValue {
            node,
            line: y.line,
            column: y.column,
        }
    }

    /// A JSON value as YAML (defaults declared in code): strings are text, the rest plain.
    pub fn from_json(v: &serde_json::Value) -> YamlValue {
        use serde_json::Value as J;
        YamlValue::new(match v {
            J::Null => YamlNode::Scalar {
                text: "null".into(),
                plain: true,
            },
            J::Bool(b) => YamlNode::Scalar {
                text: b.to_string(),
                plain: true,
            },
            J::Number(n) => YamlNode::Scalar {
                text: n.to_string(),
                plain: true,
            },
            J::String(s) => YamlNode::Scalar {
                text: s.clone(),
                plain: false,
            },
            J::Array(items) => YamlNode::Seq(items.iter().map(YamlValue::from_json).collect()),
            J::Object(entries) => YamlNode::Map(
                entries
                    .iter()
                    .map(|(k, v)| (YamlValue::text(k.clone()), YamlValue::from_json(v)))
                    .collect(),
            ),
        })
    }

    /// The value as JSON, scalars by the core schema. JSON has no infinities or NaN: those
    /// become the text YAML writes for them (`.inf`, `-.inf`, `.nan`).
    pub fn to_json(&self) -> serde_json::Value {
        use serde_json::Value as J;
        match &self.node {
            YamlNode::Scalar { text, plain: false } => J::String(text.clone()),
            YamlNode::Scalar { text, plain: true } => match resolve(text) {
                Resolved::Null => J::Null,
                Resolved::Bool(b) => J::Bool(b),
                Resolved::Int(i) => i64::try_from(i)
                    .map(J::from)
                    .or_else(|_| u64::try_from(i).map(J::from))
                    .unwrap_or_else(|_| float_json(i as f64)),
                Resolved::Float(f) => float_json(f),
                Resolved::Str(s) => J::String(s.to_string()),
            },
            YamlNode::Seq(items) => J::Array(items.iter().map(YamlValue::to_json).collect()),
            YamlNode::Map(entries) => J::Object(
                entries
                    .iter()
                    .map(|(k, v)| (k.to_string(), v.to_json()))
                    .collect(),
            ),
        }
    }

    /// The scalar's text, if this is a scalar.
    pub fn as_str(&self) -> Option<&str> {
        match &self.node {
            YamlNode::Scalar { text, .. } => Some(text),
            _ => None,
        }
    }

    /// A plain scalar's meaning under the core schema (`None` for quoted scalars and
    /// collections).
    pub fn resolved(&self) -> Option<Resolved<'_>> {
        match &self.node {
            YamlNode::Scalar { text, plain: true } => Some(resolve(text)),
            _ => None,
        }
    }

    /// Is this a plain scalar?
    pub fn is_plain(&self) -> bool {
        matches!(self.node, YamlNode::Scalar { plain: true, .. })
    }
}

fn float_json(f: f64) -> serde_json::Value {
    match serde_json::Number::from_f64(f) {
        Some(n) => serde_json::Value::Number(n),
        None if f.is_nan() => serde_json::Value::String(".nan".into()),
        None if f > 0.0 => serde_json::Value::String(".inf".into()),
        None => serde_json::Value::String("-.inf".into()),
    }
}

impl fmt::Display for YamlValue {
    /// As a person would write it in flow style: `pick`, `[0.5, -0.3, 0.9]`, `{a: 1}`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.node {
            YamlNode::Scalar { text, .. } => f.write_str(text),
            YamlNode::Seq(items) => {
                f.write_str("[")?;
                for (i, item) in items.iter().enumerate() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{item}")?;
                }
                f.write_str("]")
            }
            YamlNode::Map(entries) => {
                f.write_str("{")?;
                for (i, (k, v)) in entries.iter().enumerate() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{k}: {v}")?;
                }
                f.write_str("}")
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn json_round_trip_keeps_meaning() {
        let j = json!({"a": [1, 2.5, "x", true, null], "b": {"c": -3}});
        assert_eq!(YamlValue::from_json(&j).to_json(), j);
        assert_eq!(YamlValue::plain(".inf").to_json(), json!(".inf"));
        assert_eq!(YamlValue::plain("0x10").to_json(), json!(16));
        assert_eq!(YamlValue::text("1").to_json(), json!("1"));
    }

    #[test]
    fn display_is_flow_yaml() {
        let j = json!({"a": [1, "x"]});
        assert_eq!(YamlValue::from_json(&j).to_string(), "{a: [1, x]}");
    }
}
