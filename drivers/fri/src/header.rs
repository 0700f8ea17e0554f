//! The 8-byte header every FRI datagram starts with, and the wrapping sequence counters in it.
//!
//! Each side counts the datagrams it sends in a `u16` that wraps; the answer reflects the
//! counter of the measurement it answers. Loss, reordering and lateness are all read off these
//! counters, so they are compared with wrapping arithmetic ([`seq_ahead`]): after 65535 comes 0.

use crate::error::DecodeError;
use crate::wire::{put_u16, u16_at};

/// `sendSeqCount, reflSeqCount, packetSize, datagramId`, four `u16` at offset 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Header {
    /// The sender's own counter, one more for every datagram it sends (wrapping).
    pub send_seq: u16,
    /// The other side's `send_seq` of the last datagram this one answers or saw.
    pub refl_seq: u16,
    /// The datagram's length in bytes (916 measurement, 376 command).
    pub packet_size: u16,
    /// Which datagram this is (0x2006 measurement, 0x1005 command).
    pub datagram_id: u16,
}

impl Header {
    pub(crate) fn read<const N: usize>(b: &[u8; N]) -> Self {
        Self {
            send_seq: u16_at(b, 0),
            refl_seq: u16_at(b, 2),
            packet_size: u16_at(b, 4),
            datagram_id: u16_at(b, 6),
        }
    }

    pub(crate) fn write<const N: usize>(&self, b: &mut [u8; N]) {
        put_u16(b, 0, self.send_seq);
        put_u16(b, 2, self.refl_seq);
        put_u16(b, 4, self.packet_size);
        put_u16(b, 6, self.datagram_id);
    }

    /// The header of a datagram of `N` bytes that must be `id`: its size and id fields checked.
    pub(crate) fn checked<const N: usize>(
        b: &[u8; N],
        datagram: &'static str,
        id: u16,
    ) -> Result<Self, DecodeError> {
        let h = Self::read(b);
        if usize::from(h.packet_size) != N {
            return Err(DecodeError::PacketSize {
                datagram,
                field: h.packet_size,
                expected: N,
            });
        }
        if h.datagram_id != id {
            return Err(DecodeError::DatagramId {
                datagram,
                found: h.datagram_id,
                expected: id,
            });
        }
        Ok(h)
    }
}

/// How far `a` is ahead of `b` on the wrapping counter: positive when `a` came later, negative
/// when earlier (a reordered or duplicated datagram), assuming they are less than half the
/// counter's range (32768 datagrams, 65 s at 500 Hz) apart.
pub fn seq_ahead(a: u16, b: u16) -> i32 {
    i32::from(a.wrapping_sub(b) as i16)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_counters_compare_across_the_wrap() {
        assert_eq!(seq_ahead(0, 65535), 1);
        assert_eq!(seq_ahead(65535, 0), -1);
        assert_eq!(seq_ahead(5, 5), 0);
        assert_eq!(seq_ahead(30, 9), 21);
        assert_eq!(seq_ahead(9, 30), -21);
    }
}
