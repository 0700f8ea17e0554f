//! Binary data: records one after another (PCD `binary`, PLY `binary_little_endian` and
//! `binary_big_endian`), or field after field (a decompressed PCD `binary_compressed` block: all
//! the x, then all the y, ...).
//!
//! The points are counted against the bytes that are there before any room is made for them,
//! so a header that announces a trillion points costs nothing but its error message.

use crate::cloud::Points;
use crate::error::{Place, ReadError};
use crate::layout::{Column, Layout};

/// The `n` records at the start of `data` (which starts at byte `offset` of the file `path`).
/// Bytes after them are left alone (a PLY's faces, say).
pub(crate) fn records(
    data: &[u8],
    offset: usize,
    layout: &Layout,
    n: usize,
    big_endian: bool,
    path: &str,
) -> Result<Points, ReadError> {
    let rb = layout.record_bytes;
    let need = needed_bytes(n, layout, offset, path)?;
    let Some(data) = data.get(..need).filter(|_| rb > 0) else {
        return Err(ReadError::Data {
            path: path.to_string(),
            at: Place::Byte(offset.saturating_add(data.len())),
            message: format!(
                "the file ends: the data holds {} bytes, {n} points of {rb} bytes need {need}",
                data.len()
            ),
        });
    };
    let cols = layout.columns;
    let mut out = Points::with_capacity(n, cols.confidence.is_some(), cols.amplitude.is_some());
    for rec in data.chunks_exact(rb) {
        let value = |c: &Column| {
            c.scalar
                .read(rec.get(c.byte_offset..).unwrap_or_default(), big_endian)
        };
        let xyz = cols.xyz.each_ref().map(value);
        out.push(
            xyz,
            cols.confidence.as_ref().map_or(0.0, value),
            cols.amplitude.as_ref().map_or(0.0, value),
        );
    }
    Ok(out)
}

/// The points of a block holding the fields one after another, `n` values of each (PCD
/// `binary_compressed`, little-endian). The caller has checked that `soa` holds exactly `n`
/// records' bytes.
pub(crate) fn fields_apart(soa: &[u8], layout: &Layout, n: usize) -> Points {
    let cols = layout.columns;
    // A field's values start after all the values of the fields before it: at n times its
    // offset in a record, which is at most n * record_bytes = soa.len(), so it cannot overflow.
    // Where each column starts and how wide its values are, worked out once per column.
    let place = |c: &'_ Column| {
        let width = layout
            .fields
            .get(c.field)
            .map_or(0, |f| f.count * f.scalar.size());
        (n.saturating_mul(c.byte_offset), width)
    };
    let xyz_at = cols.xyz.each_ref().map(place);
    let confidence_at = cols.confidence.as_ref().map(|c| (c, place(c)));
    let amplitude_at = cols.amplitude.as_ref().map(|c| (c, place(c)));
    let value = |c: &Column, (start, width): (usize, usize), k: usize| {
        let at = start.saturating_add(k.saturating_mul(width));
        c.scalar.read(soa.get(at..).unwrap_or_default(), false)
    };
    let mut out = Points::with_capacity(n, cols.confidence.is_some(), cols.amplitude.is_some());
    for k in 0..n {
        let xyz = [0, 1, 2].map(|a| value(&cols.xyz[a], xyz_at[a], k));
        out.push(
            xyz,
            confidence_at.map_or(0.0, |(c, at)| value(c, at, k)),
            amplitude_at.map_or(0.0, |(c, at)| value(c, at, k)),
        );
    }
    out
}

/// `n` records' bytes, or an error when that overflows.
pub(crate) fn needed_bytes(
    n: usize,
    layout: &Layout,
    offset: usize,
    path: &str,
) -> Result<usize, ReadError> {
    n.checked_mul(layout.record_bytes)
        .ok_or_else(|| ReadError::Data {
            path: path.to_string(),
            at: Place::Byte(offset),
            message: format!(
                "{n} points of {} bytes are more bytes than this machine can address",
                layout.record_bytes
            ),
        })
}
