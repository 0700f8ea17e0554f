//! [`Sr4000`]: the real camera behind [`RangeCamera`].
//!
//! The backend owns two threads: the camera thread, which makes every library call, and the
//! watchdog, which bounds each capture by a wall-clock timeout. A capture sends its request when
//! it is first polled and awaits a `tokio::sync::oneshot`, so it works under tokio on the robot
//! and under the simulator's own polling loop alike; dropping the future cancels the request
//! (the camera thread skips it if it has not started it). The frame is stamped with the run's
//! clock on the camera thread as `SR_Acquire` is called, the start of the exposure.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use rosie_drivers::{CameraIntrinsics, DriverError, DriverFuture, RangeCamera, RangeFrame};
use rosie_time::Clock;

use crate::camera_thread::CameraThread;
use crate::config::Sr4000Config;
use crate::error::Sr4000Error;
use crate::reply::{ReplySlot, Watchdog};

/// The MESA SR4000 through libmesasr.
pub struct Sr4000 {
    intrinsics: CameraIntrinsics,
    camera: CameraThread,
    watchdog: Watchdog,
    timeout: Duration,
    close_wait: Duration,
    device: Option<String>,
    library: PathBuf,
}

impl Sr4000 {
    /// Loads the library, opens and configures the camera on a new camera thread, and returns
    /// once it is ready (or failed, or `config.open_timeout` passed). Frames are stamped with
    /// `clock`, the run's clock.
    pub fn open(config: Sr4000Config, clock: Arc<dyn Clock>) -> Result<Sr4000, Sr4000Error> {
        config.validate()?;
        let address = config.address.to_string();
        let timeout = config.timeout;
        let close_wait = config.open_timeout;
        let max_range = config.modulation_frequency.map(|f| f.max_range());
        let watchdog = Watchdog::spawn().map_err(|e| Sr4000Error::Open {
            address: address.clone(),
            reason: format!("cannot start the watchdog thread: {e}"),
        })?;
        let (camera, info) = CameraThread::open(config, clock)?;
        let mut intrinsics = CameraIntrinsics::sr4000();
        intrinsics.width = info.width;
        intrinsics.height = info.height;
        if let Some(range) = max_range {
            intrinsics.max_range = range;
        }
        tracing::info!(
            %address,
            width = info.width,
            height = info.height,
            device = info.device.as_deref().unwrap_or("?"),
            library = %info.library.display(),
            "SR4000 open"
        );
        Ok(Sr4000 {
            intrinsics,
            camera,
            watchdog,
            timeout,
            close_wait,
            device: info.device,
            library: info.library,
        })
    }

    /// The camera's `SR_GetDeviceString` (vendor, product), if it gave one.
    pub fn device_string(&self) -> Option<&str> {
        self.device.as_deref()
    }

    /// The library the camera was opened with.
    pub fn library(&self) -> &Path {
        &self.library
    }
}

impl RangeCamera for Sr4000 {
    fn intrinsics(&self) -> &CameraIntrinsics {
        &self.intrinsics
    }

    fn capture(&self) -> DriverFuture<'_, RangeFrame> {
        Box::pin(async move {
            let (slot, reply) = ReplySlot::new();
            if !self.watchdog.arm(self.timeout, slot.clone()) {
                return Err(DriverError::Faulted {
                    device: "camera",
                    reason: "the capture watchdog has stopped".into(),
                });
            }
            if !self.camera.capture(slot) {
                return Err(DriverError::ConnectionLost {
                    device: "camera",
                    reason: "the camera thread has stopped".into(),
                });
            }
            reply.await.unwrap_or_else(|_| {
                Err(DriverError::ConnectionLost {
                    device: "camera",
                    reason: "the camera thread stopped before answering".into(),
                })
            })
        })
    }
}

impl Drop for Sr4000 {
    /// Closes the camera (`SR_Close` on the camera thread), waiting at most `open_timeout`.
    fn drop(&mut self) {
        self.camera.close(self.close_wait);
    }
}
