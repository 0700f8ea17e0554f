//! Time for everything in a run: the behaviour tree, the skills, the drivers and the simulator.
//!
//! Nothing in the project reads the system time directly. Each run makes one [`Clock`] and hands
//! the same `Arc` to the engine, the skills and the backend, so every stamp — a tree transition,
//! an arm measurement, a camera frame, a log line — is a [`Duration`] since the same epoch, and
//! the same tree runs in real time on the robot ([`TokioClock`]) and in virtual time in tests and
//! the simulator ([`VirtualClock`]), where a minute of robot time takes as long as the CPU needs
//! and one seed gives the same run.
//!
//! [`Duration`]: std::time::Duration

#![warn(missing_docs)]

mod clock;
mod tokio_clock;
mod virtual_clock;

pub use clock::{Clock, Sleep};
pub use tokio_clock::TokioClock;
pub use virtual_clock::VirtualClock;
