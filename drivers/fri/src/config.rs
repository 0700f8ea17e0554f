//! How the remote side is set up: where it listens, how long it waits, how much loss it takes.

use std::net::SocketAddr;
use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::handshake::KrlRequests;

/// The remote side's settings (`arm:` in a robot description).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FriConfig {
    /// Where the remote listens: the controller sends its measurements here (FRI's default
    /// remote port is 49938).
    pub bind: SocketAddr,
    /// The controller's address; `None` answers whoever sent the first measurement.
    pub controller: Option<SocketAddr>,
    /// How long without any measurement before the link counts as gone. hardware.md: "the
    /// remote should give up after about 0.1 s without a datagram". A lock-step peer that
    /// pauses while its simulator computes needs more.
    #[serde(with = "humantime_serde")]
    pub silence_timeout: Duration,
    /// Measurements lost in a row (a gap in the controller's counter) that stop the arm. 10
    /// (20 ms) is where the simulated controller's own communication check gives up command
    /// mode; at 5 % independent loss such a run comes once in 10^13 cycles.
    pub max_lost_in_a_row: u32,
    /// How long the command-mode handshake (enter or leave) may take.
    #[serde(with = "humantime_serde")]
    pub handshake_timeout: Duration,
    /// The KRL convention for asking for command mode.
    pub krl: KrlRequests,
    /// Cycles at its velocity limit a joint may be from the controller's commanded position
    /// before a target is a jump ([`crate::CommandGuard::jump_cycles`]).
    pub jump_cycles: f64,
    /// The lowest `safetyLimits` factor command mode is entered at: the share of the limits the
    /// motion controller plans with (0.85 by default, `LimitFractions`). Below it every fast
    /// move would be shaped by the guard until its lag counted as a jump.
    pub min_safety_factor: f32,
}

impl Default for FriConfig {
    fn default() -> Self {
        Self {
            bind: SocketAddr::from(([0, 0, 0, 0], 49938)),
            controller: None,
            silence_timeout: Duration::from_millis(100),
            max_lost_in_a_row: 10,
            handshake_timeout: Duration::from_secs(5),
            krl: KrlRequests::default(),
            jump_cycles: 10.0,
            min_safety_factor: 0.85,
        }
    }
}

impl FriConfig {
    /// Whether the settings make sense; the reason when not.
    pub fn check(&self) -> Result<(), String> {
        self.krl.check()?;
        let ms = |d: Duration| d.as_millis();
        if !(Duration::from_millis(4)..=Duration::from_secs(60)).contains(&self.silence_timeout) {
            return Err(format!(
                "silence_timeout {} ms must be 4 ms (two cycles) to 60 s",
                ms(self.silence_timeout)
            ));
        }
        if !(Duration::from_millis(100)..=Duration::from_secs(60)).contains(&self.handshake_timeout)
        {
            return Err(format!(
                "handshake_timeout {} ms must be 100 ms to 60 s",
                ms(self.handshake_timeout)
            ));
        }
        if !(1..=50).contains(&self.max_lost_in_a_row) {
            return Err(format!(
                "max_lost_in_a_row {} must be 1-50 (50 is 100 ms without a measurement)",
                self.max_lost_in_a_row
            ));
        }
        if !(self.min_safety_factor > 0.0 && self.min_safety_factor <= 1.0) {
            return Err(format!(
                "min_safety_factor {} must be in (0, 1]",
                self.min_safety_factor
            ));
        }
        if !(self.jump_cycles.is_finite() && (1.0..=50.0).contains(&self.jump_cycles)) {
            return Err(format!("jump_cycles {} must be 1-50", self.jump_cycles));
        }
        Ok(())
    }
}
