//! `rosie schema`: a JSON Schema of tree files generated from the node registry, so an editor
//! with yaml-language-server completes node kinds and ports and flags mistakes as you type.

use crate::nodes::SUBTREE;
use crate::ports::{Direction, PortKind};
use crate::registry::{Children, Registry};
use serde_json::{Map, Value, json};

/// The schema (JSON Schema draft-07, which yaml-language-server supports).
pub fn schema(registry: &Registry) -> Value {
    let mut defs = Map::new();
    let mut kinds = Map::new();
    let mut bare = Vec::new();
    for kind in registry.kinds() {
        let name = kind.name.to_string();
        let mut props = Map::new();
        props.insert(
            "name".into(),
            json!({"type": "string", "description": "A name for logs and node paths"}),
        );
        for g in ["_skip_if", "_success_if", "_failure_if", "_while"] {
            props.insert(g.into(), json!({"type": "string", "description": "Pre-condition expression over blackboard keys"}));
        }
        let mut required = Vec::new();
        for p in &kind.ports {
            let literal = if p.kind == PortKind::Expression {
                json!({"type": "string"})
            } else {
                (p.ty.schema)()
            };
            let value = if p.literal_only {
                literal
            } else if p.direction == Direction::Out {
                json!({"$ref": "#/definitions/key_ref"})
            } else {
                json!({"anyOf": [{"$ref": "#/definitions/key_ref"}, literal]})
            };
            let mut v = value.as_object().cloned().unwrap_or_default();
            let mut doc = format!(
                "{} ({}, {})",
                p.description,
                p.direction.as_str(),
                p.ty.name
            );
            if let Some(d) = &p.default {
                doc.push_str(&format!("; default {d}"));
            }
            v.insert("description".into(), Value::String(doc));
            if let Some(d) = &p.default {
                v.insert("default".into(), d.clone());
            }
            props.insert(p.name.into(), Value::Object(v));
            if p.required {
                required.push(p.name);
            }
        }
        let children = match kind.children {
            Children::None => None,
            Children::One => {
                props.insert("child".into(), json!({"$ref": "#/definitions/node"}));
                None
            }
            Children::Range { min, max } => {
                let mut arr = json!({"type": "array", "items": {"$ref": "#/definitions/node"}, "minItems": min});
                if let Some(m) = max {
                    arr["maxItems"] = json!(m);
                }
                props.insert("children".into(), arr.clone());
                Some(arr)
            }
        };
        let mut body = json!({
            "type": "object",
            "description": kind.description,
            "properties": props,
            "additionalProperties": name == SUBTREE,
        });
        if !required.is_empty() {
            body["required"] = json!(required);
        }
        let mut forms = vec![body];
        if let Some(arr) = children {
            forms.push(arr);
        }
        if required.is_empty() && kind.children != Children::One {
            forms.push(json!({"type": "null"}));
            if kind.children == Children::None {
                bare.push(name.clone());
            }
        }
        defs.insert(
            format!("kind_{name}"),
            json!({"description": kind.description, "anyOf": forms}),
        );
        kinds.insert(
            name.clone(),
            json!({"$ref": format!("#/definitions/kind_{name}"), "description": kind.description}),
        );
    }
    defs.insert(
        "key_ref".into(),
        json!({
            "description": "A blackboard key: \"{key}\"",
            "anyOf": [
                {"type": "string", "pattern": "^\\{[A-Za-z_@][A-Za-z0-9_.]*\\}$"},
                {"type": "object", "minProperties": 1, "maxProperties": 1, "additionalProperties": {"type": "null"}}
            ]
        }),
    );
    defs.insert(
        "node".into(),
        json!({
            "anyOf": [
                {"type": "string", "enum": bare, "description": "A node without ports"},
                {"type": "object", "minProperties": 1, "maxProperties": 1, "properties": kinds, "additionalProperties": false}
            ]
        }),
    );
    defs.insert(
        "tree".into(),
        json!({
            "type": "object",
            "properties": {
                "description": {"type": "string"},
                "blackboard": {"type": "object", "description": "Initial values of this tree's keys"},
                "root": {"$ref": "#/definitions/node"}
            },
            "required": ["root"],
            "additionalProperties": false
        }),
    );
    json!({
        "$schema": "http://json-schema.org/draft-07/schema#",
        "title": "rosie behaviour-tree file",
        "type": "object",
        "properties": {
            "include": {
                "description": "Other tree files, relative to this one",
                "anyOf": [{"type": "string"}, {"type": "array", "items": {"type": "string"}}]
            },
            "main": {"type": "string", "description": "The tree `rosie run` starts"},
            "trees": {"type": "object", "additionalProperties": {"$ref": "#/definitions/tree"}}
        },
        "additionalProperties": false,
        "definitions": defs
    })
}
