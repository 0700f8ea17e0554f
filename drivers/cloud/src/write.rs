//! Writing clouds as ASCII PLY (the valid points) or ASCII PCD (organised, NaN where there is no
//! point), readable by MeshLab, CloudCompare, PCL, Open3D, Foxglove, and by this crate's reader.
//!
//! ASCII because these files are for people and their tools to look at: a frame is a megabyte
//! or two, and text survives every tool. Values are written with Rust's shortest round-trip
//! formatting, so an f32 reads back bit for bit.

use std::fmt::Write as _;
use std::path::Path;

use nalgebra::Isometry3;

use crate::error::WriteError;

/// One per-point value column besides x, y, z.
#[derive(Debug, Clone, Copy)]
pub struct Column<'a> {
    /// The field or property name (`intensity`, `confidence`, `red`, ...).
    pub name: &'a str,
    /// One value per point.
    pub values: Values<'a>,
}

/// A column's values.
#[derive(Debug, Clone, Copy)]
pub enum Values<'a> {
    /// 32-bit floats (PCD `F 4`, PLY `float`).
    F32(&'a [f32]),
    /// Bytes (PCD `U 1`, PLY `uchar`): colours.
    U8(&'a [u8]),
    /// 32-bit signed integers (PCD `I 4`, PLY `int`): labels.
    I32(&'a [i32]),
}

impl Values<'_> {
    fn len(&self) -> usize {
        match self {
            Values::F32(v) => v.len(),
            Values::U8(v) => v.len(),
            Values::I32(v) => v.len(),
        }
    }

    fn write(&self, i: usize, out: &mut String) {
        // Indices are checked against the lengths before writing starts.
        let _ = match self {
            Values::F32(v) => write_f32(out, v.get(i).copied().unwrap_or(f32::NAN)),
            Values::U8(v) => write!(out, "{}", v.get(i).copied().unwrap_or_default()),
            Values::I32(v) => write!(out, "{}", v.get(i).copied().unwrap_or_default()),
        };
    }

    fn pcd_type(&self) -> (&'static str, &'static str) {
        match self {
            Values::F32(_) => ("4", "F"),
            Values::U8(_) => ("1", "U"),
            Values::I32(_) => ("4", "I"),
        }
    }

    fn ply_type(&self) -> &'static str {
        match self {
            Values::F32(_) => "float",
            Values::U8(_) => "uchar",
            Values::I32(_) => "int",
        }
    }
}

/// Points and their columns, to be written.
#[derive(Debug, Clone, Copy)]
pub struct PointTable<'a> {
    /// Points per row (for PCD; `points.len()` for an unorganised cloud).
    pub width: usize,
    /// Rows (for PCD; 1 for an unorganised cloud).
    pub height: usize,
    /// x, y, z; a point with a non-finite coordinate has no return.
    pub points: &'a [[f32; 3]],
    /// Other values, each with one value per point.
    pub columns: &'a [Column<'a>],
    /// A comment for the header (one line; line breaks become spaces).
    pub comment: &'a str,
}

impl PointTable<'_> {
    fn check(&self, path: &Path) -> Result<(), WriteError> {
        let n = self.points.len();
        let bad = |message: String| WriteError {
            path: path.to_path_buf(),
            source: std::io::Error::new(std::io::ErrorKind::InvalidInput, message),
        };
        let named = |c: &&Column<'_>| !c.name.is_empty() && !c.name.contains(char::is_whitespace);
        if let Some(c) = self.columns.iter().find(|c| !named(c)) {
            return Err(bad(format!(
                "column name `{}` is empty or has spaces",
                c.name
            )));
        }
        if let Some(c) = self.columns.iter().find(|c| c.values.len() != n) {
            return Err(bad(format!(
                "column `{}` has {} values for {n} points",
                c.name,
                c.values.len()
            )));
        }
        if self.width.checked_mul(self.height) != Some(n) {
            return Err(bad(format!(
                "{} x {} is not the {n} points",
                self.width, self.height
            )));
        }
        Ok(())
    }

    fn comment(&self) -> String {
        self.comment.replace(['\n', '\r'], " ")
    }

    fn row(&self, i: usize, out: &mut String) {
        for c in self.columns {
            out.push(' ');
            c.values.write(i, out);
        }
        out.push('\n');
    }
}

/// Writes `table` as an ASCII PLY of its valid points (all three coordinates finite): an
/// unorganised cloud, which is what PLY readers expect.
pub fn write_ply(path: &Path, table: &PointTable<'_>) -> Result<(), WriteError> {
    table.check(path)?;
    let valid = |p: &[f32; 3]| p.iter().all(|v| v.is_finite());
    let n = table.points.iter().filter(|p| valid(p)).count();
    let mut out = String::with_capacity(256 + n * (40 + 10 * table.columns.len()));
    let _ = write!(
        out,
        "ply\nformat ascii 1.0\ncomment {}\nelement vertex {n}\n\
         property float x\nproperty float y\nproperty float z\n",
        table.comment()
    );
    for c in table.columns {
        let _ = writeln!(out, "property {} {}", c.values.ply_type(), c.name);
    }
    out.push_str("end_header\n");
    for (i, p) in table.points.iter().enumerate() {
        if valid(p) {
            let _ = write_xyz(&mut out, p);
            table.row(i, &mut out);
        }
    }
    save(path, out)
}

/// Writes `table` as an organised ASCII PCD (`WIDTH` x `HEIGHT`, `nan nan nan` where a point
/// has no return), with `viewpoint` (the sensor's pose) as its `VIEWPOINT`.
pub fn write_pcd(
    path: &Path,
    table: &PointTable<'_>,
    viewpoint: Option<&Isometry3<f64>>,
) -> Result<(), WriteError> {
    table.check(path)?;
    let viewpoint = match viewpoint {
        Some(v) => {
            let (t, q) = (v.translation.vector, v.rotation.quaternion());
            format!("{} {} {} {} {} {} {}", t.x, t.y, t.z, q.w, q.i, q.j, q.k)
        }
        None => "0 0 0 1 0 0 0".to_string(),
    };
    let (mut fields, mut sizes, mut types, mut counts) = (
        String::from("x y z"),
        String::from("4 4 4"),
        String::from("F F F"),
        String::from("1 1 1"),
    );
    for c in table.columns {
        let (size, ty) = c.values.pcd_type();
        let _ = write!(fields, " {}", c.name);
        let _ = write!(sizes, " {size}");
        let _ = write!(types, " {ty}");
        counts.push_str(" 1");
    }
    let n = table.points.len();
    let mut out = String::with_capacity(512 + n * (40 + 10 * table.columns.len()));
    let _ = write!(
        out,
        "# .PCD v0.7 - {}\nVERSION 0.7\nFIELDS {fields}\nSIZE {sizes}\nTYPE {types}\n\
         COUNT {counts}\nWIDTH {}\nHEIGHT {}\nVIEWPOINT {viewpoint}\nPOINTS {n}\nDATA ascii\n",
        table.comment(),
        table.width,
        table.height,
    );
    for (i, p) in table.points.iter().enumerate() {
        if p.iter().all(|v| v.is_finite()) {
            let _ = write_xyz(&mut out, p);
        } else {
            out.push_str("nan nan nan");
        }
        table.row(i, &mut out);
    }
    save(path, out)
}

fn write_xyz(out: &mut String, p: &[f32; 3]) -> std::fmt::Result {
    write!(out, "{} {} {}", p[0], p[1], p[2])
}

/// `nan` as PCL writes and reads it (Rust writes `NaN`).
fn write_f32(out: &mut String, v: f32) -> std::fmt::Result {
    if v.is_nan() {
        out.push_str("nan");
        Ok(())
    } else {
        write!(out, "{v}")
    }
}

fn save(path: &Path, text: String) -> Result<(), WriteError> {
    std::fs::write(path, text).map_err(|source| WriteError {
        path: path.to_path_buf(),
        source,
    })
}
