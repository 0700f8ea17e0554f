//! The KUKA LWR-4 over the Fast Research Interface (FRI 1.x): the datagrams, the remote side the
//! executive runs, and a simulated controller to test it against.
//!
//! - The codec ([`Measurement`], [`Command`]): the exact 916- and 376-byte layouts of
//!   hardware.md, every field, little-endian, refused unless the length, `packetSize` and
//!   `datagramId` are right.
//! - [`FriArm`]: the [`rosie_drivers::Arm`] on the real robot. The controller's datagrams pace
//!   it; it answers every one, enters and leaves command mode through the KRL handshake
//!   ([`KrlRequests`]), checks each command before it is sent ([`CommandGuard`]) and stops the
//!   arm on a run of lost datagrams or a quality drop.
//! - [`ControllerPeer`]: the robot's side, with any arm behind it (the simulator's), for tests
//!   and `rosie peer fri`, with injectable loss, delay, reordering and quality drops.

#![warn(missing_docs)]

mod command;
mod config;
mod error;
mod guard;
mod handshake;
mod header;
mod krl;
mod link;
mod measurement;
mod modes;
pub mod peer;
mod remote;
mod wire;

pub use command::{COMMAND_ID, COMMAND_SIZE, Command, CommandFlags};
pub use config::FriConfig;
pub use error::DecodeError;
pub use guard::{Checked, CommandGuard, Reference};
pub use handshake::{KrlRequests, ModeRequest};
pub use header::{Header, seq_ahead};
pub use krl::KrlData;
pub use link::{LinkMonitor, LinkReport};
pub use measurement::{Interface, MEASUREMENT_ID, MEASUREMENT_SIZE, Measurement, Robot};
pub use modes::{ControlMode, FriState, Quality};
pub use peer::ControllerPeer;
pub use remote::{FriArm, FriError};
