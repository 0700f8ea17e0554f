//! The YAML 1.2 core schema: what a plain scalar means.
//!
//! `null`, `~` and nothing are null; `true`/`false` (in three spellings) are booleans; decimal,
//! `0o` octal and `0x` hexadecimal integers; decimal floats, `.inf`, `-.inf` and `.nan`;
//! everything else is text. YAML 1.1's `yes`/`no`/`on`/`off` are text in YAML 1.2, which bites
//! users who learnt YAML elsewhere, so [`is_yaml11_bool`] lets a boolean port say so.

/// What a plain scalar means under the core schema.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Resolved<'t> {
    /// `~`, `null`, or nothing.
    Null,
    /// `true` or `false`.
    Bool(bool),
    /// An integer (decimal, `0o`, `0x`) that fits 128 bits.
    Int(i128),
    /// A float, `.inf` and `.nan` included (and integers too long for 128 bits).
    Float(f64),
    /// Anything else.
    Str(&'t str),
}

pub(crate) fn is_null(text: &str) -> bool {
    matches!(text, "" | "~" | "null" | "Null" | "NULL")
}

/// Resolves a plain scalar by the core schema.
pub fn resolve(text: &str) -> Resolved<'_> {
    if is_null(text) {
        return Resolved::Null;
    }
    match text {
        "true" | "True" | "TRUE" => return Resolved::Bool(true),
        "false" | "False" | "FALSE" => return Resolved::Bool(false),
        ".inf" | ".Inf" | ".INF" | "+.inf" | "+.Inf" | "+.INF" => {
            return Resolved::Float(f64::INFINITY);
        }
        "-.inf" | "-.Inf" | "-.INF" => return Resolved::Float(f64::NEG_INFINITY),
        ".nan" | ".NaN" | ".NAN" => return Resolved::Float(f64::NAN),
        _ => {}
    }
    let bytes = text.as_bytes();
    if let Some(digits) = text.strip_prefix("0o")
        && !digits.is_empty()
        && digits.bytes().all(|b| (b'0'..=b'7').contains(&b))
    {
        return radix(digits, 8, text);
    }
    if let Some(digits) = text.strip_prefix("0x")
        && !digits.is_empty()
        && digits.bytes().all(|b| b.is_ascii_hexdigit())
    {
        return radix(digits, 16, text);
    }
    let unsigned = text.strip_prefix(['-', '+']).unwrap_or(text);
    if !unsigned.is_empty() && unsigned.bytes().all(|b| b.is_ascii_digit()) {
        return match text.parse::<i128>() {
            Ok(i) => Resolved::Int(i),
            Err(_) => text
                .parse::<f64>()
                .map_or(Resolved::Str(text), Resolved::Float),
        };
    }
    if is_float(bytes) {
        return text
            .parse::<f64>()
            .map_or(Resolved::Str(text), Resolved::Float);
    }
    Resolved::Str(text)
}

fn radix<'t>(digits: &str, radix: u32, text: &'t str) -> Resolved<'t> {
    i128::from_str_radix(digits, radix).map_or(Resolved::Str(text), Resolved::Int)
}

/// `[-+]? ( \. [0-9]+ | [0-9]+ ( \. [0-9]* )? ) ( [eE] [-+]? [0-9]+ )?`
fn is_float(b: &[u8]) -> bool {
    let mut i = usize::from(matches!(b.first(), Some(b'-' | b'+')));
    let digits = |i: &mut usize| {
        let start = *i;
        while b.get(*i).is_some_and(u8::is_ascii_digit) {
            *i += 1;
        }
        *i - start
    };
    let whole = digits(&mut i);
    let mut fraction = 0;
    if b.get(i) == Some(&b'.') {
        i += 1;
        fraction = digits(&mut i);
    } else if whole == 0 {
        return false;
    }
    if whole == 0 && fraction == 0 {
        return false;
    }
    if matches!(b.get(i), Some(b'e' | b'E')) {
        i += 1;
        if matches!(b.get(i), Some(b'-' | b'+')) {
            i += 1;
        }
        if digits(&mut i) == 0 {
            return false;
        }
    }
    i == b.len()
}

/// Is this one of YAML 1.1's booleans that YAML 1.2 reads as text (`yes`, `No`, `on`, `OFF`,
/// `y`, `n`)?
pub fn is_yaml11_bool(text: &str) -> bool {
    matches!(
        text,
        "y" | "Y"
            | "yes"
            | "Yes"
            | "YES"
            | "n"
            | "N"
            | "no"
            | "No"
            | "NO"
            | "on"
            | "On"
            | "ON"
            | "off"
            | "Off"
            | "OFF"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn core_schema_scalars() {
        assert_eq!(resolve(""), Resolved::Null);
        assert_eq!(resolve("~"), Resolved::Null);
        assert_eq!(resolve("True"), Resolved::Bool(true));
        assert_eq!(resolve("yes"), Resolved::Str("yes"));
        assert_eq!(resolve("0o17"), Resolved::Int(15));
        assert_eq!(resolve("0x1F"), Resolved::Int(31));
        assert_eq!(resolve("-42"), Resolved::Int(-42));
        assert_eq!(resolve("+7"), Resolved::Int(7));
        assert_eq!(resolve("017"), Resolved::Int(17));
        assert_eq!(resolve("1.5"), Resolved::Float(1.5));
        assert_eq!(resolve("1."), Resolved::Float(1.0));
        assert_eq!(resolve(".5"), Resolved::Float(0.5));
        assert_eq!(resolve("1e3"), Resolved::Float(1000.0));
        assert_eq!(resolve("-1.5E-2"), Resolved::Float(-0.015));
        assert_eq!(resolve(".inf"), Resolved::Float(f64::INFINITY));
        assert_eq!(resolve("-.Inf"), Resolved::Float(f64::NEG_INFINITY));
        assert!(matches!(resolve(".nan"), Resolved::Float(f) if f.is_nan()));
        for text in [
            "inf", "nan", "infinity", "1e", "e3", ".", "-", "+.", "1.2.3", "0x", "0o8",
        ] {
            assert_eq!(resolve(text), Resolved::Str(text), "{text}");
        }
        assert!(matches!(
            resolve("123456789012345678901234567890123456789012"),
            Resolved::Float(_)
        ));
    }

    #[test]
    fn yaml11_booleans_are_named() {
        assert!(is_yaml11_bool("yes") && is_yaml11_bool("OFF") && is_yaml11_bool("n"));
        assert!(!is_yaml11_bool("true") && !is_yaml11_bool("maybe"));
    }
}
