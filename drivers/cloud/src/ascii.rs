//! ASCII data (PCD `DATA ascii`, PLY `format ascii`): one point a line, its values separated by
//! whitespace; blank lines are skipped.
//!
//! Read from the bytes as they are, one line at a time, without a UTF-8 copy of the data or a
//! list of a line's words: a single line of a hundred million words costs a count, not a
//! gigabyte. The room made for the points is what the data can hold (one character and one
//! separator per value), not what the header says.

use crate::cloud::Points;
use crate::error::{Place, ReadError, quote_bytes};
use crate::layout::Layout;

/// Where the data starts in its file.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Start {
    /// The number of the data's first line.
    pub line: usize,
}

/// The first `n` points of `data`; lines after them are left alone.
pub(crate) fn records(
    data: &[u8],
    start: Start,
    layout: &Layout,
    n: usize,
    path: &str,
) -> Result<Points, ReadError> {
    let values = layout.values;
    // Each point takes at least one character and one separator per value, so the points the
    // data can hold bound the room made for them, whatever `n` says.
    let room = n.min(data.len() / values.saturating_mul(2).max(1) + 1);
    let cols = layout.columns;
    // The slot of `got` a value goes to: x, y, z, confidence, amplitude.
    let slots = [
        Some(cols.xyz[0]),
        Some(cols.xyz[1]),
        Some(cols.xyz[2]),
        cols.confidence,
        cols.amplitude,
    ];
    let wanted = |index: usize| {
        slots
            .iter()
            .position(|c| c.is_some_and(|c| c.value_index == index))
    };
    let mut out = Points::with_capacity(room, cols.confidence.is_some(), cols.amplitude.is_some());
    let mut lines = data.split_inclusive(|&b| b == b'\n');
    let mut line_no = start.line.saturating_sub(1);
    for k in 0..n {
        let line = loop {
            let Some(line) = lines.next() else {
                return Err(ReadError::Data {
                    path: path.to_string(),
                    at: Place::Line(line_no),
                    message: format!("the file ends after {k} of {n} points"),
                });
            };
            line_no += 1;
            if line.iter().any(|b| !b.is_ascii_whitespace()) {
                break line;
            }
        };
        let err = |message: String| ReadError::Data {
            path: path.to_string(),
            at: Place::Line(line_no),
            message: format!("point {k}: {message}"),
        };
        // x, y, z, confidence, amplitude.
        let mut got = [f32::NAN; 5];
        let mut count = 0usize;
        for word in line
            .split(|b| b.is_ascii_whitespace())
            .filter(|w| !w.is_empty())
        {
            if let Some(slot) = wanted(count) {
                got[slot] = number(word)
                    .ok_or_else(|| err(format!("`{}` is not a number", quote_bytes(word))))?;
            }
            count += 1;
        }
        if count != values {
            return Err(err(format!("expected {values} numbers, found {count}")));
        }
        out.push([got[0], got[1], got[2]], got[3], got[4]);
    }
    Ok(out)
}

/// A decimal number (also `nan`, `inf`, as PCL writes them).
fn number(word: &[u8]) -> Option<f32> {
    std::str::from_utf8(word).ok()?.parse::<f32>().ok()
}
