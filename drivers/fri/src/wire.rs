//! Little-endian field access at fixed offsets of a datagram whose length was already checked.
//!
//! FRI's datagrams are C structs sent as they lie in memory (little-endian, 4-byte aligned), so a
//! field is a type at an offset. Both codecs work on `[u8; N]` arrays of the exact datagram size:
//! with the length checked once at the edge, every read and write below is in bounds by
//! construction (the offsets are constants of the layout, tested against hardware.md's table).

pub(crate) fn u16_at<const N: usize>(b: &[u8; N], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}

pub(crate) fn u32_at<const N: usize>(b: &[u8; N], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

pub(crate) fn i32_at<const N: usize>(b: &[u8; N], at: usize) -> i32 {
    u32_at(b, at) as i32
}

pub(crate) fn f32_at<const N: usize>(b: &[u8; N], at: usize) -> f32 {
    f32::from_bits(u32_at(b, at))
}

pub(crate) fn f32s_at<const N: usize, const K: usize>(b: &[u8; N], at: usize) -> [f32; K] {
    std::array::from_fn(|i| f32_at(b, at + 4 * i))
}

pub(crate) fn put_u16<const N: usize>(b: &mut [u8; N], at: usize, v: u16) {
    b[at..at + 2].copy_from_slice(&v.to_le_bytes());
}

pub(crate) fn put_u32<const N: usize>(b: &mut [u8; N], at: usize, v: u32) {
    b[at..at + 4].copy_from_slice(&v.to_le_bytes());
}

pub(crate) fn put_f32<const N: usize>(b: &mut [u8; N], at: usize, v: f32) {
    put_u32(b, at, v.to_bits());
}

pub(crate) fn put_f32s<const N: usize>(b: &mut [u8; N], at: usize, v: &[f32]) {
    for (i, x) in v.iter().enumerate() {
        put_f32(b, at + 4 * i, *x);
    }
}
