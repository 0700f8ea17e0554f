//! Rewriting a cut recording (the process was killed) into a valid, indexed file.
//!
//! The records are read in order until the cut: everything in the closed chunks (and any records
//! written between them) is copied into a new file whose summary and indexes the writer makes
//! afresh. The chunk open at the cut is lost: the writer closes one at least every
//! `RecorderConfig::flush_every`.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use mcap::records::Record;

use crate::error::RecordError;
use crate::linear::for_each_record;

/// What [`recover`] kept.
#[derive(Debug, Clone)]
pub struct Recovered {
    /// The rewritten file.
    pub path: PathBuf,
    /// Messages copied.
    pub messages: u64,
    /// The last message time copied (ns since 1970), if any.
    pub last_time: Option<u64>,
    /// Why reading stopped (`None`: the input was complete).
    pub stopped: Option<String>,
}

/// Rewrite the recording at `input` into a new file at `output` (which must not exist).
pub fn recover(input: &Path, output: &Path) -> Result<Recovered, RecordError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| RecordError::Io { path, source }
    };
    let mcap_err = |path: &Path| {
        let path = path.to_path_buf();
        move |source| RecordError::Mcap { path, source }
    };
    let out = File::options()
        .write(true)
        .create_new(true)
        .open(output)
        .map_err(io(output))?;
    let mut writer = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .profile("rosie")
        .create(BufWriter::new(out))
        .map_err(mcap_err(output))?;
    let mut messages = 0u64;
    let mut last_time = None;
    let stopped = for_each_record(input, |record| {
        match record {
            Record::Schema { header, data } => writer
                .add_schema_with_id(header.id, &header.name, &header.encoding, &data)
                .map(|_| ()),
            Record::Channel(c) => writer
                .add_channel_with_id(
                    c.id,
                    c.schema_id,
                    &c.topic,
                    &c.message_encoding,
                    &c.metadata,
                )
                .map(|_| ()),
            Record::Message { header, data } => {
                messages += 1;
                last_time =
                    Some(last_time.map_or(header.log_time, |t: u64| t.max(header.log_time)));
                writer.write_to_known_channel(&header, &data)
            }
            Record::Attachment { header, data, .. } => writer.attach(&mcap::Attachment {
                log_time: header.log_time,
                create_time: header.create_time,
                name: header.name,
                media_type: header.media_type,
                data,
            }),
            Record::Metadata(m) => writer.write_metadata(&m),
            // Header, indexes, statistics, footer: the new writer makes its own.
            _ => Ok(()),
        }
        .map_err(|e| e.to_string())
    })?;
    writer.finish().map_err(mcap_err(output))?;
    writer
        .into_inner()
        .into_inner()
        .map_err(|e| RecordError::Io {
            path: output.to_path_buf(),
            source: e.into_error(),
        })?;
    Ok(Recovered {
        path: output.to_path_buf(),
        messages,
        last_time,
        stopped,
    })
}
