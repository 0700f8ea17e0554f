//! The RS-232 transport: 38400 baud 8N1, no flow control, frames as in [`frame`](crate::frame).
//!
//! Reads use the port's own timeout, set to what is left of the caller's wait, so a silent line
//! returns in bounded wall time; decoded frames that are not module answers (a request echoed on
//! an RS-485 adapter) or do not parse are logged and skipped.

use std::collections::VecDeque;
use std::io::{Read, Write};
use std::time::{Duration, Instant};

use crate::ModuleId;
use crate::frame::Frame;
use crate::frame::FrameDecoder;
use crate::message::{Reply, Request};
use crate::transport::{Transport, TransportError, nothing_yet};

/// The modules' serial baud rate.
pub const BAUD_RATE: u32 = 38_400;

/// Frames decoded but not yet handed out; more than this many at once is noise, dropped oldest first.
const MAX_PENDING: usize = 32;

/// A PowerCube bus on a serial port.
pub struct SerialTransport {
    port: Box<dyn serialport::SerialPort>,
    name: String,
    decoder: FrameDecoder,
    pending: VecDeque<Frame>,
    corrupt: u64,
}

impl std::fmt::Debug for SerialTransport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SerialTransport")
            .field("port", &self.name)
            .field("corrupt", &self.corrupt)
            .finish()
    }
}

impl SerialTransport {
    /// Opens `path` (e.g. `/dev/ttyS0`, or a pseudo-terminal's slave) at 38400 baud 8N1, for
    /// this process alone, and drops whatever was waiting in its input buffer.
    pub fn open(path: &str) -> Result<Self, TransportError> {
        let link = format!("serial {path}");
        let port = serialport::new(path, BAUD_RATE)
            .data_bits(serialport::DataBits::Eight)
            .parity(serialport::Parity::None)
            .stop_bits(serialport::StopBits::One)
            .flow_control(serialport::FlowControl::None)
            .timeout(Duration::from_millis(10))
            .open()
            .map_err(|source| TransportError::Serial {
                link: link.clone(),
                source,
            })?;
        // Stale bytes from before we opened would only be skipped as noise; clearing is a nicety.
        if let Err(e) = port.clear(serialport::ClearBuffer::Input) {
            tracing::debug!("{link}: could not clear the input buffer: {e}");
        }
        Ok(SerialTransport {
            port,
            name: link,
            decoder: FrameDecoder::new(),
            pending: VecDeque::new(),
            corrupt: 0,
        })
    }

    /// Frames that failed to decode so far.
    pub fn corrupt_frames(&self) -> u64 {
        self.corrupt
    }

    fn io_error(&self, source: std::io::Error) -> TransportError {
        TransportError::Io {
            link: self.name.clone(),
            source,
        }
    }

    fn take_pending(&mut self) -> Option<(ModuleId, Reply)> {
        while let Some(frame) = self.pending.pop_front() {
            match Reply::from_frame(&frame) {
                Ok(reply) => return Some((frame.module, reply)),
                Err(e) => {
                    tracing::debug!(
                        "{}: skipping a frame of module {}: {e}",
                        self.name,
                        frame.module
                    );
                }
            }
        }
        None
    }
}

impl Transport for SerialTransport {
    fn send(&mut self, module: ModuleId, request: &Request) -> Result<(), TransportError> {
        let bytes = request.to_frame(module).encode();
        // No flush: tcdrain only waits for the UART, and on a pseudo-terminal for the reader.
        self.port.write_all(&bytes).map_err(|e| self.io_error(e))
    }

    fn receive(&mut self, timeout: Duration) -> Result<Option<(ModuleId, Reply)>, TransportError> {
        let deadline = Instant::now() + timeout;
        let mut buf = [0u8; 64];
        loop {
            if let Some(answer) = self.take_pending() {
                return Ok(Some(answer));
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Ok(None);
            }
            self.port
                .set_timeout(left.max(Duration::from_millis(1)))
                .map_err(|source| TransportError::Serial {
                    link: self.name.clone(),
                    source,
                })?;
            let n = match self.port.read(&mut buf) {
                Ok(n) => n,
                Err(e) if nothing_yet(&e) => {
                    continue;
                }
                Err(e) => return Err(self.io_error(e)),
            };
            for result in self.decoder.feed(buf.get(..n).unwrap_or(&[])) {
                match result {
                    Ok(frame) => {
                        if self.pending.len() >= MAX_PENDING {
                            self.pending.pop_front();
                        }
                        self.pending.push_back(frame);
                    }
                    Err(e) => {
                        self.corrupt = self.corrupt.saturating_add(1);
                        tracing::warn!("{}: corrupt frame skipped: {e}", self.name);
                    }
                }
            }
        }
    }

    fn describe(&self) -> String {
        self.name.clone()
    }
}
