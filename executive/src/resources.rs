//! Typed resources a build hands to node factories: the robot a skill drives, a model it needs.
//!
//! The engine knows nothing of robots, so it carries them as opaque values keyed by type: the
//! program that builds a tree adds an `Arc<T>` ([`BuildOptions::resource`]), and a node's
//! factory asks for it by type ([`NodeConfig::resource`]). Registration stays robot-free —
//! `rosie schema` and `rosie validate` never build a node, so they need no robot — and a tree
//! whose node needs a resource the build was not given fails at load with an error naming the
//! node and the type, before anything runs.
//!
//! [`BuildOptions::resource`]: crate::BuildOptions::resource
//! [`NodeConfig::resource`]: crate::NodeConfig::resource

use rustc_hash::FxHashMap;
use std::any::{Any, TypeId};
use std::sync::Arc;

/// A set of shared values, at most one per type.
#[derive(Clone, Default)]
pub struct Resources {
    by_type: FxHashMap<TypeId, Arc<dyn Any + Send + Sync>>,
}

impl Resources {
    /// An empty set.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds `value`, replacing an earlier value of the same type.
    pub fn insert<T: Any + Send + Sync>(&mut self, value: Arc<T>) {
        self.by_type.insert(TypeId::of::<T>(), value);
    }

    /// The value of type `T`, if one was added.
    pub fn get<T: Any + Send + Sync>(&self) -> Option<Arc<T>> {
        let value = self.by_type.get(&TypeId::of::<T>())?.clone();
        value.downcast::<T>().ok()
    }

    /// How many values there are.
    pub fn len(&self) -> usize {
        self.by_type.len()
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.by_type.is_empty()
    }
}

impl std::fmt::Debug for Resources {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Resources")
            .field("count", &self.by_type.len())
            .finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_value_is_found_by_its_type_only() {
        let mut r = Resources::new();
        r.insert(Arc::new(7u32));
        r.insert(Arc::new(String::from("arm")));
        assert_eq!(r.get::<u32>().as_deref(), Some(&7));
        assert_eq!(
            r.get::<String>().as_deref().map(String::as_str),
            Some("arm")
        );
        assert!(r.get::<u64>().is_none());
        r.insert(Arc::new(8u32));
        assert_eq!((r.get::<u32>().as_deref(), r.len()), (Some(&8), 2));
    }
}
