//! The recorder: owns the queue, the channel registry and the writer thread.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

use crossbeam_queue::ArrayQueue;

use crate::channel::Channel;
use crate::encoding::{Encoding, Schema};
use crate::error::RecordError;
use crate::writer;

/// How a recording is written.
#[derive(Debug, Clone)]
pub struct RecorderConfig {
    /// Messages each channel's queue holds before its publishers' messages are dropped, unless
    /// the channel asks for another length (4096: 8 s of a 500 Hz channel with a writer that
    /// stopped altogether).
    pub queue_capacity: usize,
    /// The longest wall-clock time between two closed chunks: a killed process loses at most
    /// this much (and the writer's poll). 250 ms.
    pub flush_every: Duration,
    /// How long the writer sleeps when the queue is empty (5 ms).
    pub poll: Duration,
    /// Compress chunks with zstd.
    pub compress: bool,
    /// The run clock's zero as time since 1970: message times are this plus the run clock's time,
    /// so Foxglove shows the date of the run, and a simulated run's robot time.
    pub epoch_since_1970: Duration,
    /// A live server the writer also hands every message to.
    #[cfg(feature = "live")]
    pub live: Option<crate::live::LiveSink>,
}

impl Default for RecorderConfig {
    fn default() -> Self {
        Self {
            queue_capacity: 4096,
            flush_every: Duration::from_millis(250),
            poll: Duration::from_millis(5),
            compress: true,
            epoch_since_1970: Duration::ZERO,
            #[cfg(feature = "live")]
            live: None,
        }
    }
}

/// A channel's queue as the writer drains it, its encoding erased.
pub(crate) trait Source: Send + Sync {
    /// Pop every queued message, encode it into `buf` and hand it to `write` with its time.
    fn drain(&self, buf: &mut Vec<u8>, write: &mut dyn FnMut(u64, &[u8]));
}

struct Queue<E: Encoding>(Arc<ArrayQueue<(u64, E::Item)>>);

impl<E: Encoding> Source for Queue<E>
where
    E::Item: Sync,
{
    fn drain(&self, buf: &mut Vec<u8>, write: &mut dyn FnMut(u64, &[u8])) {
        while let Some((time, item)) = self.0.pop() {
            buf.clear();
            E::encode(&item, buf);
            write(time, buf);
        }
    }
}

/// A registered channel, as the writer needs it.
pub(crate) struct Registered {
    pub topic: Arc<str>,
    pub schema: Schema,
    pub dropped: Arc<AtomicU64>,
    pub source: Arc<dyn Source>,
}

/// Records that are not messages: written in order of arrival, never dropped.
pub(crate) enum Side {
    Attachment {
        name: String,
        media_type: String,
        time: u64,
        data: Vec<u8>,
    },
    Metadata {
        name: String,
        entries: BTreeMap<String, String>,
    },
}

/// What publishers and the writer share.
pub(crate) struct Shared {
    pub channels: Mutex<Vec<Registered>>,
    pub side: Mutex<Vec<Side>>,
    pub stop: AtomicBool,
    pub epoch_ns: u64,
    /// Each channel's queue length unless it asks for another.
    pub capacity: usize,
}

/// What a finished recording holds.
#[derive(Debug, Clone)]
pub struct Finished {
    /// The file.
    pub path: PathBuf,
    /// Messages written.
    pub messages: u64,
    /// Messages dropped because the queue was full, per topic (only topics that dropped any).
    pub dropped: Vec<(String, u64)>,
}

/// A recording in progress: one MCAP file and the thread that writes it.
///
/// Dropping it finishes the file as [`Recorder::finish`] does, ignoring errors.
pub struct Recorder {
    shared: Arc<Shared>,
    thread: Option<JoinHandle<Result<Finished, RecordError>>>,
    path: PathBuf,
}

impl std::fmt::Debug for Recorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recorder")
            .field("path", &self.path)
            .finish()
    }
}

impl Recorder {
    /// Start recording into a new file at `path` (an existing file is an error, never
    /// overwritten).
    pub fn create(path: &Path, config: RecorderConfig) -> Result<Self, RecordError> {
        let io = |source| RecordError::Io {
            path: path.to_path_buf(),
            source,
        };
        let file = File::options()
            .write(true)
            .create_new(true)
            .open(path)
            .map_err(io)?;
        let options = mcap::WriteOptions::new()
            .compression(config.compress.then_some(mcap::Compression::Zstd))
            .profile("rosie")
            .library(concat!("rosie-record ", env!("CARGO_PKG_VERSION")));
        let mcap = options
            .create(BufWriter::new(file))
            .map_err(|source| RecordError::Mcap {
                path: path.to_path_buf(),
                source,
            })?;
        let capacity = config.queue_capacity.max(1);
        let shared = Arc::new(Shared {
            channels: Mutex::new(Vec::new()),
            side: Mutex::new(Vec::new()),
            stop: AtomicBool::new(false),
            epoch_ns: u64::try_from(config.epoch_since_1970.as_nanos()).unwrap_or(u64::MAX),
            capacity,
        });
        let thread = {
            let shared = shared.clone();
            let path = path.to_path_buf();
            std::thread::Builder::new()
                .name("rosie-record".into())
                .spawn(move || writer::run(shared, mcap, path, config))
                .map_err(io)?
        };
        Ok(Self {
            shared,
            thread: Some(thread),
            path: path.to_path_buf(),
        })
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// A new channel on `topic` with `schema`, its queue holding
    /// [`RecorderConfig::queue_capacity`] messages. Its schema and channel records are in the
    /// file from here on, whether or not a message follows.
    pub fn channel<E: Encoding>(
        &self,
        topic: &str,
        schema: Schema,
    ) -> Result<Channel<E>, RecordError>
    where
        E::Item: Sync,
    {
        self.channel_with_capacity(topic, schema, self.shared.capacity)
    }

    /// A new channel whose queue holds `capacity` messages (allocated now, once: a channel fed
    /// from a real-time loop must not allocate when it publishes).
    pub fn channel_with_capacity<E: Encoding>(
        &self,
        topic: &str,
        schema: Schema,
        capacity: usize,
    ) -> Result<Channel<E>, RecordError>
    where
        E::Item: Sync,
    {
        let mut channels = lock(&self.shared.channels);
        let id = u16::try_from(channels.len()).map_err(|_| RecordError::TooManyChannels)?;
        let dropped = Arc::new(AtomicU64::new(0));
        let topic: Arc<str> = topic.into();
        let queue = Arc::new(ArrayQueue::new(capacity.max(1)));
        channels.push(Registered {
            topic: topic.clone(),
            schema,
            dropped: dropped.clone(),
            source: Arc::new(Queue::<E>(queue.clone())),
        });
        Ok(Channel {
            id,
            topic,
            queue,
            epoch_ns: self.shared.epoch_ns,
            dropped,
            _encoding: PhantomData,
        })
    }

    /// Attach a file's bytes (the tree's YAML, the scene) stamped `at` on the run's clock.
    pub fn attach(&self, name: &str, media_type: &str, at: Duration, data: Vec<u8>) {
        let time = self
            .shared
            .epoch_ns
            .saturating_add(u64::try_from(at.as_nanos()).unwrap_or(u64::MAX));
        lock(&self.shared.side).push(Side::Attachment {
            name: name.to_string(),
            media_type: media_type.to_string(),
            time,
            data,
        });
    }

    /// Add a metadata record (`name` and its key-value pairs: the run's settings, its outcome).
    pub fn metadata(&self, name: &str, entries: BTreeMap<String, String>) {
        lock(&self.shared.side).push(Side::Metadata {
            name: name.to_string(),
            entries,
        });
    }

    /// Write what is queued, the summary and the indexes, and close the file.
    pub fn finish(mut self) -> Result<Finished, RecordError> {
        self.stop()
    }

    fn stop(&mut self) -> Result<Finished, RecordError> {
        self.shared.stop.store(true, Ordering::Release);
        let Some(thread) = self.thread.take() else {
            return Err(RecordError::Io {
                path: self.path.clone(),
                source: std::io::Error::other("the recording was already finished"),
            });
        };
        thread.thread().unpark();
        thread.join().unwrap_or_else(|_| {
            Err(RecordError::Io {
                path: self.path.clone(),
                source: std::io::Error::other("the writer thread panicked"),
            })
        })
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        if self.thread.is_some() {
            let _ = self.stop();
        }
    }
}

/// A poisoned registry is still consistent (every push is one complete element).
pub(crate) fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}
