//! The DLR-HIT hand over UDP: a hand controller serves the hand on the network, and this crate
//! is both ends of that link.
//!
//! The seed robot's hand controller protocol is not public, so the datagram layout here is **our
//! own**, designed for the job (the tables are in `PROTOCOL.md` beside this crate's manifest):
//! two fixed-size little-endian datagrams, each opened by a magic (`"HAND"`), a protocol
//! version, a kind and a wrapping u32 sequence number, and closed by a CRC-32 of everything
//! before it, so a corrupt, truncated or foreign datagram is rejected with a [`CodecError`] that
//! says what and where.
//!
//! - [`StateDatagram`] (controller to remote, 136 bytes): the controller's time, the 13 joint
//!   positions, 12 joint torques, blocked bits, settled, the [`FaultFlags`] and the sequence of
//!   the last command applied, which is how a remote knows a reading reflects its command.
//! - [`CommandDatagram`] (remote to controller, 72 bytes): a [`Command`] (move with 13 targets
//!   and a force limit, stop, or ping).
//! - [`UdpHand`]: the [`rosie_drivers::Hand`] backend, configured by [`UdpHandConfig`]; its
//!   link thread keeps the latest reading for a lock-free `state()` and re-sends commands until
//!   acknowledged; [`LinkStats`] counts what it saw.
//! - [`probe`]: one-shot check of a controller for a `check-hardware` command ([`ProbeReport`]).
//! - [`HandPeer`]: plays the controller over loopback with any `Hand` behind it (the simulator's),
//!   with seeded datagram loss and silence as injected faults ([`PeerConfig`], [`PeerStats`]).
//!
//! Time: readings are stamped with the run's [`rosie_time::Clock`] at reception, `move_to` waits
//! on that clock; staleness, re-sends and the probe are wall-time I/O matters.

#![warn(missing_docs)]

mod codec_error;
mod command_datagram;
mod config;
mod faults;
mod frame;
mod link;
mod link_error;
mod link_stats;
mod peer;
mod probe;
mod sequence;
mod state_datagram;
mod udp_hand;

pub use codec_error::CodecError;
pub use command_datagram::{Command, CommandDatagram};
pub use config::UdpHandConfig;
pub use faults::FaultFlags;
pub use frame::{MAGIC, VERSION};
pub use link_error::LinkError;
pub use link_stats::LinkStats;
pub use peer::{DEFAULT_PUBLISH_RATE_HZ, HandPeer, PeerConfig, PeerStats, Published};
pub use probe::{ProbeError, ProbeReport, probe};
pub use sequence::{REORDER_WINDOW, Sequence};
pub use state_datagram::StateDatagram;
pub use udp_hand::UdpHand;
