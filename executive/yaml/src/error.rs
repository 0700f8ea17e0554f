//! One error type for everything this crate reports: a place in the text and what is wrong
//! there. A syntax error or a limit ends a read; duplicate keys and unsupported tags are
//! collected while reading on ([`crate::Read::problems`]); a value that does not fit the type
//! asked for comes from serde ([`crate::from_value`]) at its innermost node.

use std::fmt;

/// A problem in YAML text: where (1-based line and column, in characters; 0 when not known, as
/// for values made in code) and what.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Error {
    /// 1-based line (0 when unknown).
    pub line: u32,
    /// 1-based column, in characters (0 when unknown).
    pub column: u32,
    /// What is wrong.
    pub message: String,
}

impl Error {
    pub(crate) fn at(line: u32, column: u32, message: impl Into<String>) -> Error {
        Error {
            line,
            column,
            message: message.into(),
        }
    }
}

impl fmt::Display for Error {
    /// The message alone: callers put the file and the position in front as they name them.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Error {}

impl serde::de::Error for Error {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        Error::at(0, 0, msg.to_string())
    }
}
