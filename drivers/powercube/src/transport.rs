//! The link to the modules, as the backend sees it: send one request to one module, wait a
//! bounded wall time for whatever answer comes next.
//!
//! A trait so the same backend runs over the RS-232 line ([`SerialTransport`](crate::SerialTransport)),
//! over SocketCAN (`CanTransport`, feature `socketcan`) or over a test's own link. Implementations
//! swallow corrupt frames (logging them) and keep reading, because on a shared bus one bad frame
//! must not cost more than itself; only a dead link is an error.

use std::time::Duration;

use crate::ModuleId;
use crate::message::{Reply, Request};

/// Whether a read that failed with `e` only ended without data (its timeout passed, or a signal
/// came) and is simply tried again: the one rule of the serial and CAN links and the peer.
pub(crate) fn nothing_yet(e: &std::io::Error) -> bool {
    use std::io::ErrorKind::{Interrupted, TimedOut, WouldBlock};
    matches!(e.kind(), TimedOut | WouldBlock | Interrupted)
}

/// A link that carries requests to modules and their replies back.
pub trait Transport: Send {
    /// Sends `request` to `module`.
    fn send(&mut self, module: ModuleId, request: &Request) -> Result<(), TransportError>;

    /// The next reply from any module, waiting at most `timeout` (wall time); `None` when nothing
    /// valid arrived in time.
    fn receive(&mut self, timeout: Duration) -> Result<Option<(ModuleId, Reply)>, TransportError>;

    /// What the link is (`"serial /dev/ttyS0"`), for error messages.
    fn describe(&self) -> String;
}

/// The link itself failed.
#[derive(Debug, thiserror::Error)]
pub enum TransportError {
    /// An I/O error on the port or socket.
    #[error("{link}: {source}")]
    Io {
        /// Which link.
        link: String,
        /// What the OS reported.
        #[source]
        source: std::io::Error,
    },
    /// The serial port could not be opened or configured.
    #[error("{link}: {source}")]
    Serial {
        /// Which port.
        link: String,
        /// What the serial layer reported.
        #[source]
        source: serialport::Error,
    },
}

impl Transport for Box<dyn Transport> {
    fn send(&mut self, module: ModuleId, request: &Request) -> Result<(), TransportError> {
        (**self).send(module, request)
    }

    fn receive(&mut self, timeout: Duration) -> Result<Option<(ModuleId, Reply)>, TransportError> {
        (**self).receive(timeout)
    }

    fn describe(&self) -> String {
        (**self).describe()
    }
}
