//! The interface's state, its link quality and the robot's control mode, as FRI enumerates them.
//!
//! On the wire they are `u16` fields holding C enums with `-1` for INVALID; a value the protocol
//! does not define is a decode error, not a guess.

use crate::error::DecodeError;

/// `intf.state`: what the interface is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum FriState {
    /// -1: not valid.
    Invalid,
    /// 0: FRI is off.
    Off,
    /// 1: monitor mode: measurements flow, commands are ignored (the remote mirrors).
    Monitor,
    /// 2: command mode: the robot follows the remote's commands.
    Command,
}

/// `intf.quality`: the controller's rating of the link. Entering command mode needs
/// [`Quality::Perfect`]; commanding is allowed from [`Quality::Bad`] up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Quality {
    /// -1: not valid.
    Invalid,
    /// 0: the link is too poor to command over.
    Unacceptable,
    /// 1: poor, still allowed to command.
    Bad,
    /// 2: good.
    Ok,
    /// 3: no loss, low jitter: the only level at which command mode may begin.
    Perfect,
}

/// `robot.control`: the controller's active control strategy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ControlMode {
    /// 0: none of the below.
    Other,
    /// 1: position control.
    Position,
    /// 2: Cartesian impedance.
    CartesianImpedance,
    /// 3: joint impedance, the mode this executive commands in.
    JointImpedance,
}

macro_rules! wire_enum {
    ($ty:ident, $field:literal, $offset:expr, { $($v:literal => $name:ident),* $(,)? }) => {
        impl $ty {
            /// The value as FRI's `u16` field carries it.
            pub fn to_wire(self) -> u16 {
                match self { $($ty::$name => ($v as i16) as u16),* }
            }

            pub(crate) fn from_wire(raw: u16) -> Result<Self, DecodeError> {
                match raw as i16 {
                    $($v => Ok($ty::$name),)*
                    value => Err(DecodeError::Enum { field: $field, offset: $offset, value }),
                }
            }
        }
    };
}

wire_enum!(FriState, "intf.state", 144, { -1 => Invalid, 0 => Off, 1 => Monitor, 2 => Command });
wire_enum!(Quality, "intf.quality", 146, {
    -1 => Invalid, 0 => Unacceptable, 1 => Bad, 2 => Ok, 3 => Perfect,
});
wire_enum!(ControlMode, "robot.control", 182, {
    0 => Other, 1 => Position, 2 => CartesianImpedance, 3 => JointImpedance,
});

impl Quality {
    /// Whether the controller accepts commands at this quality (BAD and better).
    pub fn allows_commanding(self) -> bool {
        self >= Quality::Bad
    }

    /// The name FRI's documentation uses (`"PERFECT"`, `"UNACCEPTABLE"`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Quality::Invalid => "INVALID",
            Quality::Unacceptable => "UNACCEPTABLE",
            Quality::Bad => "BAD",
            Quality::Ok => "OK",
            Quality::Perfect => "PERFECT",
        }
    }
}

impl FriState {
    /// The name FRI's documentation uses (`"MON"`, `"CMD"`, ...).
    pub fn name(self) -> &'static str {
        match self {
            FriState::Invalid => "INVALID",
            FriState::Off => "OFF",
            FriState::Monitor => "MON",
            FriState::Command => "CMD",
        }
    }
}

impl ControlMode {
    /// The name FRI's documentation uses (`"JNT_IMP"`, ...).
    pub fn name(self) -> &'static str {
        match self {
            ControlMode::Other => "OTHER",
            ControlMode::Position => "POSITION",
            ControlMode::CartesianImpedance => "CART_IMP",
            ControlMode::JointImpedance => "JNT_IMP",
        }
    }
}
