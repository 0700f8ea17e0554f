//! Waiting for a `oneshot` answer from a synchronous method.
//!
//! `PanTilt::command` and `stop` are synchronous, yet may be called from inside an async task
//! (tokio's `blocking_recv` panics there). Parking the calling thread on a minimal waker works
//! the same everywhere: the I/O thread's answer (or its dropping the sender) unparks it. The wait
//! is bounded because the I/O thread bounds every exchange by the answer timeout.

use std::future::Future;
use std::pin::pin;
use std::sync::Arc;
use std::task::{Context, Poll, Wake, Waker};
use std::thread::Thread;

use tokio::sync::oneshot;

struct Unpark(Thread);

impl Wake for Unpark {
    fn wake(self: Arc<Self>) {
        self.0.unpark();
    }

    fn wake_by_ref(self: &Arc<Self>) {
        self.0.unpark();
    }
}

/// Blocks the calling thread until `rx` resolves.
pub(crate) fn wait<T>(rx: oneshot::Receiver<T>) -> Result<T, oneshot::error::RecvError> {
    let waker = Waker::from(Arc::new(Unpark(std::thread::current())));
    let mut cx = Context::from_waker(&waker);
    let mut rx = pin!(rx);
    loop {
        match rx.as_mut().poll(&mut cx) {
            Poll::Ready(result) => return result,
            Poll::Pending => std::thread::park(),
        }
    }
}
