//! A module's bus address: five bits, so 0..=31, checked once when the id is made.

use std::fmt;

/// The address of one PowerCube module on the bus (0..=31; the PW-070's are usually 11 and 12).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ModuleId(u8);

/// A module id that does not fit the protocol's five address bits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("module id {0} does not fit the protocol's 5-bit address (0..=31)")]
pub struct InvalidModuleId(pub u8);

impl ModuleId {
    /// Largest id the 5-bit address field holds.
    pub const MAX: u8 = 31;

    /// The id, or an error when it does not fit the protocol's five bits.
    pub const fn new(id: u8) -> Result<Self, InvalidModuleId> {
        if id <= Self::MAX {
            Ok(ModuleId(id))
        } else {
            Err(InvalidModuleId(id))
        }
    }

    /// The id in the low five bits of `bits` (what a frame header holds).
    pub(crate) const fn from_bits(bits: u8) -> Self {
        ModuleId(bits & Self::MAX)
    }

    /// The id as a number.
    pub const fn get(self) -> u8 {
        self.0
    }
}

impl fmt::Display for ModuleId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}
