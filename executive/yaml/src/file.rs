//! Reading a YAML file without trusting it: only regular files, and never more than the limit.
//!
//! The size a file's metadata gives cannot be trusted (`/dev/zero` and a FIFO say 0), so the
//! file is read through `take(limit + 1)`: one byte more than the limit means it is too large.

use std::io::Read as _;
use std::path::Path;

/// A file that could not be read.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// Opening or reading failed.
    #[error("cannot read `{path}`: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// A directory, a FIFO, a device.
    #[error("cannot read `{path}`: not a regular file")]
    NotAFile {
        /// The file.
        path: String,
    },
    /// Over the size limit.
    #[error("cannot read `{path}`: larger than {limit} bytes (the limit on file size)")]
    TooLarge {
        /// The file.
        path: String,
        /// The limit, in bytes.
        limit: u64,
    },
    /// Not UTF-8 text.
    #[error("cannot read `{path}`: not UTF-8 text (byte {offset})")]
    NotText {
        /// The file.
        path: String,
        /// Offset of the first byte that is not UTF-8.
        offset: usize,
    },
}

/// Opens for reading without blocking: opening a FIFO waits for a writer, and a FIFO given as a
/// tree file must be refused at once, not hang the loader.
fn open_without_waiting(path: &Path) -> std::io::Result<std::fs::File> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    options.open(path)
}

/// Reads a text file of at most `limit` bytes.
pub fn read_file(path: &Path, limit: u64) -> Result<String, FileError> {
    let name = || path.display().to_string();
    let io = |source| FileError::Io {
        path: name(),
        source,
    };
    let file = open_without_waiting(path).map_err(io)?;
    if !file.metadata().map_err(io)?.is_file() {
        return Err(FileError::NotAFile { path: name() });
    }
    let mut bytes = Vec::new();
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(FileError::TooLarge {
            path: name(),
            limit,
        });
    }
    String::from_utf8(bytes).map_err(|e| FileError::NotText {
        path: name(),
        offset: e.utf8_error().valid_up_to(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_directories_and_large_files_are_refused() {
        assert!(matches!(
            read_file(Path::new("/dev/zero"), 1 << 20),
            Err(FileError::NotAFile { .. })
        ));
        assert!(matches!(
            read_file(Path::new("/"), 1 << 20),
            Err(FileError::NotAFile { .. })
        ));
        #[cfg(unix)]
        {
            let fifo = std::env::temp_dir().join(format!("rosie-yaml-fifo-{}", std::process::id()));
            let c = std::ffi::CString::new(fifo.as_os_str().as_encoded_bytes()).unwrap();
            // SAFETY: a valid NUL-terminated path; mkfifo only creates a file.
            assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
            let refused = read_file(&fifo, 1 << 20);
            std::fs::remove_file(&fifo).unwrap();
            assert!(
                matches!(refused, Err(FileError::NotAFile { .. })),
                "{refused:?}"
            );
        }
        let dir = std::env::temp_dir().join(format!("rosie-yaml-file-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("big.yaml");
        std::fs::write(&f, "a: 1\n".repeat(100)).unwrap();
        assert!(matches!(
            read_file(&f, 499),
            Err(FileError::TooLarge { limit: 499, .. })
        ));
        assert_eq!(read_file(&f, 500).unwrap().len(), 500);
        std::fs::write(&f, b"a: \xff\n").unwrap();
        assert!(matches!(
            read_file(&f, 500),
            Err(FileError::NotText { offset: 3, .. })
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
