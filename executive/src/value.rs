//! Type-erased blackboard values.
//!
//! The blackboard is typed: every key holds values of exactly one Rust type, checked when the tree
//! is loaded. At run time a value is a `Box<dyn Value>` that a typed port downcasts without
//! copying, and that the mission log serialises without knowing the type.

use rosie_yaml::YamlValue;
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::any::{Any, TypeId};
use std::fmt::Debug;

/// What a type needs to travel through ports and the blackboard: it can be cloned, printed,
/// serialised for the log and deserialised from a YAML literal.
pub trait PortValue: Clone + Debug + Serialize + DeserializeOwned + Send + Sync + 'static {}
impl<T: Clone + Debug + Serialize + DeserializeOwned + Send + Sync + 'static> PortValue for T {}

/// A blackboard value whose type is known only at run time.
pub trait Value: Send + Sync + Debug {
    /// For downcasting to the concrete type.
    fn as_any(&self) -> &dyn Any;
    /// For overwriting in place without a new allocation.
    fn as_any_mut(&mut self) -> &mut dyn Any;
    /// The value as JSON, for logs, expressions and `rosie run` output.
    fn to_json(&self) -> serde_json::Value;
    /// A boxed copy.
    fn clone_box(&self) -> Box<dyn Value>;
    /// The Rust type's name, for error messages.
    fn type_name(&self) -> &'static str;
}

impl<T: PortValue> Value for T {
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
    fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(self).unwrap_or_else(|e| serde_json::Value::String(format!("<{e}>")))
    }
    fn clone_box(&self) -> Box<dyn Value> {
        Box::new(self.clone())
    }
    fn type_name(&self) -> &'static str {
        std::any::type_name::<T>()
    }
}

impl Clone for Box<dyn Value> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// Converts a literal into a boxed value of one type; the error names the innermost node.
pub type ParseFn = fn(&YamlValue) -> Result<Box<dyn Value>, rosie_yaml::Error>;

/// Everything the loader knows about a port's type: its identity, its name, how to convert a
/// literal into it, and a JSON Schema for editors.
#[derive(Clone, Debug)]
pub struct TypeInfo {
    /// `None` for "any type": the port adapts to the key it is connected to.
    pub id: Option<TypeId>,
    /// Rust type name (shortened for messages).
    pub name: &'static str,
    /// Literal conversion.
    pub parse: ParseFn,
    /// JSON Schema of a literal of this type (`{}` when unknown), made on demand: the loader
    /// copies type information for every key and must not copy schemas with it.
    pub schema: fn() -> serde_json::Value,
}

fn parse_as<T: PortValue>(v: &YamlValue) -> Result<Box<dyn Value>, rosie_yaml::Error> {
    rosie_yaml::from_value::<T>(v).map(|t| Box::new(t) as Box<dyn Value>)
}

/// An untyped key holds JSON, read by the core schema.
fn parse_any(v: &YamlValue) -> Result<Box<dyn Value>, rosie_yaml::Error> {
    Ok(Box::new(v.to_json()))
}

impl TypeInfo {
    /// Type information for `T`, with a schema for the common primitive types.
    pub fn of<T: PortValue>() -> TypeInfo {
        TypeInfo {
            id: Some(TypeId::of::<T>()),
            name: short_type_name(std::any::type_name::<T>()),
            parse: parse_as::<T>,
            schema: default_schema::<T>,
        }
    }

    /// A port that accepts any value (stored as JSON unless its key has a concrete type).
    pub fn any() -> TypeInfo {
        TypeInfo {
            id: None,
            name: "any",
            parse: parse_any,
            schema: || serde_json::json!({}),
        }
    }

    /// Same type?
    pub fn same(&self, other: &TypeInfo) -> bool {
        self.id == other.id
    }
}

/// `alloc::vec::Vec<f64>` -> `Vec<f64>`: drops module paths for readable messages.
pub fn short_type_name(full: &'static str) -> &'static str {
    // Only the outermost path is trimmed; generic arguments keep their paths, which is rare in
    // port types and still readable.
    match full.find('<') {
        Some(lt) => {
            let head = &full[..lt];
            match head.rfind("::") {
                Some(i) => &full[i + 2..],
                None => full,
            }
        }
        None => match full.rfind("::") {
            Some(i) => &full[i + 2..],
            None => full,
        },
    }
}

fn default_schema<T: 'static>() -> serde_json::Value {
    use serde_json::json;
    let t = TypeId::of::<T>();
    let number = json!({"type": "number"});
    let integer = json!({"type": "integer"});
    if t == TypeId::of::<f64>() || t == TypeId::of::<f32>() {
        number
    } else if [
        TypeId::of::<i64>(),
        TypeId::of::<i32>(),
        TypeId::of::<i16>(),
        TypeId::of::<i8>(),
    ]
    .contains(&t)
    {
        integer
    } else if [
        TypeId::of::<u64>(),
        TypeId::of::<u32>(),
        TypeId::of::<u16>(),
        TypeId::of::<u8>(),
        TypeId::of::<usize>(),
    ]
    .contains(&t)
    {
        json!({"type": "integer", "minimum": 0})
    } else if t == TypeId::of::<crate::count::Count>() {
        json!({"type": "integer", "minimum": -1})
    } else if t == TypeId::of::<bool>() {
        json!({"type": "boolean"})
    } else if t == TypeId::of::<String>() {
        json!({"type": "string"})
    } else if t == TypeId::of::<Vec<f64>>() {
        json!({"type": "array", "items": number})
    } else if t == TypeId::of::<[f64; 3]>() {
        json!({"type": "array", "items": number, "minItems": 3, "maxItems": 3})
    } else if t == TypeId::of::<Vec<String>>() {
        json!({"type": "array", "items": {"type": "string"}})
    } else {
        json!({})
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literal_conversion_reports_the_expected_type() {
        let info = TypeInfo::of::<[f64; 3]>();
        let lit = |j| YamlValue::from_json(&j);
        let ok = (info.parse)(&lit(serde_json::json!([0.5, -0.3, 0.9]))).unwrap();
        assert_eq!(
            ok.as_any().downcast_ref::<[f64; 3]>(),
            Some(&[0.5, -0.3, 0.9])
        );
        let err = (info.parse)(&lit(serde_json::json!([0.5, "x", 0.9]))).unwrap_err();
        assert!(err.message.contains("expected f64"), "{err}");
    }

    #[test]
    fn short_names_are_readable() {
        assert_eq!(short_type_name("alloc::string::String"), "String");
        assert_eq!(short_type_name("alloc::vec::Vec<f64>"), "Vec<f64>");
        assert_eq!(short_type_name("f64"), "f64");
    }
}
