//! The tree's channels in a mission log: its structure once, then every status transition,
//! blackboard write and notice, and the outcome — JSON with a JSON Schema per channel, so
//! Foxglove's Raw Messages and Plot panels and `rosie log` read them without plugins.

use std::sync::Arc;
use std::time::Duration;

use rosie_record::{Channel, Json, RecordError, Recorder, Schema};
use serde::Serialize;

use crate::value::Value;
use serde_json::json;

use crate::observer::{Notice, Observer, TransitionBatch, Write};
use crate::status::Status;
use crate::tree_info::{NodeInfo, TreeInfo};

/// Topic of the tree's structure (one message, at the start).
pub const STRUCTURE: &str = "/tree/structure";
/// Topic of the status transitions.
pub const TRANSITIONS: &str = "/tree/transitions";
/// Topic of the blackboard writes.
pub const WRITES: &str = "/tree/writes";
/// Topic of the notices (node errors, halt timeouts).
pub const NOTICES: &str = "/tree/notices";
/// Topic of the outcome (one message, at the end).
pub const OUTCOME: &str = "/tree/outcome";

/// One node of `/tree/structure`.
#[derive(Debug, Clone, Serialize)]
pub struct NodeRecord {
    /// Pre-order id (what transitions name).
    pub id: usize,
    /// Parent's id.
    pub parent: Option<usize>,
    /// Path in the tree.
    pub path: String,
    /// Node kind.
    pub kind: &'static str,
    /// `action`, `condition`, `control`, ...
    pub category: &'static str,
    /// The `name:` given in YAML.
    pub name: Option<String>,
    /// Ports as written.
    pub ports: String,
    /// Where the node is written (`file:line:column`).
    pub location: String,
    /// A test double replaced it.
    pub double: bool,
}

/// `/tree/structure`.
#[derive(Debug, Clone, Serialize)]
pub struct StructureRecord {
    /// The tree's name.
    pub tree: String,
    /// Every node, by id.
    pub nodes: Vec<NodeRecord>,
}

/// `/tree/transitions`.
#[derive(Debug, Clone, Serialize)]
pub struct TransitionRecord {
    /// Node id.
    pub node: usize,
    /// Node path.
    pub path: Arc<str>,
    /// Status before.
    pub from: Status,
    /// Status after.
    pub to: Status,
}

/// `/tree/writes`.
#[derive(Debug, Clone, Serialize)]
pub struct WriteRecord {
    /// `scope:key`.
    pub key: String,
    /// The value's Rust type.
    pub r#type: &'static str,
    /// Path of the node that wrote it (`None` for inputs set from outside).
    pub node: Option<Arc<str>>,
    /// The value, copied on the tick and turned into JSON on the log's writer thread.
    #[serde(serialize_with = "value_as_json")]
    pub value: Box<dyn Value>,
}

// `serialize_with` hands the field itself, a `&Box`.
#[allow(clippy::borrowed_box)]
fn value_as_json<S: serde::Serializer>(v: &Box<dyn Value>, s: S) -> Result<S::Ok, S::Error> {
    v.to_json().serialize(s)
}

/// `/tree/notices`.
#[derive(Debug, Clone, Serialize)]
pub struct NoticeRecord {
    /// `error` or `halt_timeout`.
    pub kind: &'static str,
    /// Node path.
    pub path: String,
    /// What happened.
    pub message: String,
}

/// `/tree/outcome`.
#[derive(Debug, Clone, Serialize)]
pub struct OutcomeRecord {
    /// The root's final status.
    pub status: Status,
    /// Run-clock time of the end (s).
    pub time_s: f64,
}

fn node_record(n: &NodeInfo) -> NodeRecord {
    NodeRecord {
        id: n.id.index(),
        parent: n.parent.map(|p| p.index()),
        path: n.path().to_string(),
        kind: n.kind,
        category: n.category.as_str(),
        name: n.name().map(str::to_string),
        ports: n.ports().to_string(),
        location: n.location.to_string(),
        double: n.double,
    }
}

fn status_schema() -> serde_json::Value {
    json!({ "type": "string", "enum": ["idle", "running", "success", "failure", "skipped"] })
}

/// The observer that records the tree.
pub struct TreeRecording {
    structure: Channel<Json<StructureRecord>>,
    transitions: Channel<Json<TransitionRecord>>,
    writes: Channel<Json<WriteRecord>>,
    notices: Channel<Json<NoticeRecord>>,
    outcome: Channel<Json<OutcomeRecord>>,
    /// Paths by node id, filled at the start (a transition shares its node's path).
    paths: Vec<Arc<str>>,
}

impl TreeRecording {
    /// The tree's channels on `recorder`.
    pub fn new(recorder: &Recorder) -> Result<Self, RecordError> {
        let structure = recorder.channel(
            STRUCTURE,
            Schema::json(
                "rosie.TreeStructure",
                &json!({
                    "type": "object",
                    "properties": {
                        "tree": { "type": "string" },
                        "nodes": { "type": "array", "items": {
                            "type": "object",
                            "properties": {
                                "id": { "type": "integer" },
                                "parent": { "type": ["integer", "null"] },
                                "path": { "type": "string" },
                                "kind": { "type": "string" },
                                "category": { "type": "string" },
                                "name": { "type": ["string", "null"] },
                                "ports": { "type": "string" },
                                "location": { "type": "string" },
                                "double": { "type": "boolean" }
                            }
                        }}
                    }
                }),
            ),
        )?;
        let transitions = recorder.channel(
            TRANSITIONS,
            Schema::json(
                "rosie.Transition",
                &json!({
                    "type": "object",
                    "properties": {
                        "node": { "type": "integer" },
                        "path": { "type": "string" },
                        "from": status_schema(),
                        "to": status_schema()
                    }
                }),
            ),
        )?;
        let writes = recorder.channel(
            WRITES,
            Schema::json(
                "rosie.BlackboardWrite",
                &json!({
                    "type": "object",
                    "properties": {
                        "key": { "type": "string" },
                        "type": { "type": "string" },
                        "node": { "type": ["string", "null"] },
                        "value": {}
                    }
                }),
            ),
        )?;
        let notices = recorder.channel(
            NOTICES,
            Schema::json(
                "rosie.Notice",
                &json!({
                    "type": "object",
                    "properties": {
                        "kind": { "type": "string", "enum": ["error", "halt_timeout"] },
                        "path": { "type": "string" },
                        "message": { "type": "string" }
                    }
                }),
            ),
        )?;
        let outcome = recorder.channel(
            OUTCOME,
            Schema::json(
                "rosie.Outcome",
                &json!({
                    "type": "object",
                    "properties": { "status": status_schema(), "time_s": { "type": "number" } }
                }),
            ),
        )?;
        Ok(Self {
            structure,
            transitions,
            writes,
            notices,
            outcome,
            paths: Vec::new(),
        })
    }
}

impl Observer for TreeRecording {
    fn on_start(&mut self, tree: &TreeInfo) {
        let nodes: Vec<NodeRecord> = tree.nodes().iter().map(node_record).collect();
        self.paths = nodes.iter().map(|n| Arc::from(n.path.as_str())).collect();
        self.structure.log(
            Duration::ZERO,
            StructureRecord {
                tree: tree.name().to_string(),
                nodes,
            },
        );
    }

    fn on_transitions(&mut self, batch: &TransitionBatch<'_>) {
        for t in batch.iter() {
            let id = t.node.id.index();
            let path = self
                .paths
                .get(id)
                .cloned()
                .unwrap_or_else(|| Arc::from(t.node.path()));
            self.transitions.log(
                t.time,
                TransitionRecord {
                    node: id,
                    path,
                    from: t.from,
                    to: t.to,
                },
            );
        }
    }

    fn on_write(&mut self, w: &Write<'_>) {
        self.writes.log(
            w.time,
            WriteRecord {
                key: w.key.qualified(),
                r#type: w.key.type_name,
                node: w.node.map(|n| {
                    self.paths
                        .get(n.id.index())
                        .cloned()
                        .unwrap_or_else(|| Arc::from(n.path()))
                }),
                value: w.value.clone_box(),
            },
        );
    }

    fn on_notice(&mut self, n: &Notice<'_>) {
        let (time, record) = match n {
            Notice::NodeError {
                time,
                node,
                message,
            } => (
                *time,
                NoticeRecord {
                    kind: "error",
                    path: node.path().to_string(),
                    message: message.clone(),
                },
            ),
            Notice::HaltTimeout { time, node, bound } => (
                *time,
                NoticeRecord {
                    kind: "halt_timeout",
                    path: node.path().to_string(),
                    message: format!("its cleanup took longer than {bound:?} and was dropped"),
                },
            ),
        };
        self.notices.log(time, record);
    }

    fn on_finish(&mut self, time: Duration, status: Status) {
        self.outcome.log(
            time,
            OutcomeRecord {
                status,
                time_s: time.as_secs_f64(),
            },
        );
    }
}
