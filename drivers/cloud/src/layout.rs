//! A record's layout as a header declares it: fields with a scalar type and a count, and where
//! x, y, z, confidence and amplitude sit in it.
//!
//! Every size is computed here once, with checked arithmetic, when the layout is built: a record
//! of a thousand fields of `COUNT 18446744073709551615` is an error, not a wrapped-around small
//! number. A field must hold at least one value (`COUNT 0` would put x past the end of its own
//! record) and x, y and z must be there, so a record is never shorter than 3 bytes and a point
//! count is bounded by the data's length.

/// The scalar types of PCD (`TYPE`/`SIZE`) and PLY (`property`) fields.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    pub fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    /// The value at the start of `b` (NaN if `b` is too short, which a checked layout rules
    /// out).
    #[inline]
    pub fn read(self, b: &[u8], big_endian: bool) -> f32 {
        macro_rules! num {
            ($t:ty, $n:literal) => {
                match b.first_chunk::<$n>() {
                    Some(a) if big_endian => <$t>::from_be_bytes(*a) as f32,
                    Some(a) => <$t>::from_le_bytes(*a) as f32,
                    None => f32::NAN,
                }
            };
        }
        match self {
            Scalar::I8 => b.first().map_or(f32::NAN, |&v| v as i8 as f32),
            Scalar::U8 => b.first().map_or(f32::NAN, |&v| v as f32),
            Scalar::I16 => num!(i16, 2),
            Scalar::U16 => num!(u16, 2),
            Scalar::I32 => num!(i32, 4),
            Scalar::U32 => num!(u32, 4),
            Scalar::F32 => num!(f32, 4),
            Scalar::F64 => num!(f64, 8),
        }
    }
}

/// One field of a record.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Field {
    pub name: String,
    pub scalar: Scalar,
    /// Values of the field in one record (PCD `COUNT`; 1 for PLY).
    pub count: usize,
}

/// Where one value a cloud keeps sits in a record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Column {
    /// The field it is the first value of.
    pub field: usize,
    /// Its index among the record's values (ASCII data).
    pub value_index: usize,
    /// Its byte offset in a record (binary data).
    pub byte_offset: usize,
    pub scalar: Scalar,
}

/// x, y, z, and confidence and amplitude if there are.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Columns {
    pub xyz: [Column; 3],
    pub confidence: Option<Column>,
    /// The field `amplitude` (the SR4000's name), else `intensity` (PCL's, and what
    /// `rosie sim frame` writes).
    pub amplitude: Option<Column>,
}

/// A checked record layout.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Layout {
    pub fields: Vec<Field>,
    /// Bytes of one record (binary data); at least 3.
    pub record_bytes: usize,
    /// Values in one record (ASCII data); at least 3.
    pub values: usize,
    pub columns: Columns,
}

impl Layout {
    /// Checks `fields` and finds the columns; the error says what is wrong.
    pub fn new(fields: Vec<Field>) -> Result<Self, String> {
        let overflow = || "the fields' sizes add up to more than this machine can address";
        let (mut record_bytes, mut values) = (0usize, 0usize);
        let mut at = Vec::with_capacity(fields.len());
        for f in &fields {
            if f.count == 0 {
                return Err(format!(
                    "field `{}` has COUNT 0; every field holds at least one value",
                    crate::error::quote(&f.name)
                ));
            }
            at.push((values, record_bytes));
            let bytes = f.count.checked_mul(f.scalar.size()).ok_or_else(overflow)?;
            record_bytes = record_bytes.checked_add(bytes).ok_or_else(overflow)?;
            values = values.checked_add(f.count).ok_or_else(overflow)?;
        }
        let column = |name: &str| {
            fields.iter().position(|f| f.name == name).map(|i| Column {
                field: i,
                value_index: at[i].0,
                byte_offset: at[i].1,
                scalar: fields[i].scalar,
            })
        };
        let (Some(x), Some(y), Some(z)) = (column("x"), column("y"), column("z")) else {
            return Err("the points need fields x, y and z".into());
        };
        let columns = Columns {
            xyz: [x, y, z],
            confidence: column("confidence"),
            amplitude: column("amplitude").or_else(|| column("intensity")),
        };
        Ok(Self {
            fields,
            record_bytes,
            values,
            columns,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(name: &str, scalar: Scalar, count: usize) -> Field {
        Field {
            name: name.into(),
            scalar,
            count,
        }
    }

    #[test]
    fn offsets_sizes_and_columns() {
        let l = Layout::new(vec![
            field("x", Scalar::F32, 1),
            field("_", Scalar::U8, 4),
            field("y", Scalar::F64, 1),
            field("z", Scalar::I16, 1),
            field("confidence", Scalar::F32, 1),
        ])
        .unwrap();
        assert_eq!((l.record_bytes, l.values), (4 + 4 + 8 + 2 + 4, 8));
        assert_eq!(
            (l.columns.xyz[1].byte_offset, l.columns.xyz[1].value_index),
            (8, 5)
        );
        assert_eq!(l.columns.confidence.map(|c| c.byte_offset), Some(18));
        assert_eq!(l.columns.amplitude, None);
    }

    #[test]
    fn amplitude_is_the_amplitude_field_else_intensity() {
        let xyz = || {
            vec![
                field("x", Scalar::F32, 1),
                field("y", Scalar::F32, 1),
                field("z", Scalar::F32, 1),
            ]
        };
        let mut f = xyz();
        f.push(field("intensity", Scalar::U16, 1));
        let l = Layout::new(f.clone()).unwrap();
        assert_eq!(l.columns.amplitude.map(|c| c.value_index), Some(3));
        f.push(field("amplitude", Scalar::F32, 1));
        let l = Layout::new(f).unwrap();
        assert_eq!(l.columns.amplitude.map(|c| c.value_index), Some(4));
    }

    #[test]
    fn count_zero_overflow_and_missing_axes_are_refused() {
        let xyz = |count_z| {
            vec![
                field("x", Scalar::F32, 1),
                field("y", Scalar::F32, 1),
                field("z", Scalar::F32, count_z),
            ]
        };
        assert!(Layout::new(xyz(0)).unwrap_err().contains("COUNT 0"));
        assert!(Layout::new(xyz(usize::MAX / 2)).is_err());
        assert!(Layout::new(xyz(1)[..2].to_vec()).is_err());
    }

    #[test]
    fn scalars_read_both_byte_orders_and_short_input_is_nan() {
        assert_eq!(Scalar::I16.read(&[0xff, 0xfe], false), -257.0);
        assert_eq!(Scalar::I16.read(&[0xff, 0xfe], true), -2.0);
        assert_eq!(Scalar::F64.read(&2.5f64.to_be_bytes(), true), 2.5);
        assert!(Scalar::F32.read(&[0, 0], false).is_nan());
    }
}
