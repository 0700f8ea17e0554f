//! The SocketCAN transport (feature `socketcan`): the same requests and replies as on the serial
//! line, one per classic CAN frame, the module id added to the group identifier:
//!
//! | identifier      | carries                                                    |
//! |-----------------|------------------------------------------------------------|
//! | `0x0A0 + id`    | a module's answer (ack)                                    |
//! | `0x0C0 + id`    | GetExtended (get)                                          |
//! | `0x0E0 + id`    | Reset, Home, Halt, SetExtended, SetMotion (put)            |
//! | `0x100`         | a command to every module at once (all), no answers        |
//!
//! As in libm5api (`MSGID_ACK`, `MSGID_GET`, `MSGID_SET`, `MSGID_ALL`). The bus runs at the
//! modules' bit rate, set on the interface (`ip link set can0 type can bitrate 500000`), not here.

use std::io::ErrorKind;
use std::time::{Duration, Instant};

use socketcan::{CanFrame, CanSocket, EmbeddedFrame, Frame as _, Socket, StandardId};

use crate::ModuleId;
use crate::message::{Reply, Request};
use crate::transport::{Transport, TransportError, nothing_yet};

/// Identifier group of module answers.
pub const CAN_ACK: u16 = 0x0A0;
/// Identifier group of GetExtended requests.
pub const CAN_GET: u16 = 0x0C0;
/// Identifier group of every other request.
pub const CAN_PUT: u16 = 0x0E0;
/// Identifier of a command to all modules.
pub const CAN_ALL: u16 = 0x100;

/// A PowerCube bus on a SocketCAN interface.
pub struct CanTransport {
    socket: CanSocket,
    name: String,
}

impl std::fmt::Debug for CanTransport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CanTransport")
            .field("interface", &self.name)
            .finish()
    }
}

/// The CAN identifier a request to `module` goes out with.
pub fn request_id(module: ModuleId, request: &Request) -> u16 {
    let group = match request {
        Request::GetExtended { .. } => CAN_GET,
        _ => CAN_PUT,
    };
    group + u16::from(module.get())
}

impl CanTransport {
    /// Opens the interface `ifname` (`can0`, `vcan0`).
    pub fn open(ifname: &str) -> Result<Self, TransportError> {
        let name = format!("can {ifname}");
        let socket = CanSocket::open(ifname).map_err(|source| TransportError::Io {
            link: name.clone(),
            source,
        })?;
        Ok(CanTransport { socket, name })
    }

    fn io_error(&self, source: std::io::Error) -> TransportError {
        TransportError::Io {
            link: self.name.clone(),
            source,
        }
    }

    fn write(&self, id: u16, request: &Request) -> Result<(), TransportError> {
        let payload = request.to_payload();
        let frame = StandardId::new(id)
            .and_then(|id| CanFrame::new(id, payload.as_slice()))
            .ok_or_else(|| {
                self.io_error(std::io::Error::new(
                    ErrorKind::InvalidInput,
                    format!("no CAN frame for identifier 0x{id:03x}"),
                ))
            })?;
        self.socket
            .write_frame(&frame)
            .map_err(|e| self.io_error(e))
    }

    /// Sends `request` to every module at once (identifier 0x100); modules do not answer it.
    pub fn send_all(&mut self, request: &Request) -> Result<(), TransportError> {
        self.write(CAN_ALL, request)
    }
}

impl Transport for CanTransport {
    fn send(&mut self, module: ModuleId, request: &Request) -> Result<(), TransportError> {
        self.write(request_id(module, request), request)
    }

    fn receive(&mut self, timeout: Duration) -> Result<Option<(ModuleId, Reply)>, TransportError> {
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Ok(None);
            }
            let frame = match self.socket.read_frame_timeout(left) {
                Ok(f) => f,
                Err(e) if nothing_yet(&e) => {
                    continue;
                }
                Err(e) => return Err(self.io_error(e)),
            };
            let CanFrame::Data(data) = frame else {
                continue;
            };
            if data.is_extended() {
                continue;
            }
            let id = data.raw_id();
            let Some(offset) = id
                .checked_sub(u32::from(CAN_ACK))
                .filter(|o| *o <= u32::from(ModuleId::MAX))
            else {
                continue; // Requests (ours or another host's) and other traffic.
            };
            // `offset <= 31` here.
            let Ok(module) = ModuleId::new(offset as u8) else {
                continue;
            };
            match Reply::from_payload(data.data()) {
                Ok(reply) => return Ok(Some((module, reply))),
                Err(e) => tracing::warn!("{}: skipping a frame of module {module}: {e}", self.name),
            }
        }
    }

    fn describe(&self) -> String {
        self.name.clone()
    }
}
