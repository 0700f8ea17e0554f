//! LZF decompression, for PCD files saved as `DATA binary_compressed` (PCL's
//! `savePCDFileBinaryCompressed`, the format many capture tools write).
//!
//! The format (liblzf): a control byte below 32 starts a run of `ctrl + 1` literal bytes; any
//! other control byte is a back-reference: its top three bits are the length - 2 (7 means "add
//! the next byte"), its low five bits and the following byte the distance - 1 back into the output.

/// Why a compressed block could not be expanded.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum LzfError {
    /// The input ends inside a literal run or a back-reference.
    #[error("compressed data ends early at byte {at}")]
    Truncated {
        /// Input offset.
        at: usize,
    },
    /// A back-reference points before the start of the output.
    #[error("back-reference at byte {at} points {distance} bytes back, before the start")]
    BadReference {
        /// Input offset.
        at: usize,
        /// Distance back.
        distance: usize,
    },
    /// The output would exceed the size the header announced.
    #[error("expands beyond the announced {limit} bytes")]
    TooLong {
        /// Announced size.
        limit: usize,
    },
}

/// Expands `input`; the result must not exceed `limit` bytes.
pub fn decompress(input: &[u8], limit: usize) -> Result<Vec<u8>, LzfError> {
    let mut out: Vec<u8> = Vec::with_capacity(limit);
    let mut ip = 0;
    while ip < input.len() {
        let at = ip;
        let ctrl = input[ip] as usize;
        ip += 1;
        if ctrl < 32 {
            let len = ctrl + 1;
            let run = input.get(ip..ip + len).ok_or(LzfError::Truncated { at })?;
            if out.len() + len > limit {
                return Err(LzfError::TooLong { limit });
            }
            out.extend_from_slice(run);
            ip += len;
        } else {
            let mut len = ctrl >> 5;
            if len == 7 {
                len += *input.get(ip).ok_or(LzfError::Truncated { at })? as usize;
                ip += 1;
            }
            let low = *input.get(ip).ok_or(LzfError::Truncated { at })? as usize;
            ip += 1;
            let distance = ((ctrl & 0x1f) << 8) + low + 1;
            let len = len + 2;
            if distance > out.len() {
                return Err(LzfError::BadReference { at, distance });
            }
            if out.len() + len > limit {
                return Err(LzfError::TooLong { limit });
            }
            // Byte by byte: the source may overlap what is being written (runs).
            let start = out.len() - distance;
            for k in 0..len {
                let b = out[start + k];
                out.push(b);
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literals_and_overlapping_back_references() {
        // "abc", then 6 bytes from 3 back (overlapping): "abcabcabc".
        assert_eq!(
            decompress(&[2, b'a', b'b', b'c', 4 << 5, 2], 9).unwrap(),
            b"abcabcabc"
        );
        // A long reference: 7 in the length bits plus an extra byte (7 + 3 + 2 = 12 bytes of 'x').
        assert_eq!(
            decompress(&[0, b'x', 7 << 5, 3, 0], 13).unwrap(),
            vec![b'x'; 13]
        );
    }

    #[test]
    fn broken_input_is_an_error_not_a_panic() {
        assert_eq!(
            decompress(&[5, 1, 2], 10),
            Err(LzfError::Truncated { at: 0 })
        );
        assert_eq!(
            decompress(&[0, 1, 1 << 5, 9], 10),
            Err(LzfError::BadReference {
                at: 2,
                distance: 10
            })
        );
        assert_eq!(
            decompress(&[3, 1, 2, 3, 4], 2),
            Err(LzfError::TooLong { limit: 2 })
        );
        assert_eq!(
            decompress(&[0, 1, 7 << 5], 50),
            Err(LzfError::Truncated { at: 2 })
        );
    }
}
