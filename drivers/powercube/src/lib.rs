//! The Amtec PW-070 pan-tilt head (two Amtec/Schunk PowerCube modules) over the modules' own
//! protocol, and a simulated pair of modules to test it against.
//!
//! Layers, each its own module, so that the bytes, the meaning and the timing can be checked
//! separately:
//!
//! - [`frame`] (with its streaming [`FrameDecoder`](frame::FrameDecoder)): the RS-232 framing (STX, header, data, BCC, ETX, escapes),
//!   with the reading of the checksum and of the module's answer header documented there.
//! - [`Request`] / [`Reply`]: the commands used here (Reset, Home, Halt, SetExtended,
//!   GetExtended, SetMotion FRAMP) and the modules' acknowledges, over a frame's data bytes.
//! - [`Transport`]: a link that carries them: [`SerialTransport`] (38400 baud 8N1) and, with the
//!   `socketcan` feature, `CanTransport` (identifiers 0x0A0 ack, 0x0C0 get, 0x0E0 put, 0x100
//!   all, plus the module id).
//! - [`PowerCubePanTilt`]: the [`rosie_drivers::PanTilt`] backend: an I/O thread owning the
//!   link (wall time), `move_to` waiting on the run's clock.
//! - [`ModulePeer`]: two simulated modules on a pseudo-terminal with any `PanTilt` behind them,
//!   for tests here and elsewhere and for a loopback mission.
//! - [`probe`] / [`probe_module`]: what a hardware check prints about each module.

#![warn(missing_docs)]

mod backend;
mod bus;
#[cfg(feature = "socketcan")]
mod can;
mod config;
mod cube_state;
mod decoder;
pub mod frame;
mod message;
mod module_id;
mod peer;
mod probe;
mod serial;
mod transport;

pub use backend::{OpenError, PowerCubePanTilt};
#[cfg(feature = "socketcan")]
pub use can::{CAN_ACK, CAN_ALL, CAN_GET, CAN_PUT, CanTransport, request_id};
pub use config::{AxisConfig, AxisSign, PowerCubeConfig};
pub use cube_state::CubeState;
pub use message::{Command, MessageError, Param, Reply, Request};
pub use module_id::{InvalidModuleId, ModuleId};
pub use peer::{ModulePeer, PeerConfig, PeerError, PeerStats};
pub use probe::{ModuleReport, probe, probe_module};
pub use serial::{BAUD_RATE, SerialTransport};
pub use transport::{Transport, TransportError};
