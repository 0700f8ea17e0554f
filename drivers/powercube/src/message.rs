//! The commands this driver sends and the answers a module gives, as typed values over a frame's
//! data bytes.
//!
//! Data layouts (command byte first, floats and words little-endian):
//!
//! | request                      | host → module                 | module → host           |
//! |------------------------------|-------------------------------|-------------------------|
//! | Reset / Home / Halt          | `00` / `01` / `02`            | `cmd 64`                |
//! | SetExtended (param, value)   | `08 param v0 v1 v2 v3`        | `08 param 64`           |
//! | GetExtended (param)          | `0A param`                    | `0A param v0 v1 v2 v3`  |
//! | SetMotion FRAMP (position)   | `0B 04 p0 p1 p2 p3`           | `0B 04 64`              |
//!
//! Sources: the request layouts and the GetExtended answer are those of Schunk/Amtec libm5api
//! (`ProtocolDevice.cpp`: `writeCommand`, `writeFloat`, `readFloat`) and of the Player project's
//! RS-232 PowerCube driver, which reads a GetExtended value four bytes after the header. The
//! host library accepts an acknowledge once it echoes the command byte (and, for SetExtended and
//! SetMotion, the parameter or motion byte); the trailing `0x64` ("d", done) of our acks is the
//! module firmware's status byte as documented in the Amtec M5 protocol notes. The host does not
//! look at it, and neither do we: [`Reply::from_payload`] accepts an ack with or without trailing
//! bytes; the peer sends `0x64`.

use crate::ModuleId;
use crate::frame::{Direction, Frame, MAX_DATA, Payload};

/// Command byte of Reset.
pub const CMD_RESET: u8 = 0x00;
/// Command byte of Home.
pub const CMD_HOME: u8 = 0x01;
/// Command byte of Halt.
pub const CMD_HALT: u8 = 0x02;
/// Command byte of SetExtended (write a parameter).
pub const CMD_SET_EXTENDED: u8 = 0x08;
/// Command byte of GetExtended (read a parameter).
pub const CMD_GET_EXTENDED: u8 = 0x0A;
/// Command byte of SetMotion.
pub const CMD_SET_MOTION: u8 = 0x0B;
/// SetMotion mode FRAMP: ramp to a position (f32, rad) with the TargetVel and TargetAcc set.
pub const MOTION_FRAMP: u8 = 0x04;
/// Status byte a module appends to an acknowledge ("d", done).
pub const ACK_DONE: u8 = 0x64;

/// The commands without arguments.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Command {
    /// Clear errors (0x00).
    Reset,
    /// Reference the module (0x01).
    Home,
    /// Brake and hold (0x02).
    Halt,
}

impl Command {
    /// The command byte.
    pub fn byte(self) -> u8 {
        match self {
            Command::Reset => CMD_RESET,
            Command::Home => CMD_HOME,
            Command::Halt => CMD_HALT,
        }
    }

    fn from_byte(byte: u8) -> Option<Command> {
        match byte {
            CMD_RESET => Some(Command::Reset),
            CMD_HOME => Some(Command::Home),
            CMD_HALT => Some(Command::Halt),
            _ => None,
        }
    }
}

/// The module parameters this driver reads or writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Param {
    /// 0x27, u32 flags ([`CubeState`](crate::CubeState)).
    CubeState,
    /// 0x3C, measured position (f32, rad).
    ActPos,
    /// 0x41, measured velocity (f32, rad/s).
    ActVel,
    /// 0x45, lower end of the module's range (f32, rad).
    MinPos,
    /// 0x46, upper end of the module's range (f32, rad).
    MaxPos,
    /// 0x48, the module's speed limit (f32, rad/s).
    MaxVel,
    /// 0x4A, the module's acceleration limit (f32, rad/s²).
    MaxAcc,
    /// 0x4F, speed of the next ramp (f32, rad/s).
    TargetVel,
    /// 0x50, acceleration of the next ramp (f32, rad/s²).
    TargetAcc,
}

impl Param {
    /// Every parameter this driver knows.
    pub const ALL: [Param; 9] = [
        Param::CubeState,
        Param::ActPos,
        Param::ActVel,
        Param::MinPos,
        Param::MaxPos,
        Param::MaxVel,
        Param::MaxAcc,
        Param::TargetVel,
        Param::TargetAcc,
    ];

    /// The parameter byte.
    pub fn byte(self) -> u8 {
        match self {
            Param::CubeState => 0x27,
            Param::ActPos => 0x3C,
            Param::ActVel => 0x41,
            Param::MinPos => 0x45,
            Param::MaxPos => 0x46,
            Param::MaxVel => 0x48,
            Param::MaxAcc => 0x4A,
            Param::TargetVel => 0x4F,
            Param::TargetAcc => 0x50,
        }
    }

    /// The parameter for a byte, if this driver knows it.
    pub fn from_byte(byte: u8) -> Option<Param> {
        Param::ALL.into_iter().find(|p| p.byte() == byte)
    }
}

/// A request from the host to one module.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Request {
    /// Reset, Home or Halt.
    Command(Command),
    /// Write a parameter (the value as f32; the parameters written here are all f32).
    SetExtended {
        /// Which parameter.
        param: Param,
        /// The value, in the parameter's SI unit.
        value: f32,
    },
    /// Read a parameter.
    GetExtended {
        /// Which parameter.
        param: Param,
    },
    /// SetMotion FRAMP: ramp to `position` (rad) with the module's TargetVel and TargetAcc.
    RampTo {
        /// Target, in the module's own angle (rad).
        position: f32,
    },
}

/// An answer from one module to the host.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reply {
    /// Acknowledge of Reset, Home or Halt.
    CommandDone(Command),
    /// Acknowledge of SetExtended.
    ParameterSet(Param),
    /// Answer to GetExtended: the raw 32-bit value (f32 bits, or the CubeState word).
    Parameter {
        /// Which parameter.
        param: Param,
        /// The four value bytes as a little-endian word.
        raw: u32,
    },
    /// Acknowledge of SetMotion FRAMP.
    RampStarted,
}

/// What is wrong with a frame's data, as a request or a reply.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MessageError {
    /// A frame without data.
    #[error("frame without a command byte")]
    Empty,
    /// A frame in the other direction (a request where a reply was expected, or back).
    #[error("a {found:?} frame where a {expected:?} frame was expected")]
    Direction {
        /// The direction that was expected.
        expected: Direction,
        /// The frame's direction.
        found: Direction,
    },
    /// A command byte this driver does not speak.
    #[error("unknown command byte 0x{byte:02x}")]
    UnknownCommand {
        /// The command byte.
        byte: u8,
    },
    /// A parameter byte this driver does not know.
    #[error("unknown parameter 0x{byte:02x} in command 0x{command:02x}")]
    UnknownParameter {
        /// The command byte.
        command: u8,
        /// The parameter byte.
        byte: u8,
    },
    /// A SetMotion mode other than FRAMP.
    #[error("unsupported motion mode 0x{byte:02x} (only FRAMP 0x04)")]
    UnknownMotionMode {
        /// The mode byte.
        byte: u8,
    },
    /// The data length does not fit the command.
    #[error("command 0x{command:02x} with {actual} data bytes, {expected} expected")]
    Length {
        /// The command byte.
        command: u8,
        /// Data bytes the command has.
        expected: usize,
        /// Data bytes received.
        actual: usize,
    },
}

fn word(bytes: &[u8]) -> Option<u32> {
    let b: [u8; 4] = bytes.try_into().ok()?;
    Some(u32::from_le_bytes(b))
}

fn param_of(
    command: u8,
    byte: Option<&u8>,
    actual: usize,
    expected: usize,
) -> Result<Param, MessageError> {
    let &byte = byte.ok_or(MessageError::Length {
        command,
        expected,
        actual,
    })?;
    Param::from_byte(byte).ok_or(MessageError::UnknownParameter { command, byte })
}

fn exact_len(command: u8, data: &[u8], expected: usize) -> Result<(), MessageError> {
    if data.len() == expected {
        Ok(())
    } else {
        Err(MessageError::Length {
            command,
            expected,
            actual: data.len(),
        })
    }
}

impl Request {
    /// The frame's data bytes.
    pub fn to_payload(&self) -> Payload {
        let mut d = [0u8; MAX_DATA];
        let len = match *self {
            Request::Command(c) => {
                d[0] = c.byte();
                1
            }
            Request::SetExtended { param, value } => {
                d[0] = CMD_SET_EXTENDED;
                d[1] = param.byte();
                d[2..6].copy_from_slice(&value.to_le_bytes());
                6
            }
            Request::GetExtended { param } => {
                d[0] = CMD_GET_EXTENDED;
                d[1] = param.byte();
                2
            }
            Request::RampTo { position } => {
                d[0] = CMD_SET_MOTION;
                d[1] = MOTION_FRAMP;
                d[2..6].copy_from_slice(&position.to_le_bytes());
                6
            }
        };
        Payload::from_array(d, len)
    }

    /// The frame carrying this request to `module`.
    pub fn to_frame(&self, module: ModuleId) -> Frame {
        Frame {
            direction: Direction::ToModule,
            module,
            payload: self.to_payload(),
        }
    }

    /// The request in a frame's data bytes.
    pub fn from_payload(data: &[u8]) -> Result<Request, MessageError> {
        let (&command, rest) = data.split_first().ok_or(MessageError::Empty)?;
        if let Some(c) = Command::from_byte(command) {
            exact_len(command, data, 1)?;
            return Ok(Request::Command(c));
        }
        match command {
            CMD_SET_EXTENDED => {
                exact_len(command, data, 6)?;
                let param = param_of(command, rest.first(), data.len(), 6)?;
                let raw = word(rest.get(1..5).unwrap_or(&[])).ok_or(MessageError::Length {
                    command,
                    expected: 6,
                    actual: data.len(),
                })?;
                Ok(Request::SetExtended {
                    param,
                    value: f32::from_bits(raw),
                })
            }
            CMD_GET_EXTENDED => {
                exact_len(command, data, 2)?;
                let param = param_of(command, rest.first(), data.len(), 2)?;
                Ok(Request::GetExtended { param })
            }
            CMD_SET_MOTION => {
                let &mode = rest.first().ok_or(MessageError::Length {
                    command,
                    expected: 6,
                    actual: data.len(),
                })?;
                if mode != MOTION_FRAMP {
                    return Err(MessageError::UnknownMotionMode { byte: mode });
                }
                exact_len(command, data, 6)?;
                let raw = word(rest.get(1..5).unwrap_or(&[])).ok_or(MessageError::Length {
                    command,
                    expected: 6,
                    actual: data.len(),
                })?;
                Ok(Request::RampTo {
                    position: f32::from_bits(raw),
                })
            }
            byte => Err(MessageError::UnknownCommand { byte }),
        }
    }

    /// The request in a frame, which must come from the host.
    pub fn from_frame(frame: &Frame) -> Result<Request, MessageError> {
        Request::from_payload(payload_from(frame, Direction::ToModule)?)
    }

    /// Whether `reply` is this request's answer (the same command, parameter or mode echoed).
    pub fn is_answered_by(&self, reply: &Reply) -> bool {
        match (self, reply) {
            (Request::Command(c), Reply::CommandDone(d)) => c == d,
            (Request::SetExtended { param, .. }, Reply::ParameterSet(p)) => param == p,
            (Request::GetExtended { param }, Reply::Parameter { param: p, .. }) => param == p,
            (Request::RampTo { .. }, Reply::RampStarted) => true,
            _ => false,
        }
    }

    /// A short name for logs and error messages (`"SetExtended TargetVel"`).
    pub fn name(&self) -> String {
        match self {
            Request::Command(c) => format!("{c:?}"),
            Request::SetExtended { param, .. } => format!("SetExtended {param:?}"),
            Request::GetExtended { param } => format!("GetExtended {param:?}"),
            Request::RampTo { .. } => "SetMotion FRAMP".to_string(),
        }
    }
}

impl Reply {
    /// The answer to GetExtended of an f32 parameter.
    pub fn float(param: Param, value: f32) -> Reply {
        Reply::Parameter {
            param,
            raw: value.to_bits(),
        }
    }

    /// The value of a GetExtended answer as f32, if this is one.
    pub fn as_f32(&self) -> Option<f32> {
        match self {
            Reply::Parameter { raw, .. } => Some(f32::from_bits(*raw)),
            _ => None,
        }
    }

    /// The frame's data bytes.
    pub fn to_payload(&self) -> Payload {
        let mut d = [0u8; MAX_DATA];
        let len = match *self {
            Reply::CommandDone(c) => {
                d[0] = c.byte();
                d[1] = ACK_DONE;
                2
            }
            Reply::ParameterSet(p) => {
                d[0] = CMD_SET_EXTENDED;
                d[1] = p.byte();
                d[2] = ACK_DONE;
                3
            }
            Reply::Parameter { param, raw } => {
                d[0] = CMD_GET_EXTENDED;
                d[1] = param.byte();
                d[2..6].copy_from_slice(&raw.to_le_bytes());
                6
            }
            Reply::RampStarted => {
                d[0] = CMD_SET_MOTION;
                d[1] = MOTION_FRAMP;
                d[2] = ACK_DONE;
                3
            }
        };
        Payload::from_array(d, len)
    }

    /// The frame carrying this reply from `module`.
    pub fn to_frame(&self, module: ModuleId) -> Frame {
        Frame {
            direction: Direction::FromModule,
            module,
            payload: self.to_payload(),
        }
    }

    /// The reply in a frame's data bytes. Acks are accepted with any trailing status bytes.
    pub fn from_payload(data: &[u8]) -> Result<Reply, MessageError> {
        let (&command, rest) = data.split_first().ok_or(MessageError::Empty)?;
        if let Some(c) = Command::from_byte(command) {
            return Ok(Reply::CommandDone(c));
        }
        match command {
            CMD_SET_EXTENDED => Ok(Reply::ParameterSet(param_of(
                command,
                rest.first(),
                data.len(),
                3,
            )?)),
            CMD_GET_EXTENDED => {
                exact_len(command, data, 6)?;
                let param = param_of(command, rest.first(), data.len(), 6)?;
                let raw = word(rest.get(1..5).unwrap_or(&[])).ok_or(MessageError::Length {
                    command,
                    expected: 6,
                    actual: data.len(),
                })?;
                Ok(Reply::Parameter { param, raw })
            }
            CMD_SET_MOTION => match rest.first() {
                Some(&MOTION_FRAMP) => Ok(Reply::RampStarted),
                Some(&byte) => Err(MessageError::UnknownMotionMode { byte }),
                None => Err(MessageError::Length {
                    command,
                    expected: 3,
                    actual: data.len(),
                }),
            },
            byte => Err(MessageError::UnknownCommand { byte }),
        }
    }

    /// The reply in a frame, which must come from a module.
    pub fn from_frame(frame: &Frame) -> Result<Reply, MessageError> {
        Reply::from_payload(payload_from(frame, Direction::FromModule)?)
    }
}

/// The payload of `frame`, which must travel in the direction `expected`.
fn payload_from(frame: &Frame, expected: Direction) -> Result<&[u8], MessageError> {
    if frame.direction != expected {
        return Err(MessageError::Direction {
            expected,
            found: frame.direction,
        });
    }
    Ok(frame.payload.as_slice())
}
