//! Error types of running nodes and of building them.

use crate::blackboard::BlackboardError;

/// Why a node failed while it ran. The node reports `Failure`, and observers get the message.
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    /// An input port could not be read.
    #[error("input `{port}`: {source}")]
    Input {
        /// Port name.
        port: String,
        /// Why.
        source: BlackboardError,
    },
    /// An optional input without a default was read while unconnected.
    #[error("input `{0}` is not connected and has no default")]
    Unconnected(String),
    /// An expression could not be evaluated.
    #[error("expression `{expr}`: {reason}")]
    Expression {
        /// The expression text.
        expr: String,
        /// Why.
        reason: String,
    },
    /// The node returned a status it must not return (for example Idle).
    #[error("node returned {0}, which a node may not return from a tick")]
    BadStatus(crate::Status),
    /// The node's own failure, with its reason (a hardware fault, an unreachable pose...).
    #[error("{0}")]
    Failed(String),
    /// Any other error.
    #[error(transparent)]
    Other(#[from] Box<dyn std::error::Error + Send + Sync>),
}

impl NodeError {
    /// A failure with a message.
    pub fn failed(msg: impl Into<String>) -> NodeError {
        NodeError::Failed(msg.into())
    }
}

/// Why a node factory could not build its node (a bug in the node's registration, or a port
/// value the factory rejects). Reported as a diagnostic at the node's location.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BuildError {
    /// The factory asked for a port its kind does not declare.
    #[error("port `{0}` is not declared by this node kind")]
    UndeclaredPort(String),
    /// The factory asked for a port with another type than declared.
    #[error("port `{port}` is declared as {declared}, the node reads it as {requested}")]
    PortType {
        /// Port.
        port: String,
        /// Declared type.
        declared: &'static str,
        /// Type asked for.
        requested: &'static str,
    },
    /// The factory asked for an input as an output or the other way round.
    #[error("port `{0}` is used against its declared direction")]
    Direction(String),
    /// A port must be a literal here (it configures the node), not a blackboard reference.
    #[error("port `{0}` must be a literal value, not a blackboard reference")]
    NeedsLiteral(String),
    /// The node needs a resource (the robot, a model) the build was not given.
    #[error(
        "needs `{short}` ({0}), which this run was not given; robot skills run on a backend (the simulator or the robot)",
        short = crate::value::short_type_name(.0)
    )]
    MissingResource(&'static str),
    /// Anything else the factory rejects.
    #[error("{0}")]
    Invalid(String),
}
