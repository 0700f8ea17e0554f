//! Where the arm's 2 ms cycle runs, and who sets its pace.
//!
//! The arm takes one joint command per controller cycle. Who decides when a cycle happens
//! depends on the backend, so the backend, not the controller, owns the loop:
//!
//! - **Device-paced** ([`Pacing::Device`], the real LWR-4 over FRI): the controller sends a
//!   measurement datagram every 2 ms and expects the answer within the cycle. [`Arm::read`]
//!   blocks until that datagram arrives, so the loop thread never sleeps; it runs one cycle per
//!   measurement and the robot's clock paces it. A timer of our own would drift against the
//!   controller's and answer some datagrams twice and others never.
//! - **Timer-paced** ([`Pacing::Timer`], a device whose `read` returns at once): a thread with
//!   absolute deadlines (`start + k · period`, so lateness never accumulates).
//! - **Stepped** (the simulator): no thread at all. The simulation's physics step calls the
//!   cycle before it integrates, on the virtual clock, so a whole mission is one deterministic
//!   schedule; `rosie-sim` returns an [`ArmLoop::stepped`] handle for it.
//!
//! The controller is an [`ArmCycle`]: given the arm and the hand's latest reading, it reads the
//! measurement, computes and writes one command. It talks to the rest of the program only
//! through lock-free buffers, takes no lock and allocates nothing per cycle. [`spawn_arm_loop`]
//! runs a cycle on a thread paced as the arm says; every loop reports [`JitterStats`] when
//! stopped, and stopping one ends with [`Arm::stop`], so the arm holds where it is.
//!
//! Scheduling: std has no real-time priority; on the robot start the program under
//! `chrt -f 80` (SCHED_FIFO, inherited by the loop thread) and keep a core for it (`taskset`,
//! `isolcpus`).

mod jitter;
mod threads;

use std::time::Duration;

pub use jitter::JitterStats;
pub use threads::{ArmLoop, LoopConfig, spawn_arm_loop};

use crate::arm::Arm;
use crate::hand::HandState;

/// How an arm backend's cycles are paced (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pacing {
    /// `Arm::read` blocks until the device's next measurement; one cycle per measurement. `read`
    /// must give up when the device falls silent, so a stopped loop is never stuck waiting:
    /// with [`DriverError::ConnectionLost`](crate::DriverError::ConnectionLost), which ends the
    /// loop (a [`DriverError::Timeout`](crate::DriverError::Timeout) is reported and the loop
    /// goes on).
    Device {
        /// The device's own cycle time (FRI: 2 ms), against which lateness is measured.
        nominal: Duration,
    },
    /// `Arm::read` returns at once; the loop sleeps to absolute deadlines `period` apart.
    Timer(Duration),
}

/// Whether a loop goes on after a cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CycleFlow {
    /// Run the next cycle.
    Continue,
    /// End the loop (the link to the arm is gone).
    Stop,
}

/// One controller cycle: read the arm's measurement, compute, write one command.
///
/// `hand` is the hand's latest reading when the backend has a hand, so a torque watch can run
/// inside the cycle at the arm's rate. A cycle must not block beyond `arm.read`, allocate, or
/// take a lock another thread may hold.
pub trait ArmCycle: Send {
    /// Runs one cycle on `arm`.
    fn run_cycle(&mut self, arm: &mut dyn Arm, hand: Option<&HandState>) -> CycleFlow;
}

impl<F> ArmCycle for F
where
    F: FnMut(&mut dyn Arm, Option<&HandState>) -> CycleFlow + Send,
{
    fn run_cycle(&mut self, arm: &mut dyn Arm, hand: Option<&HandState>) -> CycleFlow {
        self(arm, hand)
    }
}

/// Why a loop could not be started or ended cleanly.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum LoopError {
    /// A period of zero was asked for.
    #[error("the loop's period must be > 0")]
    ZeroPeriod,
    /// The operating system refused the thread.
    #[error("could not start the arm loop thread: {0}")]
    Spawn(String),
    /// The loop's thread panicked (a bug in the cycle); the arm was stopped as it unwound.
    #[error("the arm loop thread panicked")]
    Panicked,
}
