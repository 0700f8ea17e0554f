//! The text header both formats start with: lines, their numbers, and their words, read without
//! holding more than one line at a time.
//!
//! A hostile header can be a gigabyte of newlines or one line of a hundred million words, so
//! nothing here collects lines, and a line's words are collected only up to a cap
//! ([`MAX_WORDS`]): the cost of a header is at most a few kilobytes whatever the file holds.

use std::borrow::Cow;

use crate::error::quote;

/// How much of a header line that is not UTF-8 is decoded (bytes).
const MAX_DECODED_BAD_LINE: usize = 4096;

/// The most words a header line may have: fields of a PCD (FIELDS, SIZE, TYPE, COUNT), and
/// what any PLY header line needs. Real clouds have a few dozen fields at most (PCL's
/// largest point types have under 40), so this only stops hostile headers.
pub(crate) const MAX_WORDS: usize = 1024;

/// One header line.
pub(crate) struct Line<'a> {
    /// Counted from 1.
    pub number: usize,
    /// Without surrounding whitespace (and without the `\r` of a CRLF line end).
    pub text: Cow<'a, str>,
}

impl Line<'_> {
    /// The first word, if the line has one.
    pub fn keyword(&self) -> Option<&str> {
        self.text.split_ascii_whitespace().next()
    }

    /// The words after the first, at most [`MAX_WORDS`] of them.
    pub fn values(&self) -> Result<Vec<&str>, String> {
        let mut words = self.text.split_ascii_whitespace().skip(1);
        let values: Vec<&str> = words.by_ref().take(MAX_WORDS).collect();
        if words.next().is_some() {
            return Err(format!(
                "more than {MAX_WORDS} values on one line; no point cloud has that many fields"
            ));
        }
        Ok(values)
    }
}

/// The lines of a header, one at a time; [`Lines::rest`] is what follows the last line taken.
pub(crate) struct Lines<'a> {
    bytes: &'a [u8],
    pos: usize,
    number: usize,
}

impl<'a> Lines<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        Self {
            bytes,
            pos: 0,
            number: 0,
        }
    }

    /// The bytes after the last line taken, and their offset in the file.
    pub fn rest(&self) -> (&'a [u8], usize) {
        (&self.bytes[self.pos..], self.pos)
    }

    /// The number of the last line taken (0 before the first).
    pub fn number(&self) -> usize {
        self.number
    }
}

impl<'a> Iterator for Lines<'a> {
    type Item = Line<'a>;

    fn next(&mut self) -> Option<Line<'a>> {
        let rest = self.bytes.get(self.pos..).filter(|r| !r.is_empty())?;
        let (line, taken) = match rest.iter().position(|&b| b == b'\n') {
            Some(end) => (&rest[..end], end + 1),
            None => (rest, rest.len()),
        };
        self.pos += taken;
        self.number += 1;
        let text = match std::str::from_utf8(line) {
            Ok(s) => Cow::Borrowed(s.trim()),
            // Not text: only its start is decoded (each bad byte becomes a 3-byte U+FFFD, so a
            // whole line of them would cost three times its length), enough for any keyword and
            // for the error that quotes it.
            Err(_) => {
                let start = &line[..line.len().min(MAX_DECODED_BAD_LINE)];
                Cow::Owned(String::from_utf8_lossy(start).trim().to_owned())
            }
        };
        Some(Line {
            number: self.number,
            text,
        })
    }
}

/// A whole number from a header, with a message that says what was wrong with it.
pub(crate) fn whole(key: &str, word: &str) -> Result<usize, String> {
    word.parse::<usize>().map_err(|_| {
        format!(
            "`{key}` needs whole numbers from 0 to {}, got `{}`",
            usize::MAX,
            quote(word)
        )
    })
}

/// The one whole number a line like `WIDTH 176` holds.
pub(crate) fn single(key: &str, values: &[&str]) -> Result<usize, String> {
    match values {
        [v] => whole(key, v),
        _ => Err(format!(
            "`{key}` needs one whole number, got {} values",
            values.len()
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_count_from_one_and_rest_is_after_the_last_taken() {
        let bytes = b"a b\r\n\n  c  \nrest";
        let mut lines = Lines::new(bytes);
        let first = lines.next().map(|l| (l.number, l.text.to_string()));
        assert_eq!(first, Some((1, "a b".to_string())));
        assert_eq!(lines.next().map(|l| l.number), Some(2));
        let third = lines.next().map(|l| l.text.to_string());
        assert_eq!(third.as_deref(), Some("c"));
        assert_eq!(lines.rest(), (&b"rest"[..], 12));
        assert_eq!(lines.next().map(|l| l.number), Some(4));
        assert!(lines.next().is_none());
    }

    #[test]
    fn too_many_values_and_bad_numbers_are_refused() {
        let many = format!("COUNT{}", " 1".repeat(MAX_WORDS + 1));
        let line = Line {
            number: 1,
            text: Cow::Owned(many),
        };
        assert!(line.values().is_err());
        assert!(whole("WIDTH", "-1").is_err());
        assert!(whole("WIDTH", "18446744073709551616").is_err());
        assert_eq!(single("WIDTH", &["7"]), Ok(7));
        assert!(single("WIDTH", &[]).is_err());
    }
}
