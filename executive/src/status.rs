//! The five statuses a node can be in, with BehaviorTree.CPP v4 meanings.

use serde::{Deserialize, Serialize};
use std::fmt;

/// What a node reports after a tick, and what it is between ticks.
///
/// `Skipped` is the status of a node whose `_skip_if` precondition held (or a `RunOnce` after its
/// run): composites treat a skipped child as absent, and a composite whose children were all
/// skipped is itself skipped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Not started, or reset after it finished or was halted.
    #[default]
    Idle,
    /// Started and not yet finished.
    Running,
    /// Finished and succeeded.
    Success,
    /// Finished and failed.
    Failure,
    /// Not executed because a precondition said so.
    Skipped,
}

impl Status {
    /// Success, Failure or Skipped: the node is done until it is reset.
    pub fn is_completed(self) -> bool {
        matches!(self, Status::Success | Status::Failure | Status::Skipped)
    }

    /// Lower-case name, as written in YAML and logs.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Idle => "idle",
            Status::Running => "running",
            Status::Success => "success",
            Status::Failure => "failure",
            Status::Skipped => "skipped",
        }
    }

    /// Parses a status name case-insensitively (`success`, `SUCCESS`, `Success`).
    pub fn parse(text: &str) -> Option<Status> {
        const ALL: [Status; 5] = [
            Status::Idle,
            Status::Running,
            Status::Success,
            Status::Failure,
            Status::Skipped,
        ];
        ALL.into_iter()
            .find(|s| s.as_str().eq_ignore_ascii_case(text))
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}
