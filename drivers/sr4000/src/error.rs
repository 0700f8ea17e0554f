//! The backend's own errors: one enum for bringing the camera up (loading the library, opening
//! the camera, applying settings), one for turning the library's buffers into a frame.
//!
//! They are separate because they reach different people: an [`Sr4000Error`] is read by the
//! operator running `check-hardware` or starting the robot, so each message says what to do
//! about it; a [`FrameError`] is a malformed frame found at run time, which a capture reports to
//! the skill as a [`DriverError`] (see [`FrameError::into_driver_error`]).

use std::path::{Path, PathBuf};

use rosie_drivers::DriverError;

/// Why the camera could not be brought up (or probed).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Sr4000Error {
    /// The vendor library could not be loaded.
    #[error(
        "libmesasr not found at {}: install the MESA driver or set `library:` in robot.yaml ({reason})",
        searched(path)
    )]
    LibraryNotFound {
        /// The path (or bare file name searched on the loader path) that was tried.
        path: PathBuf,
        /// What the dynamic loader said.
        reason: String,
    },
    /// The library loaded but lacks a function this backend calls.
    #[error(
        "{} has no symbol {symbol}: it is not a libmesasr this backend can use (expected the libMesaSR C API)",
        library.display()
    )]
    MissingSymbol {
        /// The library that was loaded.
        library: PathBuf,
        /// The missing function, e.g. `SR_CoordTrfFlt`.
        symbol: &'static str,
    },
    /// `SR_OpenETH` / `SR_OpenUSB` found no camera (returned `<= 0`, the number of cameras
    /// opened).
    #[error("no SR4000 answered at {address} ({call} returned {code})")]
    NoCamera {
        /// The configured address, as written.
        address: String,
        /// `SR_OpenETH` or `SR_OpenUSB`.
        call: &'static str,
        /// What the call returned.
        code: i32,
    },
    /// A setting was refused by the camera (the call returned a negative value).
    #[error("the SR4000 refused {call}({value}): it returned {code}")]
    Setting {
        /// The libMesaSR call, e.g. `SR_SetIntegrationTime`.
        call: &'static str,
        /// The value that was set, as text.
        value: String,
        /// The negative return code.
        code: i32,
    },
    /// The camera reports a frame size this backend refuses (zero, or over 1024 x 1024).
    #[error("the SR4000 reports a {cols} x {rows} frame: {reason}")]
    FrameSize {
        /// `SR_GetCols`.
        cols: u32,
        /// `SR_GetRows`.
        rows: u32,
        /// Why it is refused.
        reason: &'static str,
    },
    /// A configuration value is unusable.
    #[error("camera configuration: `{field}`: {reason}")]
    InvalidConfig {
        /// The field (its robot.yaml key).
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The camera thread did not finish opening in time (or could not be started).
    #[error("opening the SR4000 at {address}: {reason}")]
    Open {
        /// The configured address.
        address: String,
        /// What went wrong.
        reason: String,
    },
    /// The probe's test frame could not be captured.
    #[error("the SR4000 opened but its test frame failed: {0}")]
    Capture(DriverError),
}

/// Where the loader looked for `path`: the path itself, or for a bare file name the loader's
/// search path.
fn searched(path: &Path) -> String {
    if path.components().count() == 1 {
        format!(
            "{} (searched on the loader path: LD_LIBRARY_PATH, the ld.so cache, /lib, /usr/lib)",
            path.display()
        )
    } else {
        path.display().to_string()
    }
}

/// Which of the library's buffers a [`FrameError`] is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Buffer {
    /// Image 0, `u16` distance.
    Distance,
    /// Image 1, `u16` amplitude.
    Amplitude,
    /// Image 2, `u16` confidence map.
    Confidence,
    /// `SR_CoordTrfFlt` x.
    X,
    /// `SR_CoordTrfFlt` y.
    Y,
    /// `SR_CoordTrfFlt` z.
    Z,
}

impl Buffer {
    /// The buffer's name in messages.
    pub fn name(self) -> &'static str {
        match self {
            Buffer::Distance => "distance image (0)",
            Buffer::Amplitude => "amplitude image (1)",
            Buffer::Confidence => "confidence image (2)",
            Buffer::X => "x coordinates",
            Buffer::Y => "y coordinates",
            Buffer::Z => "z coordinates",
        }
    }
}

/// A frame that cannot be converted.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FrameError {
    /// Width or height is zero or over the 1024-pixel limit, or their product overflows.
    #[error("refusing a {width} x {height} frame: {reason}")]
    Size {
        /// Columns.
        width: usize,
        /// Rows.
        height: usize,
        /// Why.
        reason: &'static str,
    },
    /// A buffer does not hold exactly `width * height` values.
    #[error("{} holds {actual} values, the {width} x {height} frame needs {expected}", buffer.name())]
    Length {
        /// The buffer.
        buffer: Buffer,
        /// Columns of the frame.
        width: usize,
        /// Rows of the frame.
        height: usize,
        /// `width * height`.
        expected: usize,
        /// What the buffer holds.
        actual: usize,
    },
    /// The library returned no buffer (a null pointer) for an image.
    #[error("the library returned no {} (null pointer)", buffer.name())]
    Missing {
        /// The buffer.
        buffer: Buffer,
    },
    /// The library returned a buffer not aligned for its element type.
    #[error("the library returned a misaligned {} at {address:#x}", buffer.name())]
    Misaligned {
        /// The buffer.
        buffer: Buffer,
        /// Its address.
        address: usize,
    },
    /// `SR_CoordTrfFlt` failed.
    #[error("SR_CoordTrfFlt returned {code}")]
    CoordinateTransform {
        /// Its negative return code.
        code: i32,
    },
}

impl FrameError {
    /// The error a capture reports: the camera delivered something unusable, so it is a device
    /// fault, not a lost link or a timeout.
    pub fn into_driver_error(self) -> DriverError {
        DriverError::Faulted {
            device: "camera",
            reason: format!("unusable frame: {self}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bare_library_name_says_it_was_searched_on_the_loader_path() {
        let e = Sr4000Error::LibraryNotFound {
            path: PathBuf::from("libmesasr.so"),
            reason: "cannot open shared object file".into(),
        };
        assert_eq!(
            e.to_string(),
            "libmesasr not found at libmesasr.so (searched on the loader path: LD_LIBRARY_PATH, \
             the ld.so cache, /lib, /usr/lib): install the MESA driver or set `library:` in \
             robot.yaml (cannot open shared object file)"
        );
        let e = Sr4000Error::LibraryNotFound {
            path: PathBuf::from("/opt/mesa/libmesasr.so"),
            reason: "no such file".into(),
        };
        assert!(
            e.to_string()
                .starts_with("libmesasr not found at /opt/mesa/libmesasr.so: install")
        );
    }

    #[test]
    fn frame_errors_become_camera_faults() {
        let e = FrameError::Missing {
            buffer: Buffer::Confidence,
        };
        assert_eq!(
            e.into_driver_error(),
            DriverError::Faulted {
                device: "camera",
                reason:
                    "unusable frame: the library returned no confidence image (2) (null pointer)"
                        .into()
            }
        );
    }
}
