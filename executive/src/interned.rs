//! Interned names: file names, node kinds and port names, stored once per process.
//!
//! Every node, port and value of a loaded tree carries a location, and every node a kind and its
//! ports a name; diagnostics, node infos and blackboard readers copy them. As `Arc<str>` each copy
//! was an atomic reference-count update (and each drop another), and a 1000-node load spent more
//! time counting references than checking ports. These names now live in one process-wide table:
//! a file name is an index into it ([`FileName`], so a location is plain integers), a kind or port
//! name a `&'static str` ([`intern`]). The vocabulary is small and repeats (the same few kinds,
//! ports and files in every load), and a name is stored once however often it is loaded, so the
//! table holds the distinct names the process ever read: a few kilobytes, never freed.

use rustc_hash::FxHashMap;
use std::cmp::Ordering;
use std::fmt;
use std::sync::{LazyLock, RwLock};

/// A file name, interned (see the module docs). Compares and orders by the name.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct FileName(u32);

struct Table {
    names: Vec<&'static str>,
    ids: FxHashMap<&'static str, u32>,
}

static TABLE: LazyLock<RwLock<Table>> = LazyLock::new(|| {
    RwLock::new(Table {
        names: vec![""],
        ids: FxHashMap::from_iter([("", 0)]),
    })
});

/// The table's id of `name`, adding it the first time.
fn id_of(name: &str) -> u32 {
    if let Some(&id) = read_table().ids.get(name) {
        return id;
    }
    let mut table = TABLE.write().unwrap_or_else(|e| e.into_inner());
    if let Some(&id) = table.ids.get(name) {
        return id;
    }
    // Leaked on purpose: names live as long as the process (see the module docs).
    let name: &'static str = Box::leak(name.to_owned().into_boxed_str());
    let id = u32::try_from(table.names.len()).expect("fewer than 2^32 distinct names");
    table.names.push(name);
    table.ids.insert(name, id);
    id
}

/// `name`, stored once for the whole process (see the module docs). Callers that intern many
/// names keep a local set of what they already have, so the table's lock is taken once per
/// distinct name, not per occurrence.
pub fn intern(name: &str) -> &'static str {
    let id = id_of(name);
    read_table().names[id as usize]
}

impl FileName {
    /// The name's id, adding it to the table the first time.
    pub fn intern(name: &str) -> FileName {
        FileName(id_of(name))
    }

    /// The name as it was given.
    pub fn as_str(self) -> &'static str {
        read_table().names[self.0 as usize]
    }
}

fn read_table() -> std::sync::RwLockReadGuard<'static, Table> {
    // A panic while holding the lock cannot leave the table half-written (push, then insert
    // of a name that is already complete), so a poisoned lock is still a good table.
    TABLE.read().unwrap_or_else(|e| e.into_inner())
}

impl Default for FileName {
    /// The empty name.
    fn default() -> FileName {
        FileName(0)
    }
}

impl From<&str> for FileName {
    fn from(name: &str) -> FileName {
        FileName::intern(name)
    }
}

impl PartialOrd for FileName {
    fn partial_cmp(&self, other: &FileName) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for FileName {
    fn cmp(&self, other: &FileName) -> Ordering {
        if self.0 == other.0 {
            Ordering::Equal
        } else {
            self.as_str().cmp(other.as_str())
        }
    }
}

impl fmt::Display for FileName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl fmt::Debug for FileName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self.as_str(), f)
    }
}

#[cfg(test)]
mod tests {
    use super::{FileName, intern};

    #[test]
    fn a_name_is_stored_once() {
        let a = intern(&String::from("approach_interned_once"));
        let b = intern("approach_interned_once");
        assert!(std::ptr::eq(a, b));
        assert_eq!(FileName::intern(a).as_str().as_ptr(), a.as_ptr());
    }

    #[test]
    fn same_name_same_id_and_ordered_by_name() {
        let a = FileName::intern("trees/b_first_interned.yaml");
        let b = FileName::intern("trees/a_second_interned.yaml");
        assert_eq!(a, FileName::from("trees/b_first_interned.yaml"));
        assert_ne!(a, b);
        assert_eq!(a.as_str(), "trees/b_first_interned.yaml");
        assert!(b < a, "ordered by name, not by interning order");
        assert_eq!(FileName::default().as_str(), "");
        assert_eq!(format!("{a}"), "trees/b_first_interned.yaml");
    }
}
