//! How a channel's messages become bytes: JSON with a JSON Schema for our own types, protobuf for
//! Foxglove's well-known ones.
//!
//! Foxglove's panels read both: Raw Messages and Plot take any JSON whose schema names its fields;
//! the 3-D panel needs the well-known `foxglove.*` protobuf schemas (`PointCloud`, `SceneUpdate`,
//! `FrameTransform`), and the Log panel `foxglove.Log`.

use std::borrow::Cow;
use std::marker::PhantomData;

use serde::Serialize;

/// A channel's schema as the file records it.
#[derive(Debug, Clone)]
pub struct Schema {
    /// Schema name (`foxglove.PointCloud`, `rosie.Transition`).
    pub name: String,
    /// Schema encoding (`protobuf`, `jsonschema`).
    pub encoding: &'static str,
    /// The schema itself (a `FileDescriptorSet`, or a JSON Schema document).
    pub data: Cow<'static, [u8]>,
    /// The messages' encoding (`protobuf`, `json`).
    pub message_encoding: &'static str,
}

impl Schema {
    /// A JSON channel's schema from a JSON Schema document.
    pub fn json(name: &str, schema: &serde_json::Value) -> Self {
        Self {
            name: name.to_string(),
            encoding: "jsonschema",
            data: Cow::Owned(schema.to_string().into_bytes()),
            message_encoding: "json",
        }
    }
}

/// A message encoding: the item a channel carries and how the writer thread turns it into bytes.
pub trait Encoding: 'static {
    /// What a publisher hands the channel.
    type Item: Send + 'static;
    /// Append the item's bytes to `out` (on the writer thread).
    fn encode(item: &Self::Item, out: &mut Vec<u8>);
}

/// JSON of any serialisable type (the channel's schema is given when it is made).
pub struct Json<T>(PhantomData<fn(T)>);

impl<T: Serialize + Send + 'static> Encoding for Json<T> {
    type Item = T;
    fn encode(item: &T, out: &mut Vec<u8>) {
        // Serialising into a Vec fails only for a map with non-string keys or a failing
        // `Serialize` impl; the message is then recorded as what went wrong.
        if let Err(e) = serde_json::to_writer(&mut *out, item) {
            out.clear();
            let _ = serde_json::to_writer(
                &mut *out,
                &serde_json::json!({ "encoding_error": e.to_string() }),
            );
        }
    }
}

/// One of Foxglove's well-known protobuf messages (`foxglove::messages::*`).
pub struct Protobuf<M>(PhantomData<fn(M)>);

impl<M: foxglove::Encode + Send + 'static> Encoding for Protobuf<M> {
    type Item = M;
    fn encode(item: &M, out: &mut Vec<u8>) {
        // prost's encoder fails only when the buffer cannot grow, which a Vec always can.
        if item.encode(out).is_err() {
            out.clear();
        }
    }
}

impl<M: foxglove::Encode> Protobuf<M> {
    /// The message type's schema, as Foxglove names it.
    pub fn schema() -> Schema {
        match M::get_schema() {
            Some(s) => Schema {
                name: s.name,
                encoding: "protobuf",
                data: s.data,
                message_encoding: "protobuf",
            },
            None => Schema {
                name: std::any::type_name::<M>().to_string(),
                encoding: "",
                data: Cow::Borrowed(&[]),
                message_encoding: "protobuf",
            },
        }
    }
}
