//! The controller's fault word: one bit per fault, carried in every state datagram.
//!
//! A bit word rather than an enum, because a controller can have several faults at once and a
//! newer controller may set bits this side does not know yet: unknown bits are kept and shown,
//! never rejected, so a remote still tells the operator that *something* is wrong.

use std::fmt;

/// The fault bits a hand controller reports. Empty means healthy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct FaultFlags(u32);

impl FaultFlags {
    /// No fault.
    pub const NONE: FaultFlags = FaultFlags(0);
    /// A joint torque sensor (strain gauge) reads implausibly: torques cannot be trusted.
    pub const TORQUE_SENSOR: FaultFlags = FaultFlags(1 << 0);
    /// A joint position sensor reads implausibly: positions cannot be trusted.
    pub const POSITION_SENSOR: FaultFlags = FaultFlags(1 << 1);
    /// A finger motor is too hot; the controller has reduced or cut its current.
    pub const OVER_TEMPERATURE: FaultFlags = FaultFlags(1 << 2);
    /// The controller has no readings from the hand (its internal bus or the hand is down); the
    /// joint values in the datagram are the last it had.
    pub const HAND_OFFLINE: FaultFlags = FaultFlags(1 << 3);
    /// The hand refused the last move or stop command (its applied-command sequence did not
    /// advance). Cleared by the next command it accepts.
    pub const COMMAND_REFUSED: FaultFlags = FaultFlags(1 << 4);

    /// Each known bit with the name it is shown by.
    const NAMES: [(FaultFlags, &'static str); 5] = [
        (Self::TORQUE_SENSOR, "torque sensor"),
        (Self::POSITION_SENSOR, "position sensor"),
        (Self::OVER_TEMPERATURE, "over-temperature"),
        (Self::HAND_OFFLINE, "hand offline"),
        (Self::COMMAND_REFUSED, "command refused"),
    ];

    /// The flags of a raw fault word (unknown bits included).
    pub const fn from_bits(bits: u32) -> Self {
        Self(bits)
    }

    /// The raw fault word.
    pub const fn bits(self) -> u32 {
        self.0
    }

    /// True when no bit is set.
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// True when every bit of `other` is set in `self`.
    pub const fn contains(self, other: FaultFlags) -> bool {
        self.0 & other.0 == other.0
    }

    /// The bits of both.
    #[must_use]
    pub const fn union(self, other: FaultFlags) -> Self {
        Self(self.0 | other.0)
    }

    /// `self` without the bits of `other`.
    #[must_use]
    pub const fn without(self, other: FaultFlags) -> Self {
        Self(self.0 & !other.0)
    }
}

impl std::ops::BitOr for FaultFlags {
    type Output = FaultFlags;
    fn bitor(self, rhs: FaultFlags) -> FaultFlags {
        self.union(rhs)
    }
}

/// Lists the faults by name (`"over-temperature, hand offline"`), then any unknown bits in hex;
/// `"none"` when empty.
impl fmt::Display for FaultFlags {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_empty() {
            return f.write_str("none");
        }
        let mut rest = *self;
        let mut first = true;
        let mut sep = |f: &mut fmt::Formatter<'_>| {
            let s = if first { "" } else { ", " };
            first = false;
            f.write_str(s)
        };
        for (flag, name) in Self::NAMES {
            if self.contains(flag) {
                sep(f)?;
                f.write_str(name)?;
                rest = rest.without(flag);
            }
        }
        if !rest.is_empty() {
            sep(f)?;
            write!(f, "unknown bits {:#010x}", rest.0)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_known_faults_and_shows_unknown_bits() {
        assert_eq!(FaultFlags::NONE.to_string(), "none");
        let f = FaultFlags::OVER_TEMPERATURE | FaultFlags::HAND_OFFLINE;
        assert_eq!(f.to_string(), "over-temperature, hand offline");
        let g = FaultFlags::from_bits(FaultFlags::TORQUE_SENSOR.bits() | 0x8000_0000);
        assert_eq!(g.to_string(), "torque sensor, unknown bits 0x80000000");
        assert!(g.contains(FaultFlags::TORQUE_SENSOR));
        assert!(!g.contains(FaultFlags::POSITION_SENSOR));
    }
}
