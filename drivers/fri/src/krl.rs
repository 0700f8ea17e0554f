//! The KRL data block both datagrams carry: the channel between the remote side and the robot
//! controller's KRL program (the only way the remote can ask for command mode).

use crate::wire::{f32s_at, i32_at, put_f32s, put_u16, put_u32, u16_at};

/// Offset of the KRL block in both datagrams.
pub(crate) const KRL_AT: usize = 8;

/// `$FRI_FRM_REA[16]`, `$FRI_FRM_INT[16]`, `$FRI_FRM_BOOL` (16 flags as bits): 132 bytes at
/// offset 8, the same in both directions.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct KrlData {
    /// `realData[16]`.
    pub real: [f32; 16],
    /// `intData[16]`.
    pub int: [i32; 16],
    /// `boolData`: flag `i` is bit `i`.
    pub bools: u16,
}

impl KrlData {
    pub(crate) fn read<const N: usize>(b: &[u8; N]) -> Self {
        Self {
            real: f32s_at(b, KRL_AT),
            int: std::array::from_fn(|i| i32_at(b, KRL_AT + 64 + 4 * i)),
            bools: u16_at(b, KRL_AT + 128),
        }
    }

    pub(crate) fn write<const N: usize>(&self, b: &mut [u8; N]) {
        put_f32s(b, KRL_AT, &self.real);
        for (i, v) in self.int.iter().enumerate() {
            put_u32(b, KRL_AT + 64 + 4 * i, *v as u32);
        }
        put_u16(b, KRL_AT + 128, self.bools);
        put_u16(b, KRL_AT + 130, 0);
    }

    /// Flag `bit` (0-15) of `boolData`.
    pub fn flag(&self, bit: u8) -> bool {
        bit < 16 && self.bools & (1 << bit) != 0
    }

    /// Set or clear flag `bit` (0-15; others are ignored).
    pub fn set_flag(&mut self, bit: u8, on: bool) {
        if bit < 16 {
            if on {
                self.bools |= 1 << bit;
            } else {
                self.bools &= !(1 << bit);
            }
        }
    }
}
