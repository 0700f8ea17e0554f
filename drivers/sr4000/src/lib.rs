//! The MESA SR4000 time-of-flight camera through the vendor's C library, libmesasr, loaded at
//! run time.
//!
//! The camera's protocol is private to the vendor library, so this backend drives the library
//! rather than the wire: [`Sr4000::open`] loads `libmesasr.so` with `dlopen` (the project builds
//! and tests without it), resolves every function it will call, opens the camera over Ethernet
//! or USB on a dedicated camera thread and applies the configured settings; every later call
//! (acquire, read the images, coordinate transform, close) happens on that same thread, because
//! the library is not documented as thread-safe. [`RangeCamera::capture`] asks that thread for
//! a frame and awaits the answer on a oneshot channel, bounded by a wall-clock timeout.
//!
//! The library's buffers become a [`RangeFrame`](rosie_drivers::RangeFrame) in
//! [`convert_frame`], a pure function: the SR4000's own axes (x left, y up, z forward) turned
//! into the optical frame (x right, y down, z forward), pixels without a return dropped, the
//! confidence scaled to 0..1 ([`axes`] and the conversion's docs give the details and sources).
//!
//! [`probe`] is the `check-hardware` check: open, device string, frame size, one frame's valid
//! pixel count, close.
//!
//! The tests run the real loading path against a stand-in library with the same C signatures
//! (`tests/standin/mesasr_standin.c`), compiled by the test with the system C compiler.
//!
//! [`RangeCamera::capture`]: rosie_drivers::RangeCamera::capture

#![warn(missing_docs)]

pub mod axes;
mod backend;
mod camera_thread;
mod config;
mod conversion;
mod error;
mod library;
mod probe;
mod reply;
mod session;

pub use backend::Sr4000;
pub use config::{
    AcquireMode, Address, AutoExposure, DEFAULT_LIBRARY, ModulationFrequency, Sr4000Config,
};
pub use conversion::{MAX_SIDE, RawFrame, convert_frame};
pub use error::{Buffer, FrameError, Sr4000Error};
pub use probe::{ProbeReport, probe};
