//! LZF decompression, for PCD files saved as `DATA binary_compressed` (PCL's
//! `savePCDFileBinaryCompressed`, the format many capture tools write).
//!
//! The format (liblzf): a control byte below 32 starts a run of `ctrl + 1` literal bytes; any
//! other control byte is a back-reference: its top three bits are the length - 2 (7 means "add
//! the next byte"), its low five bits and the following byte the distance - 1 back into the
//! output.
//!
//! Hand-written rather than the `lzf` crate, which is deprecated (its crates.io description
//! says so), and because the decoder must be hostile-input safe in ways a general one need not:
//! the output never grows past the size the caller announced, which itself is bounded by
//! [`MAX_EXPANSION`] times the input, and a reference before the start of the output, a block
//! cut short or one that expands to less than announced is an error at a byte offset.

/// The most bytes one input byte can expand to: a long back-reference is 3 bytes for at most
/// 264 output bytes. A block claiming more than this many times its length is refused before
/// anything is allocated.
pub const MAX_EXPANSION: usize = 88;

/// Why a compressed block could not be expanded. Offsets (`at`) are from the start of the block,
/// and left out of the messages: [`crate::ReadError::Compressed`] puts the file's offset first.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum LzfError {
    /// The input ends inside a literal run or a back-reference.
    #[error("the block ends inside a literal run or a back-reference")]
    Truncated {
        /// Offset of the cut instruction.
        at: usize,
    },
    /// A back-reference points before the start of the output.
    #[error("a back-reference reaches {distance} bytes back, but only {produced} bytes are out")]
    BadReference {
        /// Offset of the back-reference.
        at: usize,
        /// Distance back.
        distance: usize,
        /// Bytes expanded so far.
        produced: usize,
    },
    /// The output would exceed the size the header announced.
    #[error("expands beyond the {limit} bytes the header announced")]
    TooLong {
        /// Offset of the instruction.
        at: usize,
        /// Announced size.
        limit: usize,
    },
    /// The input ends before the output reaches the announced size.
    #[error("expands to {produced} bytes, the header announced {expected}")]
    TooShort {
        /// Announced size.
        expected: usize,
        /// Bytes the block expanded to.
        produced: usize,
    },
}

impl LzfError {
    /// Offset in the block where the problem is (the block's end for [`LzfError::TooShort`]).
    pub fn offset(&self, block_len: usize) -> usize {
        match *self {
            LzfError::Truncated { at }
            | LzfError::BadReference { at, .. }
            | LzfError::TooLong { at, .. } => at,
            LzfError::TooShort { .. } => block_len,
        }
    }
}

/// Expands `input` to exactly `size` bytes.
pub fn decompress(input: &[u8], size: usize) -> Result<Vec<u8>, LzfError> {
    // Bounded by the input whatever `size` claims, so a wrong size cannot reserve gigabytes.
    let mut out: Vec<u8> = Vec::with_capacity(size.min(input.len().saturating_mul(MAX_EXPANSION)));
    let mut ip = 0;
    while let Some(&ctrl) = input.get(ip) {
        let at = ip;
        let ctrl = ctrl as usize;
        ip += 1;
        if ctrl < 32 {
            let len = ctrl + 1;
            let run = input.get(ip..ip + len).ok_or(LzfError::Truncated { at })?;
            if out.len() + len > size {
                return Err(LzfError::TooLong { at, limit: size });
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
                return Err(LzfError::BadReference {
                    at,
                    distance,
                    produced: out.len(),
                });
            }
            if out.len() + len > size {
                return Err(LzfError::TooLong { at, limit: size });
            }
            let start = out.len() - distance;
            if distance >= len {
                out.extend_from_within(start..start + len);
            } else {
                // The source overlaps what is being written (a run): byte by byte.
                for k in start..start + len {
                    let b = out[k];
                    out.push(b);
                }
            }
        }
    }
    if out.len() != size {
        return Err(LzfError::TooShort {
            expected: size,
            produced: out.len(),
        });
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
        // A reference that does not overlap: "abcd", then 3 bytes from 4 back.
        assert_eq!(
            decompress(&[3, b'a', b'b', b'c', b'd', 1 << 5, 3], 7).unwrap(),
            b"abcdabc"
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
                distance: 10,
                produced: 1
            })
        );
        assert_eq!(
            decompress(&[3, 1, 2, 3, 4], 2),
            Err(LzfError::TooLong { at: 0, limit: 2 })
        );
        assert_eq!(
            decompress(&[0, 1, 7 << 5], 50),
            Err(LzfError::Truncated { at: 2 })
        );
        assert_eq!(
            decompress(&[0, 1], 2),
            Err(LzfError::TooShort {
                expected: 2,
                produced: 1
            })
        );
    }

    #[test]
    fn a_huge_announced_size_reserves_only_what_the_input_can_make() {
        // 4 GiB announced for 2 input bytes: the reservation is capped at 176 bytes.
        let e = decompress(&[0, 1], u32::MAX as usize).unwrap_err();
        assert!(matches!(e, LzfError::TooShort { produced: 1, .. }));
    }
}
