//! A mission log's tree and what happened to it, read back for `rosie log timeline`, `tree` and
//! `explain`: the structure, then every transition, write, notice, log line and finger touch in
//! time order.

use std::path::Path;

use rosie_record::messages::Log;
use rosie_record::{Decode, RecordError, read_messages};
use serde_json::Value;

/// One node of the recorded tree.
#[derive(Debug, Clone)]
pub struct Node {
    /// Parent's id.
    pub parent: Option<usize>,
    /// Path in the tree.
    pub path: String,
    /// Kind (`Sequence`, `Approach`).
    pub kind: String,
    /// Ports as written (`goal={grasp}`).
    pub ports: String,
}

/// Something that happened.
#[derive(Debug, Clone)]
pub enum Event {
    /// A node changed status.
    Transition {
        /// Node id.
        node: usize,
        /// Status before.
        from: String,
        /// Status after.
        to: String,
    },
    /// A blackboard write.
    Write {
        /// `scope:key`.
        key: String,
        /// The writer's path.
        by: Option<String>,
        /// The value.
        value: Value,
    },
    /// A node error or halt time-out.
    Notice {
        /// Node path.
        path: String,
        /// What happened.
        message: String,
    },
    /// A log line.
    Line {
        /// `info`, `warn`, ...
        level: &'static str,
        /// The text.
        message: String,
    },
    /// The touch watch latched: a finger felt something.
    Touch,
}

/// The recorded run.
#[derive(Debug, Clone, Default)]
pub struct TreeLog {
    /// The run clock's zero (ns since 1970): the structure's time.
    pub start: u64,
    /// The tree, by node id.
    pub nodes: Vec<Node>,
    /// Everything, in time order, each with its time on the run's clock (s).
    pub events: Vec<(f64, Event)>,
    /// The root's final status, when recorded.
    pub outcome: Option<String>,
    /// Why reading stopped early (a cut file).
    pub stopped: Option<String>,
}

fn text(v: &Value, key: &str) -> String {
    v[key].as_str().unwrap_or_default().to_string()
}

impl TreeLog {
    /// Read the log at `path`.
    pub fn load(path: &Path) -> Result<Self, RecordError> {
        let wanted = |t: &str| t.starts_with("/tree/") || t == "/log" || t == "/hand/torques";
        let (messages, stopped) = read_messages(path, &wanted)?;
        let mut log = TreeLog {
            stopped,
            ..Default::default()
        };
        let mut touched = false;
        for m in &messages {
            if m.topic == "/tree/structure" {
                log.start = m.time;
                let v: Value = serde_json::from_slice(&m.data).unwrap_or_default();
                log.nodes = v["nodes"]
                    .as_array()
                    .map(|ns| {
                        ns.iter()
                            .map(|n| Node {
                                parent: n["parent"].as_u64().map(|p| p as usize),
                                path: text(n, "path"),
                                kind: text(n, "kind"),
                                ports: text(n, "ports"),
                            })
                            .collect()
                    })
                    .unwrap_or_default();
            }
        }
        if log.nodes.is_empty() {
            return Err(RecordError::NotALog {
                path: path.to_path_buf(),
                why: match &log.stopped {
                    Some(why) => format!("no tree in it (reading stopped: {why})"),
                    None => "no tree in it (no /tree/structure message)".into(),
                },
            });
        }
        for m in messages {
            let t = m.time.saturating_sub(log.start) as f64 * 1e-9;
            let json = || serde_json::from_slice::<Value>(&m.data).unwrap_or_default();
            let event = match m.topic.as_str() {
                "/tree/transitions" => {
                    let v = json();
                    Event::Transition {
                        node: v["node"].as_u64().unwrap_or(u64::MAX) as usize,
                        from: text(&v, "from"),
                        to: text(&v, "to"),
                    }
                }
                "/tree/writes" => {
                    let v = json();
                    Event::Write {
                        key: text(&v, "key"),
                        by: v["node"].as_str().map(str::to_string),
                        value: v["value"].clone(),
                    }
                }
                "/tree/notices" => {
                    let v = json();
                    Event::Notice {
                        path: text(&v, "path"),
                        message: text(&v, "message"),
                    }
                }
                "/tree/outcome" => {
                    log.outcome = Some(text(&json(), "status"));
                    continue;
                }
                "/log" => match Log::decode(&m.data[..]) {
                    Ok(l) => Event::Line {
                        level: match l.level {
                            4 | 5 => "error",
                            3 => "warn",
                            2 => "info",
                            _ => "debug",
                        },
                        message: l.message,
                    },
                    Err(_) => continue,
                },
                "/hand/torques" => {
                    let now = json()["touched"].as_bool().unwrap_or(false);
                    let latched = now && !touched;
                    touched = now;
                    if !latched {
                        continue;
                    }
                    Event::Touch
                }
                _ => continue,
            };
            log.events.push((t, event));
        }
        Ok(log)
    }

    /// The node's path, or its id when the structure is missing.
    pub fn path(&self, node: usize) -> String {
        self.nodes
            .get(node)
            .map_or_else(|| format!("#{node}"), |n| n.path.clone())
    }

    /// Each node's status at time `at` (s): its last transition at or before it.
    pub fn statuses_at(&self, at: f64) -> Vec<String> {
        let mut s = vec!["idle".to_string(); self.nodes.len()];
        for (t, e) in &self.events {
            if *t > at {
                break;
            }
            if let Event::Transition { node, to, .. } = e
                && let Some(slot) = s.get_mut(*node)
            {
                slot.clone_from(to);
            }
        }
        s
    }
}
