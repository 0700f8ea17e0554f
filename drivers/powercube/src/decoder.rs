//! The streaming frame decoder: bytes in as the port delivers them (any chunking), frames or
//! typed errors out.
//!
//! It is a small state machine over a fixed 11-byte buffer, so a hostile or noisy line can never
//! make it allocate, loop or panic. It resynchronises on STX: bytes outside a frame are skipped,
//! a frame that is corrupt (bad escape, too long, bad length or BCC) is reported once and dropped,
//! and the next STX starts afresh, so one bad frame costs exactly that frame.

use crate::frame::{DLE, ETX, Frame, FrameError, MAX_UNESCAPED, STX};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    /// Waiting for STX; everything else is noise.
    Idle,
    /// Inside a frame.
    Inside,
    /// Inside a frame, the previous byte was DLE.
    Escaped,
}

/// Reassembles frames from a byte stream.
#[derive(Debug, Clone)]
pub struct FrameDecoder {
    state: State,
    buf: [u8; MAX_UNESCAPED],
    len: usize,
    /// Wire bytes since the STX of the current frame (for error positions).
    offset: usize,
    skipped: u64,
}

impl Default for FrameDecoder {
    fn default() -> Self {
        Self::new()
    }
}

impl FrameDecoder {
    /// A decoder waiting for the first STX.
    pub fn new() -> Self {
        FrameDecoder {
            state: State::Idle,
            buf: [0; MAX_UNESCAPED],
            len: 0,
            offset: 0,
            skipped: 0,
        }
    }

    /// Bytes seen outside any frame so far (line noise, a frame's tail after an error).
    pub fn skipped(&self) -> u64 {
        self.skipped
    }

    /// Takes one byte; returns a frame or an error when this byte ended one.
    pub fn push(&mut self, byte: u8) -> Option<Result<Frame, FrameError>> {
        match self.state {
            State::Idle => {
                if byte == STX {
                    self.start();
                } else {
                    self.skipped = self.skipped.saturating_add(1);
                }
                None
            }
            State::Inside => {
                self.offset = self.offset.saturating_add(1);
                match byte {
                    STX => {
                        let received = self.len;
                        self.start();
                        Some(Err(FrameError::Unterminated { received }))
                    }
                    ETX => {
                        self.state = State::Idle;
                        let bytes = self.buf.get(..self.len).unwrap_or(&[]);
                        Some(Frame::from_unescaped(bytes))
                    }
                    DLE => {
                        self.state = State::Escaped;
                        None
                    }
                    b => self.store(b),
                }
            }
            State::Escaped => {
                self.offset = self.offset.saturating_add(1);
                match byte {
                    0x82 | 0x83 | 0x90 => {
                        self.state = State::Inside;
                        self.store(byte & 0x7F)
                    }
                    _ => {
                        let err = FrameError::Escape {
                            byte,
                            offset: self.offset,
                        };
                        // A new frame may start right here; anything else drops this one.
                        if byte == STX {
                            self.start();
                        } else {
                            self.state = State::Idle;
                        }
                        Some(Err(err))
                    }
                }
            }
        }
    }

    /// Takes a chunk of bytes; yields every frame or error it completes, in order.
    pub fn feed<'a>(
        &'a mut self,
        bytes: &'a [u8],
    ) -> impl Iterator<Item = Result<Frame, FrameError>> + 'a {
        bytes.iter().filter_map(move |&b| self.push(b))
    }

    fn start(&mut self) {
        self.state = State::Inside;
        self.len = 0;
        self.offset = 0;
    }

    fn store(&mut self, byte: u8) -> Option<Result<Frame, FrameError>> {
        match self.buf.get_mut(self.len) {
            Some(slot) => {
                *slot = byte;
                self.len += 1;
                None
            }
            None => {
                self.state = State::Idle;
                Some(Err(FrameError::TooLong {
                    limit: MAX_UNESCAPED,
                }))
            }
        }
    }
}
