//! PCD v0.7, PCL's point-cloud format: a text header (`FIELDS`, `SIZE`, `TYPE`, `COUNT`,
//! `WIDTH`, `HEIGHT`, `VIEWPOINT`, `POINTS`, `DATA`), then the points as `ascii`, `binary` or
//! `binary_compressed` data; organised (`HEIGHT` > 1, an image of points) or not.
//!
//! Every number of the header is checked where it is read (a whole number in range), and every
//! size made from them (WIDTH x HEIGHT, the record size) with checked arithmetic; an error names
//! the header line it comes from.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};

use crate::ascii::{self, Start};
use crate::binary;
use crate::cloud::CloudFile;
use crate::compressed;
use crate::error::{ReadError, quote};
use crate::header::{Lines, single, whole};
use crate::layout::{Field, Layout, Scalar};

/// A header value and the line it was on.
type At<T> = Option<(usize, T)>;

/// Reads the PCD file `bytes` (named `path` in errors); a compressed block may expand to at
/// most `max_bytes`.
pub(crate) fn parse(bytes: &[u8], path: &str, max_bytes: u64) -> Result<CloudFile, ReadError> {
    let herr = |line: usize, message: String| ReadError::Header {
        path: path.to_string(),
        line,
        message,
    };
    let mut names: At<Vec<String>> = None;
    let mut sizes: At<Vec<usize>> = None;
    let mut types: At<Vec<String>> = None;
    let mut counts: At<Vec<usize>> = None;
    let (mut width, mut height, mut points): (At<usize>, At<usize>, At<usize>) = (None, None, None);
    let mut viewpoint: Option<Viewpoint> = None;
    let mut data: At<String> = None;
    let mut lines = Lines::new(bytes);
    for line in lines.by_ref() {
        let n = line.number;
        let Some(key) = line.keyword() else { continue };
        if key.starts_with('#') {
            continue;
        }
        let values = line.values().map_err(|m| herr(n, m))?;
        let numbers = || {
            values
                .iter()
                .map(|v| whole(key, v))
                .collect::<Result<Vec<_>, _>>()
                .map_err(|m| herr(n, m))
        };
        let one = || single(key, &values).map_err(|m| herr(n, m));
        match key {
            "VERSION" => {}
            "FIELDS" => names = Some((n, values.iter().map(|s| s.to_string()).collect())),
            "SIZE" => sizes = Some((n, numbers()?)),
            "TYPE" => types = Some((n, values.iter().map(|s| s.to_string()).collect())),
            "COUNT" => counts = Some((n, numbers()?)),
            "WIDTH" => width = Some((n, one()?)),
            "HEIGHT" => height = Some((n, one()?)),
            "POINTS" => points = Some((n, one()?)),
            "VIEWPOINT" => viewpoint = Some(read_viewpoint(&values).map_err(|m| herr(n, m))?),
            "DATA" => {
                data = Some((n, values.first().map_or(String::new(), |s| s.to_string())));
                break;
            }
            other => {
                return Err(herr(
                    n,
                    format!("unknown header keyword `{}`", quote(other)),
                ));
            }
        }
    }
    let Some((data_line, format)) = data else {
        return Err(herr(
            lines.number(),
            "the header never reaches its `DATA` line".into(),
        ));
    };
    let layout = fields(names, sizes, types, counts, data_line).map_err(|(l, m)| herr(l, m))?;
    let (width_line, width) = width.ok_or_else(|| herr(data_line, "no WIDTH line".into()))?;
    let (height_line, height) = height.unwrap_or((width_line, 1));
    let n = width.checked_mul(height).ok_or_else(|| {
        herr(
            height_line,
            format!("WIDTH {width} x HEIGHT {height} is more points than this machine can count"),
        )
    })?;
    if let Some((line, points)) = points
        && points != n
    {
        return Err(herr(
            line,
            format!("POINTS {points} is not WIDTH x HEIGHT = {n}"),
        ));
    }
    let (rest, offset) = lines.rest();
    let values = match format.as_str() {
        "ascii" => {
            let start = Start {
                line: data_line + 1,
            };
            ascii::records(rest, start, &layout, n, path)?
        }
        "binary" => binary::records(rest, offset, &layout, n, false, path)?,
        "binary_compressed" => compressed::records(rest, offset, &layout, n, max_bytes, path)?,
        other => {
            return Err(herr(
                data_line,
                format!(
                    "unknown DATA format `{}` (ascii, binary or binary_compressed)",
                    quote(other)
                ),
            ));
        }
    };
    Ok(CloudFile {
        points: values.points,
        confidence: values.confidence,
        amplitude: values.amplitude,
        width,
        height,
        viewpoint: viewpoint.and_then(|v| v.pose),
        viewpoint_values: viewpoint.map(|v| v.values),
    })
}

/// The record layout from FIELDS, SIZE, TYPE and COUNT (all 1 when there is no COUNT line); an
/// error comes with its line.
fn fields(
    names: At<Vec<String>>,
    sizes: At<Vec<usize>>,
    types: At<Vec<String>>,
    counts: At<Vec<usize>>,
    data_line: usize,
) -> Result<Layout, (usize, String)> {
    let (names_line, names) = names.ok_or((data_line, "no FIELDS line".to_string()))?;
    let (sizes_line, sizes) = sizes.unwrap_or((data_line, Vec::new()));
    let (types_line, types) = types.unwrap_or((data_line, Vec::new()));
    let (counts_line, counts) = counts.unwrap_or_else(|| (names_line, vec![1; names.len()]));
    let mismatch = [
        (sizes_line, sizes.len()),
        (types_line, types.len()),
        (counts_line, counts.len()),
    ]
    .into_iter()
    .find(|&(_, len)| len != names.len());
    if let Some((line, _)) = mismatch {
        return Err((
            line,
            format!(
                "FIELDS ({}), SIZE ({}), TYPE ({}) and COUNT ({}) must list the same number of \
                 fields",
                names.len(),
                sizes.len(),
                types.len(),
                counts.len()
            ),
        ));
    }
    let mut fields = Vec::with_capacity(names.len());
    for (((name, size), ty), count) in names.into_iter().zip(sizes).zip(types).zip(counts) {
        let scalar = match (ty.as_str(), size) {
            ("F", 4) => Scalar::F32,
            ("F", 8) => Scalar::F64,
            ("U", 1) => Scalar::U8,
            ("U", 2) => Scalar::U16,
            ("U", 4) => Scalar::U32,
            ("I", 1) => Scalar::I8,
            ("I", 2) => Scalar::I16,
            ("I", 4) => Scalar::I32,
            (t, s) => {
                return Err((
                    types_line,
                    format!(
                        "field `{}`: unsupported TYPE {} with SIZE {s}",
                        quote(&name),
                        quote(t)
                    ),
                ));
            }
        };
        if count == 0 {
            return Err((
                counts_line,
                format!(
                    "field `{}` has COUNT 0; every field holds at least one value",
                    quote(&name)
                ),
            ));
        }
        fields.push(Field {
            name,
            scalar,
            count,
        });
    }
    Layout::new(fields).map_err(|m| (names_line, m))
}

/// A `VIEWPOINT` line: its numbers as written, and the pose unless it is the identity.
#[derive(Debug, Clone, Copy)]
struct Viewpoint {
    values: [f64; 7],
    /// `None` for the identity (the header's default, which places nothing).
    pose: Option<Isometry3<f64>>,
}

/// `VIEWPOINT tx ty tz qw qx qy qz`.
fn read_viewpoint(values: &[&str]) -> Result<Viewpoint, String> {
    let need = "VIEWPOINT needs 7 finite numbers: tx ty tz qw qx qy qz";
    let v: Vec<f64> = values
        .iter()
        .map(|s| s.parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| need.to_string())?;
    let [tx, ty, tz, qw, qx, qy, qz] = v[..] else {
        return Err(need.into());
    };
    if v.iter().any(|x| !x.is_finite()) {
        return Err(need.into());
    }
    let q = Quaternion::new(qw, qx, qy, qz);
    let norm = q.norm();
    if !norm.is_finite() || norm < 1e-9 {
        return Err(format!(
            "VIEWPOINT's quaternion ({}) has no direction: its norm is {norm:e}",
            quote(&values[3..].join(" "))
        ));
    }
    let iso = Isometry3::from_parts(
        Translation3::new(tx, ty, tz),
        UnitQuaternion::from_quaternion(q),
    );
    Ok(Viewpoint {
        values: [tx, ty, tz, qw, qx, qy, qz],
        pose: (iso != Isometry3::identity()).then_some(iso),
    })
}
