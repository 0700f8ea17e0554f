//! The writer thread: drains the queue into the MCAP file, closing a chunk at least every
//! `flush_every`, and finishes the file with the drop counts.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::Instant;

use crate::error::RecordError;
use crate::recorder::{Finished, RecorderConfig, Shared, Side, lock};

type Mcap = mcap::Writer<BufWriter<File>>;

/// The file and what has been added to it.
struct Out {
    mcap: Mcap,
    path: PathBuf,
    /// mcap channel id of each registered channel, in registration order.
    channel_ids: Vec<u16>,
    schema_ids: BTreeMap<String, u16>,
    sequences: Vec<u32>,
    counts: Vec<u64>,
    /// The live server's channel of each registered channel.
    #[cfg(feature = "live")]
    live: Option<(
        crate::live::LiveSink,
        Vec<Option<Arc<foxglove::RawChannel>>>,
    )>,
    buf: Vec<u8>,
    /// The first error; after it nothing more is written (the queue is still drained).
    failed: Option<RecordError>,
    since_flush: bool,
}

impl Out {
    fn mcap_error(&self, source: mcap::McapError) -> RecordError {
        RecordError::Mcap {
            path: self.path.clone(),
            source,
        }
    }

    /// Add the channels registered since the last call.
    fn sync_channels(&mut self, shared: &Shared) {
        let channels = lock(&shared.channels);
        while self.channel_ids.len() < channels.len() {
            let c = &channels[self.channel_ids.len()];
            let result = (|| {
                let schema_id = match self.schema_ids.get(&c.schema.name) {
                    Some(&id) => id,
                    None => {
                        let id = self.mcap.add_schema(
                            &c.schema.name,
                            c.schema.encoding,
                            &c.schema.data,
                        )?;
                        self.schema_ids.insert(c.schema.name.clone(), id);
                        id
                    }
                };
                self.mcap.add_channel(
                    schema_id,
                    &c.topic,
                    c.schema.message_encoding,
                    &BTreeMap::new(),
                )
            })();
            match result {
                Ok(id) => self.channel_ids.push(id),
                Err(e) => {
                    let e = self.mcap_error(e);
                    self.failed.get_or_insert(e);
                    self.channel_ids.push(u16::MAX);
                }
            }
            self.sequences.push(0);
            self.counts.push(0);
            #[cfg(feature = "live")]
            if let Some((sink, channels)) = &mut self.live {
                channels.push(sink.channel(&c.topic, &c.schema));
            }
        }
    }

    fn write_message(&mut self, k: usize, time: u64, bytes: &[u8]) {
        self.counts[k] += 1;
        #[cfg(feature = "live")]
        if let Some((_, channels)) = &self.live
            && let Some(Some(c)) = channels.get(k)
        {
            crate::live::publish(c, time, bytes);
        }
        if self.failed.is_some() || self.channel_ids[k] == u16::MAX {
            return;
        }
        let header = mcap::records::MessageHeader {
            channel_id: self.channel_ids[k],
            sequence: self.sequences[k],
            log_time: time,
            publish_time: time,
        };
        self.sequences[k] = self.sequences[k].wrapping_add(1);
        if let Err(e) = self.mcap.write_to_known_channel(&header, bytes) {
            let e = self.mcap_error(e);
            self.failed = Some(e);
        }
        self.since_flush = true;
    }

    fn write_side(&mut self, side: Side) {
        if self.failed.is_some() {
            return;
        }
        let result = match side {
            Side::Attachment {
                name,
                media_type,
                time,
                data,
            } => self.mcap.attach(&mcap::Attachment {
                log_time: time,
                create_time: time,
                name,
                media_type,
                data: data.into(),
            }),
            Side::Metadata { name, entries } => {
                self.mcap.write_metadata(&mcap::records::Metadata {
                    name,
                    metadata: entries,
                })
            }
        };
        if let Err(e) = result {
            let e = self.mcap_error(e);
            self.failed = Some(e);
        }
        self.since_flush = true;
    }
}

/// The thread's body.
pub(crate) fn run(
    shared: Arc<Shared>,
    mcap: Mcap,
    path: PathBuf,
    config: RecorderConfig,
) -> Result<Finished, RecordError> {
    let mut out = Out {
        mcap,
        path,
        channel_ids: Vec::new(),
        schema_ids: BTreeMap::new(),
        sequences: Vec::new(),
        counts: Vec::new(),
        #[cfg(feature = "live")]
        live: config.live.clone().map(|sink| (sink, Vec::new())),
        buf: Vec::with_capacity(4096),
        failed: None,
        since_flush: false,
    };
    let mut last_flush = Instant::now();
    loop {
        // Read the flag before draining: everything pushed before `finish` is written.
        let stopping = shared.stop.load(Ordering::Acquire);
        out.sync_channels(&shared);
        let side: Vec<Side> = std::mem::take(&mut *lock(&shared.side));
        for s in side {
            out.write_side(s);
        }
        let mut wrote = 0usize;
        // The channels added to the file so far (one registered since waits for the next round).
        let sources: Vec<_> = lock(&shared.channels)
            .iter()
            .take(out.channel_ids.len())
            .map(|c| c.source.clone())
            .collect();
        for (k, source) in sources.iter().enumerate() {
            let mut buf = std::mem::take(&mut out.buf);
            source.drain(&mut buf, &mut |time, bytes| {
                wrote += 1;
                out.write_message(k, time, bytes);
            });
            out.buf = buf;
            if last_flush.elapsed() >= config.flush_every {
                flush(&mut out);
                last_flush = Instant::now();
            }
        }
        if out.since_flush && last_flush.elapsed() >= config.flush_every {
            flush(&mut out);
            last_flush = Instant::now();
        }
        if stopping {
            break;
        }
        if wrote == 0 {
            std::thread::park_timeout(config.poll);
        }
    }
    finish(shared, out)
}

fn flush(out: &mut Out) {
    if out.failed.is_none()
        && let Err(e) = out.mcap.flush()
    {
        let e = out.mcap_error(e);
        out.failed = Some(e);
    }
    out.since_flush = false;
}

fn finish(shared: Arc<Shared>, mut out: Out) -> Result<Finished, RecordError> {
    let channels = lock(&shared.channels);
    let mut entries = BTreeMap::new();
    let mut dropped = Vec::new();
    let mut total_dropped = 0u64;
    for (k, c) in channels.iter().enumerate() {
        let n = c.dropped.load(Ordering::Relaxed);
        total_dropped += n;
        if n > 0 {
            dropped.push((c.topic.to_string(), n));
        }
        entries.insert(format!("dropped {}", c.topic), n.to_string());
        let written = out.counts.get(k).copied().unwrap_or(0);
        entries.insert(format!("published {}", c.topic), (written + n).to_string());
    }
    drop(channels);
    entries.insert("dropped".into(), total_dropped.to_string());
    out.write_side(Side::Metadata {
        name: "rosie.recording".into(),
        entries,
    });
    if let Some(e) = out.failed.take() {
        return Err(e);
    }
    out.mcap.finish().map_err(|e| out.mcap_error(e))?;
    let path = out.path.clone();
    out.mcap
        .into_inner()
        .into_inner()
        .map_err(|e| RecordError::Io {
            path,
            source: e.into_error(),
        })?;
    let messages = out.counts.iter().sum();
    Ok(Finished {
        path: out.path,
        messages,
        dropped,
    })
}
