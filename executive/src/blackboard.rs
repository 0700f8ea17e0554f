//! The typed blackboard: one slot per key, resolved when the tree is built.
//!
//! Keys are known statically (ports name them as `{key}`), so the builder gives every key of
//! every scope a slot index, and a subtree's remapped key is simply the parent's slot. At run
//! time a read is an index and a downcast: no hashing, no string compare, no locking.

use crate::value::Value;
use std::any::Any;

/// Index of a blackboard slot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SlotId(pub(crate) u32);

impl SlotId {
    /// The slot's index.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// What the log and the CLI show of a key.
#[derive(Clone, Debug)]
pub struct KeyInfo {
    /// Key name as written in the tree (`grasp` for `{grasp}`).
    pub name: String,
    /// Path of the tree instance that owns the key (`main`, `main/pick`).
    pub scope: String,
    /// Rust type of the values it holds (`any` when untyped).
    pub type_name: &'static str,
}

impl KeyInfo {
    /// `main/pick:grasp`-style name, unique in the tree.
    pub fn qualified(&self) -> String {
        format!("{}:{}", self.scope, self.name)
    }
}

/// Why a blackboard read failed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BlackboardError {
    /// Nothing has been written to the key yet.
    #[error("blackboard key `{key}` has no value yet")]
    Empty {
        /// The key.
        key: String,
    },
    /// The value has another type than the port expects (a bug in a node's port declaration).
    #[error("blackboard key `{key}` holds a {found}, the port expects a {expected}")]
    WrongType {
        /// The key.
        key: String,
        /// Type stored.
        found: &'static str,
        /// Type asked for.
        expected: &'static str,
    },
}

/// All slots of a built tree.
#[derive(Debug, Default)]
pub struct Blackboard {
    values: Vec<Option<Box<dyn Value>>>,
    keys: Vec<KeyInfo>,
}

impl Blackboard {
    pub(crate) fn add_slot(&mut self, key: KeyInfo) -> SlotId {
        let id = SlotId(self.values.len() as u32);
        self.values.push(None);
        self.keys.push(key);
        id
    }

    /// Number of slots.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// True when the tree uses no keys.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Key description of a slot.
    pub fn key(&self, slot: SlotId) -> &KeyInfo {
        &self.keys[slot.index()]
    }

    /// Finds a key by scope path and name.
    pub fn find(&self, scope: &str, name: &str) -> Option<SlotId> {
        self.keys
            .iter()
            .position(|k| k.scope == scope && k.name == name)
            .map(|i| SlotId(i as u32))
    }

    /// All keys with their slot ids.
    pub fn keys(&self) -> impl Iterator<Item = (SlotId, &KeyInfo)> {
        self.keys
            .iter()
            .enumerate()
            .map(|(i, k)| (SlotId(i as u32), k))
    }

    /// The value in a slot, if any.
    pub fn get(&self, slot: SlotId) -> Option<&dyn Value> {
        self.values[slot.index()].as_deref()
    }

    /// The value in a slot as a `T`.
    pub fn get_as<T: Any>(&self, slot: SlotId) -> Result<&T, BlackboardError> {
        let v = self.values[slot.index()]
            .as_deref()
            .ok_or_else(|| BlackboardError::Empty {
                key: self.keys[slot.index()].name.clone(),
            })?;
        v.as_any()
            .downcast_ref::<T>()
            .ok_or_else(|| BlackboardError::WrongType {
                key: self.keys[slot.index()].name.clone(),
                found: v.type_name(),
                expected: std::any::type_name::<T>(),
            })
    }

    /// Writes a `T`, reusing the slot's allocation when it already holds one.
    pub fn set_as<T: crate::value::PortValue>(&mut self, slot: SlotId, value: T) {
        let cell = &mut self.values[slot.index()];
        match cell {
            Some(b) if b.as_any().is::<T>() => {
                if let Some(v) = b.as_any_mut().downcast_mut::<T>() {
                    *v = value;
                }
            }
            _ => *cell = Some(Box::new(value)),
        }
    }

    /// Writes an already boxed value.
    pub fn set_boxed(&mut self, slot: SlotId, value: Box<dyn Value>) {
        self.values[slot.index()] = Some(value);
    }

    /// A JSON snapshot of every key that has a value, by qualified name.
    pub fn snapshot(&self) -> serde_json::Map<String, serde_json::Value> {
        self.keys
            .iter()
            .zip(&self.values)
            .filter_map(|(k, v)| v.as_ref().map(|v| (k.qualified(), v.to_json())))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(name: &str) -> KeyInfo {
        KeyInfo {
            name: name.into(),
            scope: "main".into(),
            type_name: "f64",
        }
    }

    #[test]
    fn typed_read_write_and_errors() {
        let mut bb = Blackboard::default();
        let x = bb.add_slot(key("x"));
        assert_eq!(
            bb.get_as::<f64>(x),
            Err(BlackboardError::Empty { key: "x".into() })
        );
        bb.set_as(x, 2.5f64);
        assert_eq!(bb.get_as::<f64>(x), Ok(&2.5));
        bb.set_as(x, 3.5f64);
        assert_eq!(bb.get_as::<f64>(x), Ok(&3.5));
        assert!(matches!(
            bb.get_as::<String>(x),
            Err(BlackboardError::WrongType { .. })
        ));
        assert_eq!(bb.find("main", "x"), Some(x));
        assert_eq!(bb.snapshot()["main:x"], serde_json::json!(3.5));
    }
}
