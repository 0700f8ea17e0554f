//! Reading a cloud: from a path (through the size limit) or from bytes already in memory, PCD
//! or PLY told apart by the first bytes, else by the file name's extension.

use std::path::Path;

use crate::cloud::CloudFile;
use crate::error::ReadError;
use crate::{file, pcd, ply};

/// The most bytes a cloud file may hold unless the caller says otherwise: 1 GiB.
///
/// Why this much: the clouds people hand to perception are camera frames and scans. An SR4000
/// frame (176 x 144 points, x y z intensity confidence) is 0.5 MB as binary PCD and 1.3 MB as
/// the ASCII `rosie sim frame` writes; a full-resolution depth-camera frame (1280 x 720) is
/// 15-50 MB; a merged room scan of 20-30 million points with colour is 0.5-1 GB. 1 GiB reads all
/// of those and stops a runaway input (a file that keeps growing, a wrong path to a disk image)
/// before it takes the machine's memory. Reading costs at most the file, plus (for
/// `binary_compressed`) the expanded block, itself held to this limit, plus 12 bytes per point
/// of the result and 4 more for each of the confidence and amplitude columns it keeps, where a
/// point takes at least 3 bytes of (expanded) binary data or 6 of text, and one byte or two
/// characters more for each of those columns: at most 4 bytes of result per byte of data, so
/// 2-3 GiB for a real 1 GiB cloud of float points, under 8 GiB for a hostile one of byte points.
pub const DEFAULT_MAX_BYTES: u64 = 1 << 30;

/// The two formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// PCD v0.7 (PCL).
    Pcd,
    /// PLY (Stanford).
    Ply,
}

impl Format {
    /// The format of `bytes` from its first bytes, else from `path`'s extension.
    pub fn detect(bytes: &[u8], path: &Path) -> Option<Format> {
        if bytes.starts_with(b"ply") {
            Some(Format::Ply)
        } else if bytes.starts_with(b"# .PCD")
            || bytes.starts_with(b"VERSION")
            || bytes.starts_with(b"FIELDS")
        {
            Some(Format::Pcd)
        } else {
            match path.extension().and_then(|e| e.to_str()) {
                Some(e) if e.eq_ignore_ascii_case("pcd") => Some(Format::Pcd),
                Some(e) if e.eq_ignore_ascii_case("ply") => Some(Format::Ply),
                _ => None,
            }
        }
    }
}

/// How clouds are read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReadOptions {
    /// The most bytes a file may hold, and a PCD `binary_compressed` block expand to; more is
    /// [`ReadError::TooLarge`] (or a data error for the block). Default [`DEFAULT_MAX_BYTES`].
    pub max_bytes: u64,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            max_bytes: DEFAULT_MAX_BYTES,
        }
    }
}

impl ReadOptions {
    /// Reads the `.pcd` or `.ply` file at `path`: only a regular file, at most `max_bytes`.
    pub fn read(&self, path: &Path) -> Result<CloudFile, ReadError> {
        let bytes = file::read_limited(path, self.max_bytes)?;
        let name = path.display().to_string();
        match Format::detect(&bytes, path) {
            Some(format) => self.parse(&bytes, &name, format),
            None => Err(ReadError::UnknownFormat { path: name }),
        }
    }

    /// Reads a cloud from `bytes`, a file named `name` in errors.
    pub fn parse(&self, bytes: &[u8], name: &str, format: Format) -> Result<CloudFile, ReadError> {
        if bytes.len() as u64 > self.max_bytes {
            return Err(ReadError::TooLarge {
                path: name.to_string(),
                limit: self.max_bytes,
            });
        }
        match format {
            Format::Pcd => pcd::parse(bytes, name, self.max_bytes),
            Format::Ply => ply::parse(bytes, name),
        }
    }
}

/// Reads the `.pcd` or `.ply` file at `path` with the default options.
pub fn read_cloud(path: &Path) -> Result<CloudFile, ReadError> {
    ReadOptions::default().read(path)
}

/// Reads a cloud from `bytes` (format told by [`Format::detect`] from the bytes and `name`)
/// with the default options.
pub fn parse_cloud(bytes: &[u8], name: &str) -> Result<CloudFile, ReadError> {
    match Format::detect(bytes, Path::new(name)) {
        Some(format) => ReadOptions::default().parse(bytes, name, format),
        None => Err(ReadError::UnknownFormat {
            path: name.to_string(),
        }),
    }
}
