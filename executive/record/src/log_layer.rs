//! The tracing log as `foxglove.Log` messages, for Foxglove's Log panel.

use std::fmt::Write as _;
use std::sync::{Arc, RwLock};
use std::time::Duration;

use foxglove::messages::Log;
use foxglove::messages::log::Level as LogLevel;
use tracing::field::{Field, Visit};
use tracing::{Event, Level, Subscriber};
use tracing_subscriber::layer::Context;

use crate::channel::Channel;
use crate::encoding::Protobuf;

/// Where the lines go once a recording starts, and the run's clock that stamps them.
struct Target {
    channel: Channel<Protobuf<Log>>,
    clock: Arc<dyn Fn() -> Duration + Send + Sync>,
    epoch_ns: u64,
}

thread_local! {
    /// The recording this thread's lines go to, ahead of the process's ([`LogLayer::connect_thread`]).
    static THREAD_TARGET: std::cell::RefCell<Option<Target>> = const { std::cell::RefCell::new(None) };
}

/// Until dropped, this thread's log lines go to its own recording ([`LogLayer::connect_thread`]).
#[derive(Debug)]
pub struct ThreadLines(());

impl Drop for ThreadLines {
    fn drop(&mut self) {
        THREAD_TARGET.with(|t| t.borrow_mut().take());
    }
}

/// A `tracing` layer that copies every event into a recording's `foxglove.Log` channel.
///
/// It is installed with the program's subscriber, before any recording exists, and records
/// nothing until [`LogLayer::connect`] (the process's lines, one run) or
/// [`LogLayer::connect_thread`] (one thread's lines: an experiment's trials run side by side,
/// each on its own thread, each into its own log); clones share the connection.
#[derive(Clone, Default)]
pub struct LogLayer {
    target: Arc<RwLock<Option<Target>>>,
}

impl std::fmt::Debug for LogLayer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LogLayer").finish_non_exhaustive()
    }
}

impl LogLayer {
    /// A layer with no recording yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Send the lines to `channel` from now on, stamped with `clock` (the run's clock: the
    /// time since its epoch, which the recording adds to its own).
    pub fn connect(
        &self,
        channel: Channel<Protobuf<Log>>,
        clock: Arc<dyn Fn() -> Duration + Send + Sync>,
    ) {
        let epoch_ns = channel.epoch_ns;
        *self.target.write().unwrap_or_else(|e| e.into_inner()) = Some(Target {
            channel,
            clock,
            epoch_ns,
        });
    }

    /// Send this thread's lines to `channel` until the returned guard is dropped, stamped with
    /// `clock`; other threads' lines go on as before.
    pub fn connect_thread(
        channel: Channel<Protobuf<Log>>,
        clock: Arc<dyn Fn() -> Duration + Send + Sync>,
    ) -> ThreadLines {
        let epoch_ns = channel.epoch_ns;
        THREAD_TARGET.with(|t| {
            *t.borrow_mut() = Some(Target {
                channel,
                clock,
                epoch_ns,
            })
        });
        ThreadLines(())
    }

    /// Stop sending lines (the recording is about to finish).
    pub fn disconnect(&self) {
        *self.target.write().unwrap_or_else(|e| e.into_inner()) = None;
    }
}

/// Collects an event's message and its other fields as `key=value`.
#[derive(Default)]
struct Line {
    message: String,
    fields: String,
}

impl Visit for Line {
    fn record_debug(&mut self, field: &Field, value: &dyn std::fmt::Debug) {
        if field.name() == "message" {
            let _ = write!(self.message, "{value:?}");
        } else {
            let _ = write!(self.fields, " {}={value:?}", field.name());
        }
    }
    fn record_str(&mut self, field: &Field, value: &str) {
        if field.name() == "message" {
            self.message.push_str(value);
        } else {
            let _ = write!(self.fields, " {}={value}", field.name());
        }
    }
}

impl<S: Subscriber> tracing_subscriber::Layer<S> for LogLayer {
    fn on_event(&self, event: &Event<'_>, _ctx: Context<'_, S>) {
        let on_thread = THREAD_TARGET.with(|t| {
            t.borrow().as_ref().map(|target| {
                record(target, event);
            })
        });
        if on_thread.is_some() {
            return;
        }
        let guard = self.target.read().unwrap_or_else(|e| e.into_inner());
        if let Some(target) = guard.as_ref() {
            record(target, event);
        }
    }
}

/// One event as a `foxglove.Log` message on `target`.
fn record(target: &Target, event: &Event<'_>) {
    let mut line = Line::default();
    event.record(&mut line);
    line.message.push_str(&line.fields);
    let meta = event.metadata();
    let level = match *meta.level() {
        Level::ERROR => LogLevel::Error,
        Level::WARN => LogLevel::Warning,
        Level::INFO => LogLevel::Info,
        Level::DEBUG | Level::TRACE => LogLevel::Debug,
    };
    let at = (target.clock)();
    let ns = target
        .epoch_ns
        .saturating_add(u64::try_from(at.as_nanos()).unwrap_or(u64::MAX));
    let log = Log {
        timestamp: foxglove::messages::Timestamp::new_checked(
            u32::try_from(ns / 1_000_000_000).unwrap_or(u32::MAX),
            (ns % 1_000_000_000) as u32,
        ),
        level: level as i32,
        message: line.message,
        name: meta.target().to_string(),
        file: meta.file().unwrap_or_default().to_string(),
        line: meta.line().unwrap_or_default(),
    };
    target.channel.log(at, log);
}
