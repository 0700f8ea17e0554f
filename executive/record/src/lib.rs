//! Mission recording: every run to one MCAP file that Foxglove and the `rosie log` commands read.
//!
//! Publishers never wait on the file. A [`Channel`] encodes nothing on the caller's thread: it
//! boxes the message and pushes it into one bounded lock-free queue (`crossbeam-queue`'s
//! `ArrayQueue`); a writer thread drains the queue, encodes each message (JSON for our own types,
//! protobuf for Foxglove's well-known schemas) and writes it with the `mcap` crate. A full queue
//! drops the message and counts it against its channel; the counts go into the file's
//! `rosie.recording` metadata when it is finished, so a reader knows what is missing.
//!
//! Crash safety: the writer closes a chunk at least every [`RecorderConfig::flush_every`] of wall
//! time, so a killed process leaves every closed chunk readable, and [`recover`] rewrites such a
//! cut file into a valid, indexed one.
//!
//! Nothing here knows robots or trees: the crates that own the data declare their channels
//! (the tree's in the executive, the arm's and the camera's beside their drivers).

#![warn(missing_docs)]

mod channel;
mod encoding;
mod error;
mod linear;
#[cfg(feature = "live")]
mod live;
mod log_layer;
mod recorder;
mod recover;
mod summary;
mod writer;

pub use channel::Channel;
pub use encoding::{Encoding, Json, Protobuf, Schema};
pub use error::RecordError;
pub use foxglove::Decode;
pub use foxglove::messages;
#[cfg(feature = "live")]
pub use live::{Live, LiveSink};
pub use log_layer::{LogLayer, ThreadLines};
pub use recorder::{Finished, Recorder, RecorderConfig};
pub use recover::{Recovered, recover};
pub use summary::{
    ChannelSummary, ReadMessage, RecordingSummary, read_attachment, read_messages, read_summary,
};
