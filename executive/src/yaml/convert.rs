//! YAML nodes to JSON values, with YAML 1.2 core-schema scalars: a plain `1.5` is a number, a
//! quoted `"1.5"` is a string.

use super::reader::{Kind, Yaml};

/// Converts a YAML node to JSON.
pub fn node_to_json(node: &Yaml<'_>) -> serde_json::Value {
    use serde_json::Value;
    match &node.kind {
        Kind::Scalar { text, plain: false } => Value::String(text.to_string()),
        Kind::Scalar { text, plain: true } => plain_scalar(text),
        Kind::Seq(seq) => Value::Array(seq.iter().map(node_to_json).collect()),
        Kind::Map(map) => Value::Object(
            map.iter()
                .map(|(k, v)| (k.as_str().unwrap_or_default().to_string(), node_to_json(v)))
                .collect(),
        ),
    }
}

fn plain_scalar(text: &str) -> serde_json::Value {
    use serde_json::Value;
    match text {
        "" | "~" | "null" | "Null" | "NULL" => return Value::Null,
        "true" | "True" | "TRUE" => return Value::Bool(true),
        "false" | "False" | "FALSE" => return Value::Bool(false),
        _ => {}
    }
    let digits = text.strip_prefix(['-', '+']).unwrap_or(text);
    if !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()) {
        if let Ok(i) = text.parse::<i64>() {
            return Value::from(i);
        }
        if let Ok(u) = text.parse::<u64>() {
            return Value::from(u);
        }
    }
    if let Some(hex) = text.strip_prefix("0x")
        && let Ok(u) = u64::from_str_radix(hex, 16)
    {
        return Value::from(u);
    }
    let looks_numeric = text
        .bytes()
        .next()
        .is_some_and(|b| b.is_ascii_digit() || b == b'-' || b == b'+' || b == b'.');
    if looks_numeric
        && let Ok(f) = text.parse::<f64>()
        && f.is_finite()
        && let Some(n) = serde_json::Number::from_f64(f)
    {
        return Value::Number(n);
    }
    Value::String(text.to_string())
}

/// A JSON value as a person would write it in YAML (`[0.5, -0.3, 0.9]`, `pick`).
pub fn json_to_display(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn conv(text: &str) -> serde_json::Value {
        let doc = format!("v: {text}");
        let arena = super::super::reader::Arena::new();
        let n = super::super::reader::read(&doc, &arena).unwrap();
        node_to_json(n.get("v").unwrap())
    }

    #[test]
    fn yaml_core_scalars() {
        assert_eq!(conv("1.5"), json!(1.5));
        assert_eq!(conv("\"1.5\""), json!("1.5"));
        assert_eq!(conv("-3"), json!(-3));
        assert_eq!(conv("true"), json!(true));
        assert_eq!(conv("yes"), json!("yes"));
        assert_eq!(conv("~"), json!(null));
        assert_eq!(conv("[0.5, -0.3, 0.9]"), json!([0.5, -0.3, 0.9]));
        assert_eq!(conv("{a: 1, b: [x]}"), json!({"a": 1, "b": ["x"]}));
        assert_eq!(conv("1e3"), json!(1000.0));
        assert_eq!(conv(".nan"), json!(".nan"));
    }
}
