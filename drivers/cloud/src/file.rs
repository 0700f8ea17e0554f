//! Reading a whole file, but only a regular file and never more than a limit.
//!
//! `std::fs::read` trusts nothing and stops at nothing: on `/dev/zero` it grows its buffer until
//! the machine runs out of memory, on a FIFO it waits for a writer forever, and a file's
//! metadata length is no help (it is 0 for `/dev/zero` and for a FIFO). So: the path must name a
//! regular file (checked before opening, so no device is ever opened, and again on the opened
//! handle, so a file swapped in between is caught); on Unix it is opened with `O_NONBLOCK`,
//! which makes opening a FIFO return at once instead of waiting for a writer; and it is read
//! through `Read::take(limit + 1)`, so reading stops one byte past the limit whatever the file
//! turns out to be. The metadata length is only a hint for the first allocation, capped by the
//! limit.

use std::fs::{File, FileType, Metadata};
use std::io::Read;
use std::path::Path;

use crate::error::ReadError;

/// Reads `path` whole if it is a regular file of at most `limit` bytes.
pub(crate) fn read_limited(path: &Path, limit: u64) -> Result<Vec<u8>, ReadError> {
    let name = path.display().to_string();
    let io = |source| ReadError::Io {
        path: name.clone(),
        source,
    };
    require_regular(&std::fs::metadata(path).map_err(io)?, &name)?;
    let file = open(path).map_err(io)?;
    let meta = file.metadata().map_err(io)?;
    require_regular(&meta, &name)?;
    let mut bytes = Vec::new();
    // One byte more than the file says, so reading to its end needs no second allocation;
    // never more than the limit, whatever the metadata claims (a sparse file can claim a lot).
    let hint = meta.len().min(limit).saturating_add(1);
    if let Ok(hint) = usize::try_from(hint) {
        // A failed reservation is no error: the read grows the buffer as it goes.
        let _ = bytes.try_reserve_exact(hint);
    }
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(ReadError::TooLarge { path: name, limit });
    }
    Ok(bytes)
}

fn require_regular(meta: &Metadata, name: &str) -> Result<(), ReadError> {
    if meta.is_file() {
        Ok(())
    } else {
        Err(ReadError::NotAFile {
            path: name.to_string(),
            kind: kind(meta.file_type()),
        })
    }
}

/// What a file that is not a regular file is, in words.
fn kind(t: FileType) -> &'static str {
    if t.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    "not a regular file"
}

/// Opens for reading without waiting: on a FIFO, `open` would block until a writer appears.
/// Reads from a regular file are unaffected by `O_NONBLOCK`.
#[cfg(unix)]
fn open(path: &Path) -> std::io::Result<File> {
    use std::os::unix::fs::OpenOptionsExt;
    std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
}

#[cfg(not(unix))]
fn open(path: &Path) -> std::io::Result<File> {
    File::open(path)
}
