//! What can go wrong while recording or reading a recording.

use std::path::PathBuf;

/// A recording error: the file, and what went wrong with it.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The file could not be created, read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The MCAP writer or reader refused.
    #[error("{path}: MCAP: {source}")]
    Mcap {
        /// The file.
        path: PathBuf,
        /// The `mcap` crate's error.
        source: mcap::McapError,
    },
    /// More channels than an MCAP file can name (65,535).
    #[error("too many channels (the file format allows 65535)")]
    TooManyChannels,
    /// The file holds no summary: it was cut (the process was killed). `rosie log recover` rewrites
    /// it.
    #[error("{path}: the file has no summary (it was cut off); `rosie log recover` rewrites it")]
    NoSummary {
        /// The file.
        path: PathBuf,
    },
    /// The live server could not start.
    #[error("live view: {0}")]
    Live(String),
    /// The file is not what the reader needs.
    #[error("{path}: {why}")]
    NotALog {
        /// The file.
        path: PathBuf,
        /// What is missing.
        why: String,
    },
    /// The file is larger than a reader here takes.
    #[error("{path}: {size} bytes is more than the {limit} bytes this command reads")]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// Its size.
        size: u64,
        /// The limit.
        limit: u64,
    },
}
