//! The command datagram the remote answers each measurement with: 376 bytes, id 0x1005.

use crate::error::DecodeError;
use crate::header::Header;
use crate::krl::KrlData;
use crate::wire::{f32s_at, put_f32s, put_u32, u32_at};

/// Size of a command datagram (bytes).
pub const COMMAND_SIZE: usize = 376;
/// `datagramId` of a command.
pub const COMMAND_ID: u16 = 0x1005;

/// `cmdFlags`: which of the command's fields the controller is to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CommandFlags(pub u32);

impl CommandFlags {
    /// Joint positions (`jntPos`).
    pub const JNTPOS: u32 = 0x0001;
    /// Additional joint torques (`addJntTrq`).
    pub const JNTTRQ: u32 = 0x0004;
    /// Joint stiffness.
    pub const JNTSTIFF: u32 = 0x0010;
    /// Joint damping.
    pub const JNTDAMP: u32 = 0x0020;
    /// Cartesian pose (`cartPos`).
    pub const CARTPOS: u32 = 0x0100;
    /// Additional TCP force/torque.
    pub const TCPFT: u32 = 0x0400;
    /// Cartesian stiffness.
    pub const CARTSTIFF: u32 = 0x1000;
    /// Cartesian damping.
    pub const CARTDAMP: u32 = 0x2000;

    /// What a joint impedance command uses: position, stiffness and damping.
    pub fn joint_impedance() -> Self {
        Self(Self::JNTPOS | Self::JNTSTIFF | Self::JNTDAMP)
    }

    /// Whether every bit of `flag` is set.
    pub fn has(self, flag: u32) -> bool {
        self.0 & flag == flag
    }
}

/// One command datagram, every field.
#[derive(Debug, Clone, PartialEq)]
pub struct Command {
    /// The header (`datagramId` 0x1005, `packetSize` 376 when encoded).
    pub header: Header,
    /// Data for the KRL program (the command-mode request travels here).
    pub krl: KrlData,
    /// `cmdFlags`.
    pub flags: CommandFlags,
    /// `jntPos[7]` (rad).
    pub jnt_pos: [f32; 7],
    /// `cartPos[12]`: 3x4 row-major.
    pub cart_pos: [f32; 12],
    /// `addJntTrq[7]` (Nm).
    pub add_jnt_trq: [f32; 7],
    /// `addTcpFT[6]`.
    pub add_tcp_ft: [f32; 6],
    /// `jntStiffness[7]` (Nm/rad).
    pub jnt_stiffness: [f32; 7],
    /// `jntDamping[7]` (normalised, 0.7 critical).
    pub jnt_damping: [f32; 7],
    /// `cartStiffness[6]`.
    pub cart_stiffness: [f32; 6],
    /// `cartDamping[6]`.
    pub cart_damping: [f32; 6],
}

impl Command {
    /// A joint impedance command: positions, stiffness, damping, everything else zero.
    pub fn joint_impedance(
        header: Header,
        krl: KrlData,
        q: [f32; 7],
        stiffness: [f32; 7],
        damping: [f32; 7],
    ) -> Self {
        Self {
            header,
            krl,
            flags: CommandFlags::joint_impedance(),
            jnt_pos: q,
            cart_pos: [0.0; 12],
            add_jnt_trq: [0.0; 7],
            add_tcp_ft: [0.0; 6],
            jnt_stiffness: stiffness,
            jnt_damping: damping,
            cart_stiffness: [0.0; 6],
            cart_damping: [0.0; 6],
        }
    }

    /// Decodes a datagram as received: exactly 376 bytes, `packetSize` 376, id 0x1005.
    pub fn decode(bytes: &[u8]) -> Result<Self, DecodeError> {
        let b: &[u8; COMMAND_SIZE] = bytes.try_into().map_err(|_| DecodeError::Length {
            datagram: "command",
            found: bytes.len(),
            expected: COMMAND_SIZE,
        })?;
        let header = Header::checked(b, "command", COMMAND_ID)?;
        Ok(Self {
            header,
            krl: KrlData::read(b),
            flags: CommandFlags(u32_at(b, 140)),
            jnt_pos: f32s_at(b, 144),
            cart_pos: f32s_at(b, 172),
            add_jnt_trq: f32s_at(b, 220),
            add_tcp_ft: f32s_at(b, 248),
            jnt_stiffness: f32s_at(b, 272),
            jnt_damping: f32s_at(b, 300),
            cart_stiffness: f32s_at(b, 328),
            cart_damping: f32s_at(b, 352),
        })
    }

    /// The 376 bytes, with `packetSize` and `datagramId` set whatever the header held.
    pub fn encode(&self) -> [u8; COMMAND_SIZE] {
        let mut b = [0u8; COMMAND_SIZE];
        Header {
            packet_size: COMMAND_SIZE as u16,
            datagram_id: COMMAND_ID,
            ..self.header
        }
        .write(&mut b);
        self.krl.write(&mut b);
        put_u32(&mut b, 140, self.flags.0);
        put_f32s(&mut b, 144, &self.jnt_pos);
        put_f32s(&mut b, 172, &self.cart_pos);
        put_f32s(&mut b, 220, &self.add_jnt_trq);
        put_f32s(&mut b, 248, &self.add_tcp_ft);
        put_f32s(&mut b, 272, &self.jnt_stiffness);
        put_f32s(&mut b, 300, &self.jnt_damping);
        put_f32s(&mut b, 328, &self.cart_stiffness);
        put_f32s(&mut b, 352, &self.cart_damping);
        b
    }
}
