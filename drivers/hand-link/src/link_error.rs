//! Why a link could not be set up or used: socket and thread failures, with the address and the
//! operation, so a `check-hardware` run or a peer process says exactly what to fix.

use std::io;
use std::net::SocketAddr;

/// A failure of the link's socket or threads (not of a datagram: see
/// [`CodecError`](crate::CodecError)).
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    /// The local UDP address could not be bound (in use, not on this host, no permission).
    #[error("cannot bind UDP socket to {addr}: {source}")]
    Bind {
        /// The address asked for.
        addr: SocketAddr,
        /// What the operating system said.
        source: io::Error,
    },
    /// A socket option or query failed.
    #[error("UDP socket: cannot {what}: {source}")]
    Socket {
        /// What was being done (`"set the read timeout"`, ...).
        what: &'static str,
        /// What the operating system said.
        source: io::Error,
    },
    /// A datagram could not be sent.
    #[error("cannot send to {to}: {source}")]
    Send {
        /// The destination.
        to: SocketAddr,
        /// What the operating system said.
        source: io::Error,
    },
    /// A link thread could not be started.
    #[error("cannot start the {thread} thread: {source}")]
    Spawn {
        /// Which thread.
        thread: &'static str,
        /// What the operating system said.
        source: io::Error,
    },
    /// A configuration value that cannot work (a zero interval, a drop fraction outside 0..=1).
    #[error("invalid link configuration: {reason}")]
    Config {
        /// What is wrong, with the value.
        reason: String,
    },
}
