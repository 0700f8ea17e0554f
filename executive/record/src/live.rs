//! The live view: the recording's channels served over the Foxglove WebSocket protocol while
//! the mission runs, with the `foxglove` crate's server, so Foxglove connects and shows the
//! mission as it happens.
//!
//! The server is a sink of the writer thread: every message the writer puts in the file it also
//! hands the server, already encoded, so the publishers (the arm's cycle, the tree) do exactly
//! what they do without it. The server binds loopback unless told otherwise.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use foxglove::websocket::{ChannelView, Client, ServerListener};
use foxglove::{Context, PartialMetadata, RawChannel, WebSocketServer, WebSocketServerHandle};

use crate::encoding::Schema;
use crate::error::RecordError;

/// Notes the first subscription, for [`Live::wait_for_subscriber`].
struct FirstSubscriber(Arc<AtomicBool>);

impl ServerListener for FirstSubscriber {
    fn on_subscribe(&self, _client: Client, _channel: ChannelView) {
        self.0.store(true, Ordering::Release);
    }
}

/// A running live server.
pub struct Live {
    context: Arc<Context>,
    server: Option<WebSocketServerHandle>,
    subscribed: Arc<AtomicBool>,
}

impl std::fmt::Debug for Live {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Live").field("port", &self.port()).finish()
    }
}

impl Live {
    /// Serve on `host:port` (port 0: any free port). Starts the server's own runtime threads;
    /// call it outside any async runtime.
    pub fn start(host: &str, port: u16) -> Result<Self, RecordError> {
        let context = Context::new();
        let subscribed = Arc::new(AtomicBool::new(false));
        let server = WebSocketServer::new()
            .context(&context)
            .name("rosie")
            .bind(host, port)
            .listener(Arc::new(FirstSubscriber(subscribed.clone())))
            .start_blocking()
            .map_err(|e| RecordError::Live(e.to_string()))?;
        Ok(Self {
            context,
            server: Some(server),
            subscribed,
        })
    }

    /// The port it listens on.
    pub fn port(&self) -> u16 {
        self.server.as_ref().map_or(0, WebSocketServerHandle::port)
    }

    /// Wait (blocking) until a client subscribes to a channel, at most `timeout`; whether one
    /// did.
    pub fn wait_for_subscriber(&self, timeout: Duration) -> bool {
        let end = Instant::now() + timeout;
        while !self.subscribed.load(Ordering::Acquire) {
            if Instant::now() >= end {
                return false;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        true
    }

    /// The sink the recorder's writer feeds.
    pub fn sink(&self) -> LiveSink {
        LiveSink {
            context: self.context.clone(),
        }
    }
}

impl Drop for Live {
    fn drop(&mut self) {
        if let Some(server) = self.server.take() {
            server.stop().wait_blocking();
        }
    }
}

/// The writer's side of a live server: its channels mirror the recording's.
#[derive(Clone)]
pub struct LiveSink {
    context: Arc<Context>,
}

impl std::fmt::Debug for LiveSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LiveSink").finish_non_exhaustive()
    }
}

impl LiveSink {
    /// The server's channel for a recording channel (`None` if the server refused it).
    pub(crate) fn channel(&self, topic: &str, schema: &Schema) -> Option<Arc<RawChannel>> {
        self.context
            .channel_builder(topic)
            .message_encoding(schema.message_encoding)
            .schema(foxglove::Schema::new(
                schema.name.clone(),
                schema.encoding,
                schema.data.clone(),
            ))
            .build_raw()
            .ok()
    }
}

/// Hand one encoded message to the server.
pub(crate) fn publish(channel: &RawChannel, time: u64, bytes: &[u8]) {
    channel.log_with_meta(bytes, PartialMetadata::with_log_time(time));
}
