//! Why a point-cloud file could not be read or written.
//!
//! Every read error names the file, where in it (a header line, a data line or a byte offset
//! from the start of the file) and what was expected, so a person can open the file at that
//! place. A piece of the file quoted in a message is cut to a few dozen characters: a hostile
//! file must not turn into a gigabyte of error text.

use std::fmt;
use std::path::PathBuf;

use crate::lzf::LzfError;

/// A place in a file, for error messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Place {
    /// A line, counted from 1 at the start of the file.
    Line(usize),
    /// A byte offset from the start of the file.
    Byte(usize),
}

impl fmt::Display for Place {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Place::Line(n) => write!(f, "line {n}"),
            Place::Byte(n) => write!(f, "byte {n}"),
        }
    }
}

/// A point-cloud file that could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The operating system refused to open or read the file.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// A FIFO, a device, a directory or a socket: something that has no fixed length to read.
    #[error("{path}: is {kind}, not a regular file; point clouds are read from regular files")]
    NotAFile {
        /// The file.
        path: String,
        /// What it is instead ("a FIFO (named pipe)", "a character device", ...).
        kind: &'static str,
    },
    /// The file holds more bytes than the reader's limit ([`crate::ReadOptions::max_bytes`]).
    #[error("{path}: holds more than {limit} bytes, the most a point-cloud file may hold here")]
    TooLarge {
        /// The file.
        path: String,
        /// The limit in bytes.
        limit: u64,
    },
    /// Neither the first bytes nor the file name say PCD or PLY.
    #[error("{path}: unknown point-cloud format (expected a .pcd or .ply file)")]
    UnknownFormat {
        /// The file.
        path: String,
    },
    /// The header is malformed or announces something the reader cannot or will not read.
    #[error("{path}:{line}: {message}")]
    Header {
        /// The file.
        path: String,
        /// The header line, counted from 1.
        line: usize,
        /// What is wrong there.
        message: String,
    },
    /// The data after the header does not match the header.
    #[error("{path}: {at}: {message}")]
    Data {
        /// The file.
        path: String,
        /// Where in the file.
        at: Place,
        /// What is wrong there.
        message: String,
    },
    /// A PCD `binary_compressed` block whose LZF data does not expand as announced.
    #[error("{path}: byte {offset}: the binary_compressed block: {source}")]
    Compressed {
        /// The file.
        path: String,
        /// Byte offset from the start of the file.
        offset: usize,
        /// What the decoder found.
        #[source]
        source: LzfError,
    },
}

/// A point-cloud file that could not be written: the system refused, or the columns handed to
/// the writer do not match the points (then `source` is of kind `InvalidInput`).
#[derive(Debug, thiserror::Error)]
#[error("{}: {source}", path.display())]
pub struct WriteError {
    /// The file.
    pub path: PathBuf,
    /// What went wrong.
    #[source]
    pub source: std::io::Error,
}

/// At most this many characters of a file are quoted in a message.
const QUOTE_CHARS: usize = 40;

/// `text` for an error message: cut after [`QUOTE_CHARS`] characters, control characters
/// escaped (a file's bytes must not reach a terminal as escape sequences).
pub(crate) fn quote(text: &str) -> String {
    let mut out = String::new();
    for (i, c) in text.chars().enumerate() {
        if i == QUOTE_CHARS {
            out.push_str("...");
            break;
        }
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// Bytes of a file for an error message: lossy UTF-8, cut like [`quote`].
pub(crate) fn quote_bytes(bytes: &[u8]) -> String {
    let head = &bytes[..bytes.len().min(QUOTE_CHARS * 4)];
    quote(&String::from_utf8_lossy(head))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quotes_are_cut() {
        assert_eq!(quote("short"), "short");
        let long = "x".repeat(1000);
        assert_eq!(quote(&long).len(), QUOTE_CHARS + 3);
        assert_eq!(quote_bytes(&[b'y'; 1000]).len(), QUOTE_CHARS + 3);
        assert_eq!(quote_bytes(&[0xff, b'a']), "\u{fffd}a");
        assert_eq!(quote("a\x1b[2Jb\0"), "a\\u{1b}[2Jb\\u{0}");
    }
}
