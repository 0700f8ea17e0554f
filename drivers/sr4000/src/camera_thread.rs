//! The dedicated camera thread: it loads the library, opens the camera, takes frames on request
//! and closes the camera, so every libmesasr call happens on this one thread.
//!
//! Requests arrive on a std channel in order. A capture request whose requester has stopped
//! listening, or that the watchdog already answered with a timeout, is skipped without touching
//! the camera, so a backlog left by a camera that hung drains at once when it recovers. Closing
//! is a request too (queued behind captures already sent); the thread drops its session, which
//! calls `SR_Close`, and acknowledges, so [`CameraThread::close`] can wait for it with a bound
//! and never hang a `Drop` on a wedged library call.

use std::sync::Arc;
use std::sync::mpsc::{self, RecvTimeoutError};
use std::thread::{self, JoinHandle};
use std::time::Duration;

use rosie_time::Clock;

use crate::config::Sr4000Config;
use crate::error::Sr4000Error;
use crate::reply::ReplySlot;
use crate::session::{CameraInfo, Session};

/// What the camera thread is asked to do.
enum Request {
    /// Take one frame and answer the slot.
    Capture(Arc<ReplySlot>),
    /// Close the camera, stop, and say so on the sender.
    Close(mpsc::Sender<()>),
}

/// The handle of a running camera thread.
pub(crate) struct CameraThread {
    requests: mpsc::Sender<Request>,
    handle: Option<JoinHandle<()>>,
}

impl CameraThread {
    /// Starts the thread and waits (at most `config.open_timeout`, wall time) until the camera
    /// is open and configured.
    pub(crate) fn open(
        config: Sr4000Config,
        clock: Arc<dyn Clock>,
    ) -> Result<(CameraThread, CameraInfo), Sr4000Error> {
        let address = config.address.to_string();
        let open_timeout = config.open_timeout;
        let (opened_tx, opened_rx) = mpsc::channel();
        let (requests, requests_rx) = mpsc::channel();
        let handle = thread::Builder::new()
            .name("sr4000".into())
            .spawn(move || {
                let mut session = match Session::open(&config) {
                    Ok((session, info)) => {
                        if opened_tx.send(Ok(info)).is_err() {
                            // The opener gave up waiting: close again (drop) and stop.
                            return;
                        }
                        session
                    }
                    Err(e) => {
                        let _ = opened_tx.send(Err(e));
                        return;
                    }
                };
                let mut acknowledge = None;
                for request in requests_rx {
                    match request {
                        Request::Capture(slot) => {
                            if slot.is_wanted() {
                                slot.answer(session.capture(&clock));
                            }
                        }
                        Request::Close(ack) => {
                            acknowledge = Some(ack);
                            break;
                        }
                    }
                }
                drop(session);
                if let Some(ack) = acknowledge {
                    let _ = ack.send(());
                }
            })
            .map_err(|e| Sr4000Error::Open {
                address: address.clone(),
                reason: format!("cannot start the camera thread: {e}"),
            })?;
        match opened_rx.recv_timeout(open_timeout) {
            Ok(Ok(info)) => Ok((
                CameraThread {
                    requests,
                    handle: Some(handle),
                },
                info,
            )),
            Ok(Err(e)) => {
                // The thread returns right after sending its error.
                let _ = handle.join();
                Err(e)
            }
            Err(RecvTimeoutError::Timeout) => Err(Sr4000Error::Open {
                address,
                reason: format!(
                    "no answer from the library within {open_timeout:?} (`open_timeout`)"
                ),
            }),
            Err(RecvTimeoutError::Disconnected) => Err(Sr4000Error::Open {
                address,
                reason: "the camera thread stopped while opening".into(),
            }),
        }
    }

    /// Queues a capture; false if the thread is gone.
    pub(crate) fn capture(&self, slot: Arc<ReplySlot>) -> bool {
        self.requests.send(Request::Capture(slot)).is_ok()
    }

    /// Asks the thread to close the camera and waits up to `wait` (wall time) for it; a thread
    /// still blocked in the library after that is left to finish on its own.
    pub(crate) fn close(&mut self, wait: Duration) {
        let (ack, closed) = mpsc::channel();
        let _ = self.requests.send(Request::Close(ack));
        match closed.recv_timeout(wait) {
            Ok(()) | Err(RecvTimeoutError::Disconnected) => {
                if let Some(handle) = self.handle.take() {
                    let _ = handle.join();
                }
            }
            Err(RecvTimeoutError::Timeout) => {
                tracing::warn!(
                    ?wait,
                    "the SR4000 camera thread did not close in time; leaving it to finish"
                );
            }
        }
    }
}
