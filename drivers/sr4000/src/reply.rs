//! The answer to one capture request, and the wall-clock watchdog that answers "timed out" when
//! the camera thread has not answered in time.
//!
//! A capture is answered exactly once, by whichever comes first: the camera thread with its
//! frame (or error), or the watchdog when the request's wall-clock deadline passes. Both take
//! the one `oneshot::Sender` out of the shared [`ReplySlot`], so the loser finds it empty. The
//! watchdog is its own thread because the camera thread may be blocked inside `SR_Acquire`
//! (a camera that stopped answering) and cannot time itself out; and because capture futures
//! must work under any executor, no runtime timer is used: the requester only awaits a
//! `tokio::sync::oneshot`, which needs none. The deadline is wall time on purpose: it bounds an
//! I/O wait on real hardware, which a virtual run clock would not advance.

use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread;
use std::time::{Duration, Instant};

use rosie_drivers::{DriverError, RangeFrame};
use tokio::sync::oneshot;

/// What a capture resolves to.
pub(crate) type Reply = Result<RangeFrame, DriverError>;

/// The single answer to one capture request.
#[derive(Debug)]
pub(crate) struct ReplySlot(Mutex<Option<oneshot::Sender<Reply>>>);

impl ReplySlot {
    /// A fresh slot and the receiver its answer arrives on.
    pub(crate) fn new() -> (Arc<ReplySlot>, oneshot::Receiver<Reply>) {
        let (tx, rx) = oneshot::channel();
        (Arc::new(ReplySlot(Mutex::new(Some(tx)))), rx)
    }

    /// Sends `reply` if nobody has answered yet; whether it was delivered.
    pub(crate) fn answer(&self, reply: Reply) -> bool {
        let sender = self.0.lock().unwrap_or_else(PoisonError::into_inner).take();
        sender.is_some_and(|tx| tx.send(reply).is_ok())
    }

    /// Whether an answer is still awaited: not yet answered, and the requester still listening
    /// (a cancelled capture drops its receiver).
    pub(crate) fn is_wanted(&self) -> bool {
        self.0
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .as_ref()
            .is_some_and(|tx| !tx.is_closed())
    }
}

/// One armed deadline.
struct Armed {
    deadline: Instant,
    after: Duration,
    slot: Arc<ReplySlot>,
}

/// The watchdog thread's handle; dropping it stops the thread.
pub(crate) struct Watchdog {
    tx: mpsc::Sender<Armed>,
}

impl Watchdog {
    /// Starts the watchdog thread.
    pub(crate) fn spawn() -> std::io::Result<Watchdog> {
        let (tx, rx) = mpsc::channel::<Armed>();
        thread::Builder::new()
            .name("sr4000-watchdog".into())
            .spawn(move || run(&rx))?;
        Ok(Watchdog { tx })
    }

    /// Answers `slot` with a timeout once `after` (wall time) has passed, unless it has been
    /// answered by then; false if the watchdog thread is gone.
    pub(crate) fn arm(&self, after: Duration, slot: Arc<ReplySlot>) -> bool {
        let deadline = Instant::now()
            .checked_add(after)
            .unwrap_or_else(|| Instant::now() + Duration::from_secs(86_400));
        self.tx
            .send(Armed {
                deadline,
                after,
                slot,
            })
            .is_ok()
    }
}

/// The watchdog loop: sleep until the earliest deadline or a new request, fire what is due,
/// forget what was answered; ends when the [`Watchdog`] is dropped.
fn run(rx: &mpsc::Receiver<Armed>) {
    let mut armed: Vec<Armed> = Vec::new();
    loop {
        let now = Instant::now();
        armed.retain(|a| {
            if !a.slot.is_wanted() {
                return false;
            }
            if a.deadline <= now {
                a.slot.answer(Err(DriverError::Timeout {
                    device: "camera",
                    what: "a frame",
                    after: a.after,
                }));
                return false;
            }
            true
        });
        let next = armed.iter().map(|a| a.deadline).min();
        let received = match next {
            Some(deadline) => rx.recv_timeout(deadline.saturating_duration_since(Instant::now())),
            None => rx.recv().map_err(|_| RecvTimeoutError::Disconnected),
        };
        match received {
            Ok(a) => armed.push(a),
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => return,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_slot_is_answered_once() {
        let (slot, mut rx) = ReplySlot::new();
        assert!(slot.is_wanted());
        assert!(slot.answer(Err(DriverError::ConnectionLost {
            device: "camera",
            reason: "first".into()
        })));
        assert!(!slot.is_wanted());
        assert!(!slot.answer(Err(DriverError::ConnectionLost {
            device: "camera",
            reason: "second".into()
        })));
        match rx.try_recv() {
            Ok(Err(DriverError::ConnectionLost { reason, .. })) => assert_eq!(reason, "first"),
            other => panic!("unexpected {other:?}"),
        }
    }

    #[test]
    fn a_dropped_receiver_is_not_wanted() {
        let (slot, rx) = ReplySlot::new();
        drop(rx);
        assert!(!slot.is_wanted());
    }

    #[test]
    fn the_watchdog_times_out_an_unanswered_slot() {
        let watchdog = Watchdog::spawn().unwrap();
        let (slot, rx) = ReplySlot::new();
        assert!(watchdog.arm(Duration::from_millis(20), slot));
        // Blocks this test thread until the watchdog answers (no timing asserted).
        let reply = rx.blocking_recv().unwrap();
        assert_eq!(
            reply,
            Err(DriverError::Timeout {
                device: "camera",
                what: "a frame",
                after: Duration::from_millis(20)
            })
        );
    }

    #[test]
    fn the_watchdog_leaves_an_answered_slot_alone() {
        let watchdog = Watchdog::spawn().unwrap();
        let (slot, mut rx) = ReplySlot::new();
        assert!(watchdog.arm(Duration::from_secs(3600), slot.clone()));
        assert!(slot.answer(Err(DriverError::ConnectionLost {
            device: "camera",
            reason: "answered".into()
        })));
        assert!(matches!(
            rx.try_recv(),
            Ok(Err(DriverError::ConnectionLost { .. }))
        ));
    }
}
