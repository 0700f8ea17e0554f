//! How the remote asks the robot's KRL program to enter or leave command mode.
//!
//! FRI gives the remote no command of its own for this: only the KRL program running on the
//! controller can call `friStart()` / `friStop()`. The two sides agree on a convention in the
//! KRL data block instead. The default is hardware.md's: `intData[0] = 1` asks to enter, `2` to
//! leave, and `boolData` bit 0 marks the request as meant (so a zeroed block never asks for
//! anything). The KRL program on the robot must implement the same convention; both numbers and
//! the bit are configurable for a program that uses others.

use serde::{Deserialize, Serialize};

use crate::krl::KrlData;

/// What the remote asks of the KRL program this cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModeRequest {
    /// Nothing.
    None,
    /// Switch to command mode (granted only in monitor mode, with PERFECT quality and joint
    /// impedance control).
    Enter,
    /// Switch back to monitor mode.
    Leave,
}

/// Where in the KRL data the request travels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct KrlRequests {
    /// Index into `intData` (0-15).
    pub int_index: u8,
    /// The value that asks to enter command mode.
    pub enter: i32,
    /// The value that asks to leave it.
    pub leave: i32,
    /// The `boolData` bit (0-15) set while a request is meant.
    pub flag_bit: u8,
}

impl Default for KrlRequests {
    fn default() -> Self {
        Self {
            int_index: 0,
            enter: 1,
            leave: 2,
            flag_bit: 0,
        }
    }
}

impl KrlRequests {
    /// Whether the indices fit the KRL block and the two values differ.
    pub fn check(&self) -> Result<(), String> {
        if self.int_index > 15 || self.flag_bit > 15 {
            return Err(format!(
                "krl.int_index {} and krl.flag_bit {} must be 0-15",
                self.int_index, self.flag_bit
            ));
        }
        if self.enter == self.leave || self.enter == 0 || self.leave == 0 {
            return Err("krl.enter and krl.leave must differ and not be 0".into());
        }
        Ok(())
    }

    /// Writes `request` into `krl` (clearing any earlier one).
    pub fn write(&self, krl: &mut KrlData, request: ModeRequest) {
        let slot = usize::from(self.int_index.min(15));
        krl.int[slot] = match request {
            ModeRequest::None => 0,
            ModeRequest::Enter => self.enter,
            ModeRequest::Leave => self.leave,
        };
        krl.set_flag(self.flag_bit, request != ModeRequest::None);
    }

    /// The request `krl` carries, as the KRL program reads it.
    pub fn read(&self, krl: &KrlData) -> ModeRequest {
        if !krl.flag(self.flag_bit) {
            return ModeRequest::None;
        }
        match krl.int[usize::from(self.int_index.min(15))] {
            v if v == self.enter => ModeRequest::Enter,
            v if v == self.leave => ModeRequest::Leave,
            _ => ModeRequest::None,
        }
    }
}
