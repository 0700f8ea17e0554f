//! The module's CubeState word (parameter 0x27): a 32-bit set of status flags.
//!
//! Kept as the raw word with named accessors rather than a struct of booleans, so bits this
//! driver does not interpret (brake, power faults, ...) survive into logs and the hardware check.

use std::fmt;

/// A module's CubeState flags.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct CubeState(pub u32);

impl CubeState {
    /// The module has an error and refuses motion until it is reset.
    pub const ERROR: u32 = 0x1;
    /// The module has been homed (referenced).
    pub const HOME_OK: u32 = 0x2;
    /// The module has been halted and holds its position.
    pub const HALTED: u32 = 0x4;
    /// The module is moving.
    pub const MOTION: u32 = 0x800;
    /// The module's last ramp has reached its target.
    pub const RAMP_END: u32 = 0x8000;

    const NAMED: [(u32, &'static str); 5] = [
        (Self::ERROR, "ERROR"),
        (Self::HOME_OK, "HOME_OK"),
        (Self::HALTED, "HALTED"),
        (Self::MOTION, "MOTION"),
        (Self::RAMP_END, "RAMP_END"),
    ];

    /// Whether every bit of `mask` is set.
    pub fn has(self, mask: u32) -> bool {
        self.0 & mask == mask
    }

    /// ERROR is set.
    pub fn error(self) -> bool {
        self.has(Self::ERROR)
    }

    /// MOTION is set.
    pub fn moving(self) -> bool {
        self.has(Self::MOTION)
    }

    /// The module has finished its ramp: RAMP_END set and MOTION clear.
    pub fn arrived(self) -> bool {
        self.has(Self::RAMP_END) && !self.moving()
    }

    /// Names of the set flags this driver knows, in bit order.
    pub fn flag_names(self) -> Vec<&'static str> {
        Self::NAMED
            .iter()
            .filter(|(bit, _)| self.has(*bit))
            .map(|(_, name)| *name)
            .collect()
    }
}

impl fmt::Display for CubeState {
    /// `0x00008002 (HOME_OK|RAMP_END)`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "0x{:08x} ({})", self.0, self.flag_names().join("|"))
    }
}
