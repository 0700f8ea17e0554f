//! One open camera: the `SRCAM` handle with the library it came from, and the safe wrappers
//! around each C call.
//!
//! This is the only place with `unsafe` calls into libmesasr. A [`Session`] holds a raw handle,
//! so it is neither `Send` nor `Sync`: it is created, used and dropped (which calls `SR_Close`)
//! on the camera thread, which is how the backend keeps every library call on one thread (the
//! library is not documented as thread-safe).
//!
//! Pointers the library returns are checked before use: the image pointers must be non-null and
//! aligned for `u16`, and they are read as `rows x cols` values, the length libMesaSR.h gives
//! for every image and coordinate array; the frame size itself was checked against the
//! 1024 x 1024 limit when the camera was opened. The buffers stay valid until the next
//! `SR_Acquire`, so a frame is converted before the next one is taken.

use std::ffi::{CString, c_char, c_int};
use std::path::PathBuf;
use std::ptr;
use std::sync::Arc;

use rosie_drivers::{DriverError, RangeFrame};
use rosie_time::Clock;

use crate::config::{Address, DEFAULT_LIBRARY, Sr4000Config};
use crate::conversion::{RawFrame, convert_frame, pixel_count};
use crate::error::{Buffer, FrameError, Sr4000Error};
use crate::library::{MesaLibrary, SrCam};

/// The size of the buffer handed to `SR_GetDeviceString` (its documented text is ~90 chars).
const DEVICE_STRING_CAPACITY: usize = 256;

/// What is known about the camera once it is open.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct CameraInfo {
    /// Columns.
    pub(crate) width: usize,
    /// Rows.
    pub(crate) height: usize,
    /// `SR_GetDeviceString`, if the call succeeded.
    pub(crate) device: Option<String>,
    /// The library that was loaded.
    pub(crate) library: PathBuf,
}

/// An open camera, confined to the thread that opened it.
pub(crate) struct Session {
    lib: MesaLibrary,
    cam: SrCam,
    width: usize,
    height: usize,
    min_confidence: f32,
    x: Vec<f32>,
    y: Vec<f32>,
    z: Vec<f32>,
}

impl Session {
    /// Loads the library, opens the camera, checks its frame size and applies the settings
    /// (`config` was validated by the caller).
    pub(crate) fn open(config: &Sr4000Config) -> Result<(Session, CameraInfo), Sr4000Error> {
        let path = config
            .library
            .clone()
            .unwrap_or_else(|| PathBuf::from(DEFAULT_LIBRARY));
        let lib = MesaLibrary::load(&path)?;
        let cam = open_camera(&lib, &config.address)?;
        // From here on `session` owns the handle: an early return closes the camera.
        let mut session = Session {
            lib,
            cam,
            width: 0,
            height: 0,
            min_confidence: config.min_confidence,
            x: Vec::new(),
            y: Vec::new(),
            z: Vec::new(),
        };
        let (width, height, n) = session.frame_size()?;
        session.width = width;
        session.height = height;
        session.x = vec![0.0; n];
        session.y = vec![0.0; n];
        session.z = vec![0.0; n];
        session.apply_settings(config)?;
        let info = CameraInfo {
            width,
            height,
            device: session.device_string(),
            library: session.lib.path().to_owned(),
        };
        Ok((session, info))
    }

    /// `SR_GetCols` x `SR_GetRows`, refused if zero or over 1024 on a side.
    fn frame_size(&self) -> Result<(usize, usize, usize), Sr4000Error> {
        // SAFETY: `cam` is the open handle from `SR_Open*`.
        let (cols, rows) =
            unsafe { ((self.lib.get_cols)(self.cam), (self.lib.get_rows)(self.cam)) };
        let refuse = |reason| Sr4000Error::FrameSize { cols, rows, reason };
        let width = usize::try_from(cols).map_err(|_| refuse("does not fit in memory"))?;
        let height = usize::try_from(rows).map_err(|_| refuse("does not fit in memory"))?;
        match pixel_count(width, height) {
            Ok(n) => Ok((width, height, n)),
            Err(FrameError::Size { reason, .. }) => Err(refuse(reason)),
            Err(_) => Err(refuse("unusable size")),
        }
    }

    /// Mode (with the confidence map), then the optional settings, then the I/O timeout.
    fn apply_settings(&mut self, config: &Sr4000Config) -> Result<(), Sr4000Error> {
        let checked = |call: &'static str, value: String, code: c_int| {
            if code < 0 {
                Err(Sr4000Error::Setting { call, value, code })
            } else {
                tracing::debug!(call, %value, code, "camera setting applied");
                Ok(())
            }
        };
        let mode = config.effective_mode();
        // SAFETY (every call below): `cam` is the open handle; the arguments are plain values
        // of the types the header declares.
        checked("SR_SetMode", format!("{:#x}", mode.0), unsafe {
            (self.lib.set_mode)(self.cam, mode.0)
        })?;
        if let Some(f) = config.modulation_frequency {
            checked("SR_SetModulationFrequency", format!("{f:?}"), unsafe {
                (self.lib.set_modulation_frequency)(self.cam, f.code())
            })?;
        }
        if let Some(it) = config.integration_time {
            checked("SR_SetIntegrationTime", it.to_string(), unsafe {
                (self.lib.set_integration_time)(self.cam, it)
            })?;
        }
        if let Some(threshold) = config.amplitude_threshold {
            checked("SR_SetAmplitudeThreshold", threshold.to_string(), unsafe {
                (self.lib.set_amplitude_threshold)(self.cam, threshold)
            })?;
        }
        if let Some(ae) = config.auto_exposure {
            let value = format!(
                "{}, {}, {}, {}",
                ae.min_int_time, ae.max_int_time, ae.percent_over_pos, ae.desired_pos
            );
            checked("SR_SetAutoExposure", value, unsafe {
                (self.lib.set_auto_exposure)(
                    self.cam,
                    ae.min_int_time,
                    ae.max_int_time,
                    ae.percent_over_pos,
                    ae.desired_pos,
                )
            })?;
        }
        // `validate` checked that the timeout fits an int of milliseconds.
        let ms = c_int::try_from(config.timeout.as_millis()).unwrap_or(c_int::MAX);
        // SAFETY: as above; `SR_SetTimeout` returns nothing.
        unsafe { (self.lib.set_timeout)(self.cam, ms) };
        Ok(())
    }

    /// `SR_GetDeviceString` as text, up to its first NUL (or the whole buffer if the library
    /// wrote none), `None` if the call failed.
    fn device_string(&self) -> Option<String> {
        let mut buf = [0 as c_char; DEVICE_STRING_CAPACITY];
        let len = c_int::try_from(buf.len()).unwrap_or(c_int::MAX);
        // SAFETY: `buf` is writable for `len` bytes.
        let code = unsafe { (self.lib.get_device_string)(self.cam, buf.as_mut_ptr(), len) };
        if code < 0 {
            tracing::warn!(code, "SR_GetDeviceString failed");
            return None;
        }
        let bytes: Vec<u8> = buf
            .iter()
            .map(|&c| c as u8)
            .take_while(|&b| b != 0)
            .collect();
        Some(String::from_utf8_lossy(&bytes).trim().to_owned())
    }

    /// Takes one frame: stamp, `SR_Acquire`, the three images, `SR_CoordTrfFlt`, conversion.
    ///
    /// The stamp is taken as the acquisition starts, the nearest the library lets us come to
    /// the exposure ([`RangeFrame::stamp`]): after `SR_Acquire` returns, integration and the
    /// transfer (tens of ms) have passed, and a panning head has moved on.
    pub(crate) fn capture(&mut self, clock: &Arc<dyn Clock>) -> Result<RangeFrame, DriverError> {
        let stamp = clock.now();
        // SAFETY: `cam` is the open handle.
        let code = unsafe { (self.lib.acquire)(self.cam) };
        if code < 0 {
            return Err(DriverError::ConnectionLost {
                device: "camera",
                reason: format!("SR_Acquire returned {code}"),
            });
        }
        // The library writes rows x cols floats into our buffers and hands us images of that
        // size: the size must still be the one the buffers were made for.
        match self.frame_size() {
            Ok((w, h, _)) if (w, h) == (self.width, self.height) => {}
            Ok((w, h, _)) => {
                return Err(DriverError::Faulted {
                    device: "camera",
                    reason: format!(
                        "the frame size changed from {}x{} to {w}x{h} while open",
                        self.width, self.height
                    ),
                });
            }
            Err(e) => {
                return Err(DriverError::Faulted {
                    device: "camera",
                    reason: e.to_string(),
                });
            }
        }
        self.convert(stamp).map_err(FrameError::into_driver_error)
    }

    fn convert(&mut self, stamp: std::time::Duration) -> Result<RangeFrame, FrameError> {
        let n = self.x.len();
        let pitch = c_int::try_from(std::mem::size_of::<f32>()).unwrap_or(4);
        // SAFETY: x, y, z each hold rows x cols floats, the length the header requires, with
        // a pitch of one float.
        let code = unsafe {
            (self.lib.coord_trf_flt)(
                self.cam,
                self.x.as_mut_ptr(),
                self.y.as_mut_ptr(),
                self.z.as_mut_ptr(),
                pitch,
                pitch,
                pitch,
            )
        };
        if code < 0 {
            return Err(FrameError::CoordinateTransform { code });
        }
        let distance = self.image(0, Buffer::Distance, n)?;
        let amplitude = self.image(1, Buffer::Amplitude, n)?;
        let confidence = self.image(2, Buffer::Confidence, n)?;
        let raw = RawFrame {
            width: self.width,
            height: self.height,
            distance,
            amplitude,
            confidence,
            x: &self.x,
            y: &self.y,
            z: &self.z,
        };
        convert_frame(&raw, self.min_confidence, stamp)
    }

    /// Image `index` as `n` u16 values, borrowed until the next acquisition (`&mut self`).
    fn image(&self, index: u8, buffer: Buffer, n: usize) -> Result<&[u16], FrameError> {
        // SAFETY: `cam` is the open handle; the index is one the header documents.
        let p = unsafe { (self.lib.get_image)(self.cam, index) }.cast::<u16>();
        if p.is_null() {
            return Err(FrameError::Missing { buffer });
        }
        if !p.is_aligned() {
            return Err(FrameError::Misaligned {
                buffer,
                address: p as usize,
            });
        }
        // SAFETY: non-null and aligned; the library owns `rows x cols` u16 values there (the
        // image size the header documents) until the next `SR_Acquire`, which needs `&mut self`
        // and so cannot happen while this borrow lives.
        Ok(unsafe { std::slice::from_raw_parts(p.cast_const(), n) })
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        // SAFETY: `cam` is the open handle, closed exactly once, here.
        let code = unsafe { (self.lib.close)(self.cam) };
        if code < 0 {
            tracing::warn!(code, "SR_Close failed");
        } else {
            tracing::debug!("SR4000 closed");
        }
    }
}

/// `SR_OpenETH` / `SR_OpenUSB`; `<= 0` (the number of cameras opened) means none answered.
fn open_camera(lib: &MesaLibrary, address: &Address) -> Result<SrCam, Sr4000Error> {
    let mut cam: SrCam = ptr::null_mut();
    let (call, code) = match address {
        Address::Ethernet(ip) => {
            let c_ip = CString::new(ip.as_str()).map_err(|_| Sr4000Error::InvalidConfig {
                field: "address",
                reason: format!("{ip:?} contains a NUL byte"),
            })?;
            // SAFETY: `cam` is a valid out-pointer, `c_ip` a NUL-terminated string that
            // outlives the call.
            ("SR_OpenETH", unsafe {
                (lib.open_eth)(&mut cam, c_ip.as_ptr())
            })
        }
        // SAFETY: `cam` is a valid out-pointer.
        Address::Usb(serial) => ("SR_OpenUSB", unsafe { (lib.open_usb)(&mut cam, *serial) }),
    };
    if code <= 0 || cam.is_null() {
        return Err(Sr4000Error::NoCamera {
            address: address.to_string(),
            call,
            code,
        });
    }
    Ok(cam)
}
