//! PCD `DATA binary_compressed`: two little-endian u32 (the compressed and the expanded size),
//! then LZF data that expands to the fields one after another (all x, then all y, ...).
//!
//! Both sizes come from the file, so both are checked before anything is allocated: the
//! expanded size must be exactly POINTS x the record size (`pcd-rs` 0.13 panics when it is
//! smaller), within the reader's byte limit, and no more than LZF can make of the compressed
//! size ([`MAX_EXPANSION`] per byte); the compressed size must fit in the file.

use crate::binary::{fields_apart, needed_bytes};
use crate::cloud::Points;
use crate::error::{Place, ReadError};
use crate::layout::Layout;
use crate::lzf::{self, MAX_EXPANSION};

/// The `n` points of the compressed block at the start of `data` (byte `offset` of the file);
/// the block may expand to at most `max_bytes`.
pub(crate) fn records(
    data: &[u8],
    offset: usize,
    layout: &Layout,
    n: usize,
    max_bytes: u64,
    path: &str,
) -> Result<Points, ReadError> {
    let err = |at: usize, message: String| ReadError::Data {
        path: path.to_string(),
        at: Place::Byte(offset.saturating_add(at)),
        message,
    };
    let (Some(packed), Some(expanded)) = (word(data, 0), word(data, 4)) else {
        return Err(err(
            data.len(),
            format!(
                "the file ends: the binary_compressed block starts with two 4-byte sizes, the \
                 data holds {} bytes",
                data.len()
            ),
        ));
    };
    let rb = layout.record_bytes;
    let need = needed_bytes(n, layout, offset, path)?;
    if expanded != need {
        return Err(err(
            4,
            format!("the block expands to {expanded} bytes, {n} points of {rb} bytes need {need}"),
        ));
    }
    if expanded as u64 > max_bytes {
        return Err(err(
            4,
            format!("the block expands to {expanded} bytes, more than the limit of {max_bytes}"),
        ));
    }
    let block = data.get(8..).and_then(|b| b.get(..packed)).ok_or_else(|| {
        err(
            0,
            format!(
                "the compressed block is {packed} bytes, the file holds {} after its sizes",
                data.len().saturating_sub(8)
            ),
        )
    })?;
    if expanded > packed.saturating_mul(MAX_EXPANSION) {
        return Err(err(
            4,
            format!(
                "a {packed}-byte LZF block cannot expand to {expanded} bytes (at most \
                 {MAX_EXPANSION} per byte)"
            ),
        ));
    }
    let soa = lzf::decompress(block, expanded).map_err(|source| ReadError::Compressed {
        path: path.to_string(),
        offset: offset
            .saturating_add(8)
            .saturating_add(source.offset(block.len())),
        source,
    })?;
    Ok(fields_apart(&soa, layout, n))
}

/// The little-endian u32 at `at`, as a size.
fn word(data: &[u8], at: usize) -> Option<usize> {
    let bytes = data.get(at..)?.first_chunk::<4>()?;
    usize::try_from(u32::from_le_bytes(*bytes)).ok()
}
