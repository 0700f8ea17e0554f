//! The command datagram, remote to controller (72 bytes): move, stop or ping.
//!
//! All three kinds share one fixed size so the controller reads every command into one buffer
//! and a size mismatch alone tells a state datagram (or anything else) from a command. A stop
//! and a ping carry no values; their payload bytes must be zero, so every command has exactly one
//! encoding. A ping changes nothing on the hand: the controller acknowledges it like any command
//! (its applied-command sequence), which lets a remote announce itself, keep the stream of
//! readings alive while it has nothing to command, and measure the round trip without moving a
//! finger. See `PROTOCOL.md` for the table.

use rosie_drivers::{DriverError, HandCommand};

use crate::codec_error::CodecError;
use crate::frame::{self, HEADER_LEN, Writer, kind};
use crate::sequence::Sequence;
use crate::state_datagram::joints_from_array;

/// Bytes between the header and the CRC: 13 targets and the force limit.
const PAYLOAD_LEN: usize = 14 * 4;

/// What a command asks of the controller.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// Drive the joints toward `targets` (rad, [`HandJoints::to_array`] order), each finger
    /// stopping where it presses with the force that `force_limit` (N) gives it
    /// ([`HandCommand::fingertip_limits`]).
    ///
    /// [`HandJoints::to_array`]: rosie_drivers::HandJoints::to_array
    Move {
        /// Joint targets (rad).
        targets: [f32; 13],
        /// The grasp force (N).
        force_limit: f32,
    },
    /// Stop the fingers where they are ([`rosie_drivers::Hand::stop`]).
    Stop,
    /// Change nothing; acknowledged like any command.
    Ping,
}

impl Command {
    /// The move command of `command`. The values must survive the conversion to f32 (a target
    /// beyond f32's range would arrive as an infinity), else [`DriverError::InvalidCommand`].
    pub fn from_hand_command(command: &HandCommand) -> Result<Self, DriverError> {
        let targets = command.target.to_array().map(|v| v as f32);
        let force_limit = command.force_limit as f32;
        if let Some(bad) = targets
            .iter()
            .chain([&force_limit])
            .find(|v| !v.is_finite())
        {
            return Err(DriverError::InvalidCommand {
                device: "hand",
                reason: format!("a value does not fit the datagram's f32 (became {bad})"),
            });
        }
        Ok(Command::Move {
            targets,
            force_limit,
        })
    }

    /// The [`HandCommand`] of a move; `None` for a stop or a ping.
    pub fn to_hand_command(&self) -> Option<HandCommand> {
        match self {
            Command::Move {
                targets,
                force_limit,
            } => Some(HandCommand {
                target: joints_from_array(targets.map(f64::from)),
                force_limit: f64::from(*force_limit),
            }),
            Command::Stop | Command::Ping => None,
        }
    }

    fn kind(&self) -> u16 {
        match self {
            Command::Move { .. } => kind::MOVE,
            Command::Stop => kind::STOP,
            Command::Ping => kind::PING,
        }
    }
}

/// A numbered command as it goes on the wire.
#[derive(Debug, Clone, PartialEq)]
pub struct CommandDatagram {
    /// The command's number; the remote counts up by one per command it issues (a re-send of
    /// the same command keeps its number, so the controller applies it once).
    pub sequence: Sequence,
    /// What to do.
    pub command: Command,
}

impl CommandDatagram {
    /// The datagram's size in bytes (every kind).
    pub const SIZE: usize = 72;

    /// The datagram's bytes.
    pub fn encode(&self) -> [u8; Self::SIZE] {
        let mut w = Writer::<{ Self::SIZE }>::new(self.command.kind(), self.sequence);
        match &self.command {
            Command::Move {
                targets,
                force_limit,
            } => {
                w.f32s(targets);
                w.f32s(&[*force_limit]);
            }
            Command::Stop | Command::Ping => w.zeros(PAYLOAD_LEN),
        }
        w.seal()
    }

    /// Decode a received datagram, rejecting anything that is not exactly a well-formed command
    /// of this version.
    pub fn decode(bytes: &[u8]) -> Result<Self, CodecError> {
        let opened = frame::open(bytes, "command", Self::SIZE)?;
        let mut r = opened.fields;
        let command = match opened.kind {
            kind::MOVE => Command::Move {
                targets: r.finite_f32s::<13>("joint target")?,
                force_limit: r.finite_f32("force limit", 0)?,
            },
            kind::STOP => {
                r.zeros("stop payload", PAYLOAD_LEN)?;
                Command::Stop
            }
            kind::PING => {
                r.zeros("ping payload", PAYLOAD_LEN)?;
                Command::Ping
            }
            found => {
                return Err(CodecError::UnexpectedKind {
                    datagram: "command",
                    found,
                });
            }
        };
        debug_assert_eq!(r.offset(), HEADER_LEN + PAYLOAD_LEN);
        Ok(Self {
            sequence: opened.sequence,
            command,
        })
    }
}
