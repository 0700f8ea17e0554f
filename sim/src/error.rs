//! What can go wrong building or exporting a simulated world. Scene errors say where (file, line,
//! column from the YAML parser, or the object's index and name) and what.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The YAML does not parse or does not match the scene schema, at a line and column.
    #[error("{file}:{line}:{column}: {message}")]
    SceneSyntax {
        file: String,
        line: u32,
        column: u32,
        message: String,
    },
    /// A scene entry that parses but does not make sense.
    #[error("{file}: {place}: {message}")]
    SceneInvalid {
        file: String,
        place: String,
        message: String,
    },
    /// A scene names an object the Table-I library does not have.
    #[error("{file}: {place}: unknown library object `{name}`{suggestion}")]
    UnknownObject {
        file: String,
        place: String,
        name: String,
        suggestion: String,
    },
    /// The placement generator could not fit the objects on the table.
    #[error("cannot place {count} objects without overlap on the table region (placed {placed})")]
    Placement { count: usize, placed: usize },
    /// A number given to a tool (a command-line option) outside what makes sense.
    #[error("{what} must be {expected}, got {value}")]
    OutOfRange {
        what: &'static str,
        value: f64,
        expected: String,
    },
    /// A scripted motion could not be planned (no such object, or out of the arm's reach).
    #[error("cannot plan the motion: {0}")]
    Plan(#[from] crate::script::PlanError),
    /// The simulated device refused a scripted command, as the real one would.
    #[error("the script's command was refused: {0}")]
    Device(#[from] rosie_drivers::DriverError),
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: PNG encoding failed: {message}")]
    Png { path: PathBuf, message: String },
}

impl SimError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        SimError::Io {
            path: path.into(),
            source,
        }
    }
}
