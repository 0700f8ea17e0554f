//! serde for [`YamlValue`]: any Rust type from a literal, the core schema applied as the target
//! type asks, and errors at the innermost node.
//!
//! The target type decides what a plain scalar is: a `String` gets the text as written (`1.50`
//! stays `1.50`), an `f64` gets the number (`.inf` included), a `bool` gets `true`/`false` and a
//! clear word for YAML 1.1's `yes`/`no`/`on`/`off`. Self-describing targets (`serde_json::Value`,
//! untagged enums) get the core schema's reading.

use crate::error::Error;
use crate::schema::{Resolved, is_yaml11_bool};
use crate::value::{YamlNode, YamlValue};
use serde::de::{
    self, DeserializeOwned, DeserializeSeed, EnumAccess, IntoDeserializer, MapAccess, SeqAccess,
    VariantAccess, Visitor,
};

impl Error {
    fn or_at(mut self, v: &YamlValue) -> Error {
        if self.line == 0 {
            self.line = v.line;
            self.column = v.column;
        }
        self
    }
}

/// Converts a value into `T`.
pub fn from_value<T: DeserializeOwned>(v: &YamlValue) -> Result<T, Error> {
    T::deserialize(v).map_err(|e: Error| e.or_at(v))
}

type Res<T> = std::result::Result<T, Error>;

impl<'de> de::Deserializer<'de> for &'de YamlValue {
    type Error = Error;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Res<V::Value> {
        let r = match &self.node {
            YamlNode::Scalar { text, plain: false } => visitor.visit_borrowed_str(text),
            YamlNode::Scalar { text, plain: true } => match crate::schema::resolve(text) {
                Resolved::Null => visitor.visit_unit(),
                Resolved::Bool(b) => visitor.visit_bool(b),
                Resolved::Int(i) => {
                    if let Ok(i) = i64::try_from(i) {
                        visitor.visit_i64(i)
                    } else if let Ok(u) = u64::try_from(i) {
                        visitor.visit_u64(u)
                    } else {
                        visitor.visit_i128(i)
                    }
                }
                Resolved::Float(f) => visitor.visit_f64(f),
                Resolved::Str(s) => visitor.visit_borrowed_str(s),
            },
            YamlNode::Seq(items) => {
                let mut access = Items(items.iter());
                visitor.visit_seq(&mut access).and_then(|v| {
                    let left = access.0.len();
                    match left {
                        0 => Ok(v),
                        _ => Err(de::Error::custom(format!(
                            "{} items, {left} more than expected",
                            items.len()
                        ))),
                    }
                })
            }
            YamlNode::Map(entries) => {
                let mut access = Entries {
                    iter: entries.iter(),
                    value: None,
                };
                visitor.visit_map(&mut access).and_then(|v| {
                    let left = access.iter.len();
                    match left {
                        0 => Ok(v),
                        _ => Err(de::Error::custom(format!(
                            "{} entries, {left} more than expected",
                            entries.len()
                        ))),
                    }
                })
            }
        };
        r.map_err(|e: Error| e.or_at(self))
    }

    fn deserialize_bool<V: Visitor<'de>>(self, visitor: V) -> Res<V::Value> {
        if let YamlNode::Scalar { text, plain: true } = &self.node
            && is_yaml11_bool(text)
        {
            return Err(Error {
                message: format!(
                    "`{text}` is text in YAML 1.2, not a boolean (YAML 1.1 read it as one): \
                     write `true` or `false`"
                ),
                line: self.line,
                column: self.column,
            });
        }
        self.deserialize_any(visitor)
    }

    fn deserialize_f32<V: Visitor<'de>>(self, visitor: V) -> Res<V::Value> {
        self.deserialize_f64(visitor)
    }

    fn deserialize_f64<V: Visitor<'de>>(self, visitor: V) -> Res<V::Value> {
        if let Some(Resolved::Int(i)) = self.resolved() {
            return visitor
                .visit_f64(i as f64)
                .map_err(|e: Error| e.or_at(self));
        }
        self.deserialize_any(visitor)
    }

    fn deserialize_str<V: Visitor<'de>>(self, visitor: V) -> Res<V::Value> {
        match &self.node {
            YamlNode::Scalar { text, .. } => visitor
                .visit_borrowed_str(text)
                .map_err(|e: Error| e.or_at(self)),
            _ => self.deserialize_any(visitor),
        }
    }

    fn deserialize_string<V: Visitor<'de>>(self, visitor: V) -> Res<V::Value> {
        self.deserialize_str(visitor)
    }

    fn deserialize_char<V: Visitor<'de>>(self, visitor: V) -> Res<V::Value> {
        self.deserialize_str(visitor)
    }

    fn deserialize_identifier<V: Visitor<'de>>(self, visitor: V) -> Res<V::Value> {
        self.deserialize_str(visitor)
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Res<V::Value> {
        match self.resolved() {
            Some(Resolved::Null) => visitor.visit_none(),
            _ => visitor.visit_some(self),
        }
        .map_err(|e: Error| e.or_at(self))
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> Res<V::Value> {
        visitor
            .visit_newtype_struct(self)
            .map_err(|e: Error| e.or_at(self))
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _variants: &'static [&'static str],
        visitor: V,
    ) -> Res<V::Value> {
        match &self.node {
            YamlNode::Scalar { text, .. } => visitor
                .visit_enum(text.as_str().into_deserializer())
                .map_err(|e: Error| e.or_at(self)),
            YamlNode::Map(entries) if entries.len() == 1 => visitor
                .visit_enum(Variant {
                    key: &entries[0].0,
                    value: &entries[0].1,
                })
                .map_err(|e: Error| e.or_at(self)),
            _ => Err(Error {
                message: "expected a variant: a name, or a mapping with one key".into(),
                line: self.line,
                column: self.column,
            }),
        }
    }

    fn deserialize_ignored_any<V: Visitor<'de>>(self, visitor: V) -> Res<V::Value> {
        visitor.visit_unit()
    }

    serde::forward_to_deserialize_any! {
        i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 bytes byte_buf unit unit_struct seq tuple
        tuple_struct map struct
    }
}

struct Items<'de>(std::slice::Iter<'de, YamlValue>);

impl<'de> SeqAccess<'de> for Items<'de> {
    type Error = Error;

    fn next_element_seed<T: DeserializeSeed<'de>>(&mut self, seed: T) -> Res<Option<T::Value>> {
        match self.0.next() {
            Some(v) => seed.deserialize(v).map(Some).map_err(|e: Error| e.or_at(v)),
            None => Ok(None),
        }
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.0.len())
    }
}

struct Entries<'de> {
    iter: std::slice::Iter<'de, (YamlValue, YamlValue)>,
    value: Option<&'de YamlValue>,
}

impl<'de> MapAccess<'de> for Entries<'de> {
    type Error = Error;

    fn next_key_seed<K: DeserializeSeed<'de>>(&mut self, seed: K) -> Res<Option<K::Value>> {
        match self.iter.next() {
            Some((k, v)) => {
                self.value = Some(v);
                seed.deserialize(k).map(Some).map_err(|e: Error| e.or_at(k))
            }
            None => Ok(None),
        }
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Res<V::Value> {
        match self.value.take() {
            Some(v) => seed.deserialize(v).map_err(|e: Error| e.or_at(v)),
            None => Err(de::Error::custom("a value was asked for before its key")),
        }
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.iter.len())
    }
}

struct Variant<'de> {
    key: &'de YamlValue,
    value: &'de YamlValue,
}

impl<'de> EnumAccess<'de> for Variant<'de> {
    type Error = Error;
    type Variant = &'de YamlValue;

    fn variant_seed<V: DeserializeSeed<'de>>(self, seed: V) -> Res<(V::Value, Self::Variant)> {
        let v = seed
            .deserialize(self.key)
            .map_err(|e: Error| e.or_at(self.key))?;
        Ok((v, self.value))
    }
}

impl<'de> VariantAccess<'de> for &'de YamlValue {
    type Error = Error;

    fn unit_variant(self) -> Res<()> {
        match self.resolved() {
            Some(Resolved::Null) => Ok(()),
            _ => Err(Error {
                message: "this variant takes no value".into(),
                line: self.line,
                column: self.column,
            }),
        }
    }

    fn newtype_variant_seed<T: DeserializeSeed<'de>>(self, seed: T) -> Res<T::Value> {
        seed.deserialize(self).map_err(|e: Error| e.or_at(self))
    }

    fn tuple_variant<V: Visitor<'de>>(self, _len: usize, visitor: V) -> Res<V::Value> {
        de::Deserializer::deserialize_seq(self, visitor)
    }

    fn struct_variant<V: Visitor<'de>>(
        self,
        _fields: &'static [&'static str],
        visitor: V,
    ) -> Res<V::Value> {
        de::Deserializer::deserialize_map(self, visitor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Limits, from_str};
    use serde::Deserialize;

    #[derive(Debug, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct Scene {
        name: String,
        objects: Vec<Object>,
        #[serde(default)]
        seed: Option<u64>,
    }

    #[derive(Debug, Deserialize, PartialEq)]
    #[serde(rename_all = "snake_case")]
    enum Shape {
        Box { size: [f64; 3] },
        Sphere(f64),
        Point,
    }

    #[derive(Debug, Deserialize, PartialEq)]
    struct Object {
        shape: Shape,
        at: [f64; 3],
    }

    #[test]
    fn scenes_deserialize_with_merge_keys() {
        let text = "name: 1.50\nobjects:\n  - &o {shape: point, at: [0, 0, .5]}\n  - {<<: *o, shape: {sphere: 2}}\n  - {shape: {box: {size: [1, 2, 3]}}, at: [1, 1, 1]}\n";
        let s: Scene = from_str(text, &Limits::default()).unwrap();
        assert_eq!(s.name, "1.50");
        assert_eq!(s.objects[1].shape, Shape::Sphere(2.0));
        assert_eq!(s.objects[1].at, [0.0, 0.0, 0.5]);
        assert_eq!(
            s.objects[2].shape,
            Shape::Box {
                size: [1.0, 2.0, 3.0]
            }
        );
        assert_eq!(s.seed, None);
    }

    #[test]
    fn errors_point_at_the_innermost_node() {
        let text = "name: x\nobjects:\n  - {shape: point, at: [0, zero, 1]}\n";
        let e = from_str::<Scene>(text, &Limits::default()).unwrap_err();
        assert_eq!((e.line, e.column), (3, 28), "{e}");
        assert!(e.message.contains("expected f64"), "{e}");
        let e = from_str::<Scene>("name: x\nobject: []\n", &Limits::default()).unwrap_err();
        assert_eq!((e.line, e.column), (2, 1), "{e}");
    }

    #[test]
    fn core_schema_by_target_type() {
        let v = |t: &str| YamlValue::plain(t);
        assert_eq!(from_value::<f64>(&v(".inf")), Ok(f64::INFINITY));
        assert!(from_value::<f64>(&v(".nan")).unwrap().is_nan());
        assert_eq!(from_value::<f64>(&v("3")), Ok(3.0));
        assert_eq!(from_value::<u32>(&v("0o17")), Ok(15));
        assert_eq!(from_value::<i64>(&v("0x10")), Ok(16));
        assert_eq!(from_value::<String>(&v("1.50")), Ok("1.50".into()));
        assert_eq!(from_value::<bool>(&v("true")), Ok(true));
        let e = from_value::<bool>(&v("yes")).unwrap_err();
        assert!(e.message.contains("`yes` is text in YAML 1.2"), "{e}");
        let e = from_value::<bool>(&v("maybe")).unwrap_err();
        assert!(e.message.contains("expected a boolean"), "{e}");
        assert_eq!(from_value::<Option<u8>>(&v("~")), Ok(None));
        assert!(from_value::<u8>(&v("300")).is_err());
        assert!(from_value::<u64>(&v("-5")).is_err());
        assert_eq!(
            from_value::<serde_json::Value>(&v("0x1f")),
            Ok(serde_json::json!(31))
        );
        assert!(from_value::<u64>(&YamlValue::text("5")).is_err());
        let four = YamlValue::from_json(&serde_json::json!([1, 2, 3, 4]));
        let e = from_value::<[f64; 3]>(&four).unwrap_err();
        assert!(e.message.contains("4 items, 1 more than expected"), "{e}");
        assert!(from_value::<(f64, f64)>(&four).is_err());
        assert_eq!(from_value::<Vec<f64>>(&four).map(|v| v.len()), Ok(4));
    }
}
