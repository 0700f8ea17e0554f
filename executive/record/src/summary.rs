//! A recording's table of contents, from its summary section: what `rosie log info` prints.

use std::collections::BTreeMap;
use std::path::Path;

use crate::error::RecordError;

/// The largest file the readers here load (they read it whole).
pub const MAX_FILE: u64 = 4 << 30;

/// One channel of a recording.
#[derive(Debug, Clone)]
pub struct ChannelSummary {
    /// Topic.
    pub topic: String,
    /// Schema name (`foxglove.PointCloud`, `rosie.Transition`).
    pub schema: String,
    /// Message encoding.
    pub encoding: String,
    /// Messages in the file.
    pub messages: u64,
}

/// What a recording holds.
#[derive(Debug, Clone)]
pub struct RecordingSummary {
    /// The channels, by topic.
    pub channels: Vec<ChannelSummary>,
    /// First and last message time (ns since 1970), if any message.
    pub span: Option<(u64, u64)>,
    /// Attachments: name, media type, size in bytes.
    pub attachments: Vec<(String, String, u64)>,
    /// Metadata records by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// File size in bytes.
    pub bytes: u64,
}

/// Read the file whole (up to [`MAX_FILE`]).
pub(crate) fn read_file(path: &Path) -> Result<Vec<u8>, RecordError> {
    let io = |source| RecordError::Io {
        path: path.to_path_buf(),
        source,
    };
    let size = std::fs::metadata(path).map_err(io)?.len();
    if size > MAX_FILE {
        return Err(RecordError::TooLarge {
            path: path.to_path_buf(),
            size,
            limit: MAX_FILE,
        });
    }
    std::fs::read(path).map_err(io)
}

/// The summary section of the file at `path` whose bytes are `bytes`; a file without one (cut
/// off) is [`RecordError::NoSummary`].
fn summary_section(path: &Path, bytes: &[u8]) -> Result<mcap::Summary, RecordError> {
    match mcap::Summary::read(bytes) {
        Ok(Some(s)) => Ok(s),
        Ok(None) | Err(mcap::McapError::BadMagic) => Err(RecordError::NoSummary {
            path: path.to_path_buf(),
        }),
        Err(source) => Err(RecordError::Mcap {
            path: path.to_path_buf(),
            source,
        }),
    }
}

/// The summary of the recording at `path`.
pub fn read_summary(path: &Path) -> Result<RecordingSummary, RecordError> {
    let bytes = read_file(path)?;
    let mcap_err = |source| RecordError::Mcap {
        path: path.to_path_buf(),
        source,
    };
    let summary = summary_section(path, &bytes)?;
    let counts = summary
        .stats
        .as_ref()
        .map(|s| s.channel_message_counts.clone())
        .unwrap_or_default();
    let mut channels: Vec<ChannelSummary> = summary
        .channels
        .values()
        .map(|c| ChannelSummary {
            topic: c.topic.clone(),
            schema: c
                .schema
                .as_ref()
                .map(|s| s.name.clone())
                .unwrap_or_default(),
            encoding: c.message_encoding.clone(),
            messages: counts.get(&c.id).copied().unwrap_or(0),
        })
        .collect();
    channels.sort_by(|a, b| a.topic.cmp(&b.topic));
    let span = summary
        .stats
        .as_ref()
        .filter(|s| s.message_count > 0)
        .map(|s| (s.message_start_time, s.message_end_time));
    let attachments = summary
        .attachment_indexes
        .iter()
        .map(|a| (a.name.clone(), a.media_type.clone(), a.data_size))
        .collect();
    let mut metadata = BTreeMap::new();
    for index in &summary.metadata_indexes {
        let m = mcap::read::metadata(&bytes, index).map_err(mcap_err)?;
        metadata.insert(m.name, m.metadata);
    }
    Ok(RecordingSummary {
        channels,
        span,
        attachments,
        metadata,
        bytes: bytes.len() as u64,
    })
}

/// One message read back.
#[derive(Debug, Clone)]
pub struct ReadMessage {
    /// Its channel's topic.
    pub topic: String,
    /// Log time (ns since 1970).
    pub time: u64,
    /// The encoded message.
    pub data: Vec<u8>,
}

/// The messages of the topics `wanted` accepts, in time order (ties in file order), and why
/// reading stopped early, if it did (a cut file: everything before the cut is returned). Read
/// with every length bounded ([`crate::linear`]), so a corrupt file is an early stop, never a
/// huge allocation.
pub fn read_messages(
    path: &Path,
    wanted: &dyn Fn(&str) -> bool,
) -> Result<(Vec<ReadMessage>, Option<String>), RecordError> {
    let size = std::fs::metadata(path)
        .map_err(|source| RecordError::Io {
            path: path.to_path_buf(),
            source,
        })?
        .len();
    if size > MAX_FILE {
        return Err(RecordError::TooLarge {
            path: path.to_path_buf(),
            size,
            limit: MAX_FILE,
        });
    }
    let mut topics: BTreeMap<u16, String> = BTreeMap::new();
    let mut out = Vec::new();
    let stopped = crate::linear::for_each_record(path, |record| {
        match record {
            mcap::records::Record::Channel(c) => {
                topics.insert(c.id, c.topic);
            }
            mcap::records::Record::Message { header, data } => {
                if let Some(topic) = topics.get(&header.channel_id).filter(|t| wanted(t)) {
                    out.push(ReadMessage {
                        topic: topic.clone(),
                        time: header.log_time,
                        data: data.into_owned(),
                    });
                }
            }
            _ => {}
        }
        Ok(())
    })?;
    out.sort_by_key(|m| m.time);
    Ok((out, stopped))
}
/// The attachment named `name`, if the recording has one (the file needs its summary).
pub fn read_attachment(path: &Path, name: &str) -> Result<Option<Vec<u8>>, RecordError> {
    let bytes = read_file(path)?;
    let summary = summary_section(path, &bytes)?;
    match summary.attachment_indexes.iter().find(|a| a.name == name) {
        Some(index) => Ok(Some(
            mcap::read::attachment(&bytes, index)
                .map_err(|source| RecordError::Mcap {
                    path: path.to_path_buf(),
                    source,
                })?
                .data
                .into_owned(),
        )),
        None => Ok(None),
    }
}
