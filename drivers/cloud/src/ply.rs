//! PLY (the Stanford polygon format, as MeshLab, CloudCompare and Open3D write point clouds):
//! a text header of elements and their properties, then the data as `ascii`,
//! `binary_little_endian` or `binary_big_endian`.
//!
//! Only the `vertex` element is read, and it must come first (it does in point clouds; what
//! follows, faces say, is left alone). Vertex properties are scalars (a list property on a
//! vertex is refused); the cloud is unorganised (height 1).

use crate::ascii::{self, Start};
use crate::binary;
use crate::cloud::CloudFile;
use crate::error::{ReadError, quote};
use crate::header::{Lines, MAX_WORDS, whole};
use crate::layout::{Field, Layout, Scalar};

/// Reads the PLY file `bytes` (named `path` in errors).
pub(crate) fn parse(bytes: &[u8], path: &str) -> Result<CloudFile, ReadError> {
    let herr = |line: usize, message: String| ReadError::Header {
        path: path.to_string(),
        line,
        message,
    };
    let mut format: Option<(usize, String)> = None;
    let mut vertices: Option<(usize, usize)> = None;
    let mut in_vertex = false;
    let mut fields = Vec::new();
    let mut end = None;
    let mut lines = Lines::new(bytes);
    for line in lines.by_ref() {
        let n = line.number;
        let Some(key) = line.keyword() else { continue };
        match key {
            "comment" | "obj_info" => continue,
            "end_header" => {
                end = Some(n);
                break;
            }
            _ => {}
        }
        let words = line.values().map_err(|m| herr(n, m))?;
        match (key, words.as_slice()) {
            ("ply", []) => {}
            ("format", [f, _version]) => format = Some((n, f.to_string())),
            ("element", [name, count]) => {
                let count = whole("element", count).map_err(|m| herr(n, m))?;
                in_vertex = *name == "vertex";
                if in_vertex {
                    if vertices.is_some() {
                        return Err(herr(n, "a second `element vertex`".into()));
                    }
                    vertices = Some((n, count));
                } else if vertices.is_none() {
                    return Err(herr(
                        n,
                        format!(
                            "element `{}` comes before `vertex`; only vertex data is read",
                            quote(name)
                        ),
                    ));
                }
            }
            ("property", ["list", ..]) if in_vertex => {
                return Err(herr(
                    n,
                    "list properties on vertices are not supported".into(),
                ));
            }
            ("property", [ty, name]) if in_vertex => {
                let scalar = scalar(ty)
                    .ok_or_else(|| herr(n, format!("unknown property type `{}`", quote(ty))))?;
                if fields.len() == MAX_WORDS {
                    return Err(herr(n, format!("more than {MAX_WORDS} vertex properties")));
                }
                fields.push(Field {
                    name: name.to_string(),
                    scalar,
                    count: 1,
                });
            }
            // Properties of the elements after the vertices: not read.
            ("property", _) if !in_vertex => {}
            _ => {
                return Err(herr(
                    n,
                    format!("cannot read header line `{}`", quote(&line.text)),
                ));
            }
        }
    }
    let Some(end) = end else {
        return Err(herr(
            lines.number(),
            "the header never reaches its `end_header` line".into(),
        ));
    };
    let (vertex_line, n) = vertices.ok_or_else(|| herr(end, "no `element vertex` line".into()))?;
    let layout = Layout::new(fields).map_err(|m| herr(vertex_line, m))?;
    let (rest, offset) = lines.rest();
    let values = match format.as_ref().map(|(l, f)| (*l, f.as_str())) {
        Some((_, "ascii")) => {
            let start = Start { line: end + 1 };
            ascii::records(rest, start, &layout, n, path)?
        }
        Some((_, "binary_little_endian")) => {
            binary::records(rest, offset, &layout, n, false, path)?
        }
        Some((_, "binary_big_endian")) => binary::records(rest, offset, &layout, n, true, path)?,
        Some((line, other)) => {
            return Err(herr(
                line,
                format!(
                    "unknown format `{}` (ascii, binary_little_endian or binary_big_endian)",
                    quote(other)
                ),
            ));
        }
        None => return Err(herr(end, "no `format` line".into())),
    };
    Ok(CloudFile {
        points: values.points,
        confidence: values.confidence,
        amplitude: values.amplitude,
        width: n,
        height: 1,
        viewpoint: None,
        viewpoint_values: None,
    })
}

fn scalar(ty: &str) -> Option<Scalar> {
    Some(match ty {
        "char" | "int8" => Scalar::I8,
        "uchar" | "uint8" => Scalar::U8,
        "short" | "int16" => Scalar::I16,
        "ushort" | "uint16" => Scalar::U16,
        "int" | "int32" => Scalar::I32,
        "uint" | "uint32" => Scalar::U32,
        "float" | "float32" => Scalar::F32,
        "double" | "float64" => Scalar::F64,
        _ => return None,
    })
}
