//! Point-cloud files for `rosie perceive`: PCD (v0.7, organised or not, `ascii`, `binary` and
//! `binary_compressed` data) and PLY (`ascii`, `binary_little_endian`, `binary_big_endian`), read into points in the
//! sensor frame with the sensor pose when the file has one (PCD `VIEWPOINT`); and a coloured PLY
//! writer for the clusters. Every error says where (line, or byte offset) and what was expected.
//!
//! Only the fields perception needs are kept: x, y, z, and confidence when there is one.

use std::path::Path;

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};

/// A cloud read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct CloudFile {
    pub points: Vec<[f32; 3]>,
    pub confidence: Option<Vec<f32>>,
    pub width: usize,
    /// 1 for an unorganised cloud.
    pub height: usize,
    /// The sensor pose from the file (PCD `VIEWPOINT`), if it is not the identity.
    pub viewpoint: Option<Isometry3<f64>>,
}

/// A file that could not be read.
#[derive(Debug, thiserror::Error)]
pub enum CloudIoError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: unknown point-cloud format (expected a .pcd or .ply file)")]
    UnknownFormat { path: String },
    #[error("{path}:{line}: {message}")]
    Header {
        path: String,
        line: usize,
        message: String,
    },
    #[error("{path}: point {point} ({place}): {message}")]
    Data {
        path: String,
        point: usize,
        place: String,
        message: String,
    },
}

#[derive(Clone, Copy, PartialEq)]
enum Scalar {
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
    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn read(self, b: &[u8], big: bool) -> f64 {
        macro_rules! num {
            ($t:ty, $n:expr) => {{
                let mut a = [0u8; $n];
                a.copy_from_slice(&b[..$n]);
                if big {
                    <$t>::from_be_bytes(a) as f64
                } else {
                    <$t>::from_le_bytes(a) as f64
                }
            }};
        }
        match self {
            Scalar::I8 => b[0] as i8 as f64,
            Scalar::U8 => b[0] as f64,
            Scalar::I16 => num!(i16, 2),
            Scalar::U16 => num!(u16, 2),
            Scalar::I32 => num!(i32, 4),
            Scalar::U32 => num!(u32, 4),
            Scalar::F32 => num!(f32, 4),
            Scalar::F64 => num!(f64, 8),
        }
    }
}

/// One field of a record: name, type, count.
struct Field {
    name: String,
    scalar: Scalar,
    count: usize,
}

/// Where x, y, z and confidence sit in a record (as scalar indices and byte offsets).
struct Layout {
    fields: Vec<Field>,
}

impl Layout {
    fn index(&self, name: &str) -> Column {
        let (mut scalar_i, mut byte) = (0, 0);
        for f in &self.fields {
            if f.name == name {
                return Some((scalar_i, byte, f.scalar));
            }
            scalar_i += f.count;
            byte += f.count * f.scalar.size();
        }
        None
    }
    fn record_bytes(&self) -> usize {
        self.fields.iter().map(|f| f.count * f.scalar.size()).sum()
    }
    fn scalars(&self) -> usize {
        self.fields.iter().map(|f| f.count).sum()
    }
}

/// Read a `.pcd` or `.ply` file.
pub fn read_cloud(path: &Path) -> Result<CloudFile, CloudIoError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| CloudIoError::Io {
        path: name.clone(),
        source,
    })?;
    if bytes.starts_with(b"ply") {
        parse_ply(&bytes, &name)
    } else if bytes.starts_with(b"# .PCD")
        || bytes.starts_with(b"VERSION")
        || bytes.starts_with(b"FIELDS")
    {
        parse_pcd(&bytes, &name)
    } else {
        match path.extension().and_then(|e| e.to_str()) {
            Some("pcd") => parse_pcd(&bytes, &name),
            Some("ply") => parse_ply(&bytes, &name),
            _ => Err(CloudIoError::UnknownFormat { path: name }),
        }
    }
}

/// Header lines with their line numbers.
type HeaderLines = Vec<(usize, String)>;

/// Where a field's values sit: scalar index in a record, byte offset, type.
type Column = Option<(usize, usize, Scalar)>;

/// Split the header lines off `bytes`, up to and including the line starting with `last`.
fn header_lines<'a>(
    bytes: &'a [u8],
    last: &str,
    path: &str,
) -> Result<(HeaderLines, &'a [u8]), CloudIoError> {
    let mut lines = Vec::new();
    let mut pos = 0;
    let mut line_no = 0;
    while pos < bytes.len() {
        let end = bytes[pos..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |e| pos + e);
        line_no += 1;
        let text = String::from_utf8_lossy(&bytes[pos..end]).trim().to_string();
        pos = (end + 1).min(bytes.len());
        let done = text.split_whitespace().next() == Some(last);
        lines.push((line_no, text));
        if done {
            return Ok((lines, &bytes[pos..]));
        }
    }
    Err(CloudIoError::Header {
        path: path.to_string(),
        line: line_no,
        message: format!("the header never reaches its `{last}` line"),
    })
}

fn parse_pcd(bytes: &[u8], path: &str) -> Result<CloudFile, CloudIoError> {
    let (lines, data) = header_lines(bytes, "DATA", path)?;
    let herr = |line: usize, message: String| CloudIoError::Header {
        path: path.to_string(),
        line,
        message,
    };
    let (mut names, mut sizes, mut types, mut counts) = (vec![], vec![], vec![], vec![]);
    let (mut width, mut height, mut points) = (None, 1usize, None);
    let mut viewpoint = None;
    let mut format = String::new();
    let mut last_line = 0;
    for (n, l) in &lines {
        last_line = *n;
        let mut it = l.split_whitespace();
        let Some(key) = it.next() else { continue };
        let rest: Vec<&str> = it.collect();
        let num = |s: &str| {
            s.parse::<usize>()
                .map_err(|_| herr(*n, format!("`{key}` needs a whole number, got `{s}`")))
        };
        match key {
            k if k.starts_with('#') => {}
            "VERSION" => {}
            "FIELDS" => names = rest.iter().map(|s| s.to_string()).collect(),
            "SIZE" => sizes = rest.iter().map(|s| num(s)).collect::<Result<_, _>>()?,
            "TYPE" => types = rest.iter().map(|s| s.to_string()).collect(),
            "COUNT" => counts = rest.iter().map(|s| num(s)).collect::<Result<_, _>>()?,
            "WIDTH" => width = Some(num(rest.first().unwrap_or(&""))?),
            "HEIGHT" => height = num(rest.first().unwrap_or(&""))?,
            "POINTS" => points = Some(num(rest.first().unwrap_or(&""))?),
            "VIEWPOINT" => {
                let v: Vec<f64> = rest
                    .iter()
                    .map(|s| s.parse::<f64>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| {
                        herr(*n, "VIEWPOINT needs 7 numbers: tx ty tz qw qx qy qz".into())
                    })?;
                if v.len() != 7 || v.iter().any(|x| !x.is_finite()) {
                    return Err(herr(
                        *n,
                        "VIEWPOINT needs 7 finite numbers: tx ty tz qw qx qy qz".into(),
                    ));
                }
                let q = Quaternion::new(v[3], v[4], v[5], v[6]);
                if q.norm() < 1e-9 {
                    return Err(herr(*n, "VIEWPOINT's quaternion is zero".into()));
                }
                let iso = Isometry3::from_parts(
                    Translation3::new(v[0], v[1], v[2]),
                    UnitQuaternion::from_quaternion(q),
                );
                if iso != Isometry3::identity() {
                    viewpoint = Some(iso);
                }
            }
            "DATA" => format = rest.first().unwrap_or(&"").to_string(),
            other => return Err(herr(*n, format!("unknown header keyword `{other}`"))),
        }
    }
    if names.is_empty() {
        return Err(herr(last_line, "no FIELDS line".into()));
    }
    if counts.is_empty() {
        counts = vec![1; names.len()];
    }
    if sizes.len() != names.len() || types.len() != names.len() || counts.len() != names.len() {
        return Err(herr(
            last_line,
            format!(
                "FIELDS ({}), SIZE ({}), TYPE ({}) and COUNT ({}) must list the same number of fields",
                names.len(),
                sizes.len(),
                types.len(),
                counts.len()
            ),
        ));
    }
    let mut fields = Vec::new();
    for i in 0..names.len() {
        let scalar = match (types[i].as_str(), sizes[i]) {
            ("F", 4) => Scalar::F32,
            ("F", 8) => Scalar::F64,
            ("U", 1) => Scalar::U8,
            ("U", 2) => Scalar::U16,
            ("U", 4) => Scalar::U32,
            ("I", 1) => Scalar::I8,
            ("I", 2) => Scalar::I16,
            ("I", 4) => Scalar::I32,
            (t, s) => {
                return Err(herr(
                    last_line,
                    format!("field `{}`: unsupported TYPE {t} with SIZE {s}", names[i]),
                ));
            }
        };
        fields.push(Field {
            name: names[i].clone(),
            scalar,
            count: counts[i],
        });
    }
    let layout = Layout { fields };
    let width = width.ok_or_else(|| herr(last_line, "no WIDTH line".into()))?;
    let n = points.unwrap_or(width * height);
    if n != width * height {
        return Err(herr(
            last_line,
            format!("POINTS {n} is not WIDTH x HEIGHT = {}", width * height),
        ));
    }
    let records = match format.as_str() {
        "ascii" => ascii_records(data, &layout, n, path, lines.len())?,
        "binary" => binary_records(data, &layout, n, false, path)?,
        "binary_compressed" => {
            let rows = uncompress_pcd(data, &layout, n, path)?;
            binary_records(&rows, &layout, n, false, path)?
        }
        other => {
            return Err(herr(
                last_line,
                format!("unknown DATA format `{other}` (ascii, binary or binary_compressed)"),
            ));
        }
    };
    finish(records, &layout, width, height, viewpoint, path)
}

fn parse_ply(bytes: &[u8], path: &str) -> Result<CloudFile, CloudIoError> {
    let (lines, data) = header_lines(bytes, "end_header", path)?;
    let herr = |line: usize, message: String| CloudIoError::Header {
        path: path.to_string(),
        line,
        message,
    };
    let mut format = String::new();
    let mut vertices = None;
    let mut in_vertex = false;
    let mut fields = Vec::new();
    let mut last_line = 0;
    for (n, l) in &lines {
        last_line = *n;
        let w: Vec<&str> = l.split_whitespace().collect();
        match w.as_slice() {
            ["ply"] | ["end_header"] | [] => {}
            ["comment", ..] | ["obj_info", ..] => {}
            ["format", f, _] => format = f.to_string(),
            ["element", name, count] => {
                let c = count
                    .parse::<usize>()
                    .map_err(|_| herr(*n, format!("element count `{count}` is not a number")))?;
                in_vertex = *name == "vertex";
                if in_vertex {
                    vertices = Some(c);
                } else if vertices.is_none() {
                    return Err(herr(
                        *n,
                        format!("element `{name}` comes before `vertex`; only vertex data is read"),
                    ));
                }
            }
            ["property", "list", ..] if in_vertex => {
                return Err(herr(
                    *n,
                    "list properties on vertices are not supported".into(),
                ));
            }
            ["property", t, name] if in_vertex => {
                let scalar = match *t {
                    "char" | "int8" => Scalar::I8,
                    "uchar" | "uint8" => Scalar::U8,
                    "short" | "int16" => Scalar::I16,
                    "ushort" | "uint16" => Scalar::U16,
                    "int" | "int32" => Scalar::I32,
                    "uint" | "uint32" => Scalar::U32,
                    "float" | "float32" => Scalar::F32,
                    "double" | "float64" => Scalar::F64,
                    other => return Err(herr(*n, format!("unknown property type `{other}`"))),
                };
                fields.push(Field {
                    name: name.to_string(),
                    scalar,
                    count: 1,
                });
            }
            ["property", ..] => {}
            _ => return Err(herr(*n, format!("cannot read header line `{l}`"))),
        }
    }
    let n = vertices.ok_or_else(|| herr(last_line, "no `element vertex` line".into()))?;
    let layout = Layout { fields };
    let records = match format.as_str() {
        "ascii" => ascii_records(data, &layout, n, path, lines.len())?,
        "binary_little_endian" => binary_records(data, &layout, n, false, path)?,
        "binary_big_endian" => binary_records(data, &layout, n, true, path)?,
        other => return Err(herr(last_line, format!("unknown format `{other}`"))),
    };
    finish(records, &layout, n, 1, None, path)
}

/// The x, y, z (and confidence) of every record.
type Records = Vec<[f64; 4]>;

fn columns(layout: &Layout, path: &str) -> Result<[Column; 4], CloudIoError> {
    let x = layout.index("x");
    let y = layout.index("y");
    let z = layout.index("z");
    if x.is_none() || y.is_none() || z.is_none() {
        return Err(CloudIoError::Header {
            path: path.to_string(),
            line: 0,
            message: "the points need fields x, y and z".into(),
        });
    }
    Ok([x, y, z, layout.index("confidence")])
}

fn ascii_records(
    data: &[u8],
    layout: &Layout,
    n: usize,
    path: &str,
    header_lines: usize,
) -> Result<Records, CloudIoError> {
    let cols = columns(layout, path)?;
    let text = String::from_utf8_lossy(data);
    let mut out = Vec::with_capacity(n);
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    for k in 0..n {
        let derr = |place: String, message: String| CloudIoError::Data {
            path: path.to_string(),
            point: k,
            place,
            message,
        };
        let Some((i, line)) = lines.next() else {
            return Err(derr(
                format!("after line {}", header_lines + 1),
                format!("the file ends after {k} of {n} points"),
            ));
        };
        let vals: Vec<&str> = line.split_whitespace().collect();
        if vals.len() != layout.scalars() {
            return Err(derr(
                format!("line {}", header_lines + i + 1),
                format!(
                    "expected {} numbers, found {}",
                    layout.scalars(),
                    vals.len()
                ),
            ));
        }
        let mut rec = [f64::NAN; 4];
        for (c, col) in cols.iter().enumerate() {
            if let Some((si, _, _)) = col {
                rec[c] = vals[*si].parse::<f64>().map_err(|_| {
                    derr(
                        format!("line {}", header_lines + i + 1),
                        format!("`{}` is not a number", vals[*si]),
                    )
                })?;
            }
        }
        out.push(rec);
    }
    Ok(out)
}

/// `DATA binary_compressed`: two little-endian u32 (compressed and expanded sizes), then LZF
/// data that expands to the fields one after another (all x, then all y, ...), turned back here
/// into one record per point.
fn uncompress_pcd(
    data: &[u8],
    layout: &Layout,
    n: usize,
    path: &str,
) -> Result<Vec<u8>, CloudIoError> {
    let derr = |place: String, message: String| CloudIoError::Data {
        path: path.to_string(),
        point: 0,
        place,
        message,
    };
    let word = |i: usize| -> Result<usize, CloudIoError> {
        data.get(i..i + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
            .ok_or_else(|| {
                derr(
                    format!("byte {i} of the data"),
                    "the compressed block's sizes are missing".into(),
                )
            })
    };
    let (packed, expanded) = (word(0)?, word(4)?);
    let rb = layout.record_bytes();
    if expanded != n * rb {
        return Err(derr(
            "byte 4 of the data".into(),
            format!(
                "the block expands to {expanded} bytes, {n} points of {rb} bytes need {}",
                n * rb
            ),
        ));
    }
    let block = data.get(8..8 + packed).ok_or_else(|| {
        derr(
            "byte 8 of the data".into(),
            format!(
                "the compressed block is {packed} bytes, the file holds {}",
                data.len().saturating_sub(8)
            ),
        )
    })?;
    let soa = super::lzf::decompress(block, expanded)
        .map_err(|e| derr("the compressed block".into(), e.to_string()))?;
    if soa.len() != expanded {
        return Err(derr(
            "the compressed block".into(),
            format!(
                "expands to {} bytes, the header announced {expanded}",
                soa.len()
            ),
        ));
    }
    let mut rows = vec![0u8; expanded];
    let (mut field_start, mut in_record) = (0, 0);
    for f in &layout.fields {
        let w = f.count * f.scalar.size();
        for k in 0..n {
            let src = field_start + k * w;
            let dst = k * rb + in_record;
            rows[dst..dst + w].copy_from_slice(&soa[src..src + w]);
        }
        field_start += w * n;
        in_record += w;
    }
    Ok(rows)
}

fn binary_records(
    data: &[u8],
    layout: &Layout,
    n: usize,
    big: bool,
    path: &str,
) -> Result<Records, CloudIoError> {
    let cols = columns(layout, path)?;
    let rb = layout.record_bytes();
    if data.len() < n * rb {
        return Err(CloudIoError::Data {
            path: path.to_string(),
            point: data.len() / rb.max(1),
            place: format!("byte {} of the data", data.len()),
            message: format!(
                "the data holds {} bytes, {n} points of {rb} bytes need {}",
                data.len(),
                n * rb
            ),
        });
    }
    Ok((0..n)
        .map(|k| {
            let rec = &data[k * rb..(k + 1) * rb];
            let mut r = [f64::NAN; 4];
            for (c, col) in cols.iter().enumerate() {
                if let Some((_, off, s)) = col {
                    r[c] = s.read(&rec[*off..], big);
                }
            }
            r
        })
        .collect())
}

fn finish(
    records: Records,
    layout: &Layout,
    width: usize,
    height: usize,
    viewpoint: Option<Isometry3<f64>>,
    path: &str,
) -> Result<CloudFile, CloudIoError> {
    let _ = path;
    let points = records
        .iter()
        .map(|r| [r[0] as f32, r[1] as f32, r[2] as f32])
        .collect();
    let confidence = layout
        .index("confidence")
        .map(|_| records.iter().map(|r| r[3] as f32).collect());
    Ok(CloudFile {
        points,
        confidence,
        width,
        height,
        viewpoint,
    })
}

/// Write `points` (any frame) as an ASCII PLY coloured by `labels` (object index; table grey;
/// everything else dark), leaving out points without coordinates.
pub fn write_labelled_ply(
    path: &Path,
    points: &[[f32; 3]],
    labels: &[u32],
) -> Result<(), CloudIoError> {
    use super::pipeline::{LABEL_INVALID, LABEL_TABLE};
    const PALETTE: [[u8; 3]; 8] = [
        [230, 25, 75],
        [60, 180, 75],
        [255, 225, 25],
        [0, 130, 200],
        [245, 130, 48],
        [145, 30, 180],
        [70, 240, 240],
        [240, 50, 230],
    ];
    let keep: Vec<usize> = (0..points.len())
        .filter(|&i| {
            points[i].iter().all(|v| v.is_finite()) && labels.get(i) != Some(&LABEL_INVALID)
        })
        .collect();
    let mut out = format!(
        "ply\nformat ascii 1.0\ncomment rosie perceive: clusters coloured, table grey\nelement vertex {}\n\
         property float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n\
         property int label\nend_header\n",
        keep.len()
    );
    for i in keep {
        let l = labels.get(i).copied().unwrap_or(LABEL_INVALID);
        let c = match l {
            LABEL_TABLE => [150, 150, 150],
            k if (k as usize) < 1 << 24 => PALETTE[k as usize % PALETTE.len()],
            _ => [60, 60, 60],
        };
        let label = if (l as usize) < 1 << 24 { l as i64 } else { -1 };
        let p = points[i];
        out.push_str(&format!(
            "{} {} {} {} {} {} {label}\n",
            p[0], p[1], p[2], c[0], c[1], c[2]
        ));
    }
    std::fs::write(path, out).map_err(|source| CloudIoError::Io {
        path: path.display().to_string(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str, bytes: &[u8]) -> std::path::PathBuf {
        let p = std::env::temp_dir().join(format!("rosie-cloud-io-{}-{name}", std::process::id()));
        std::fs::write(&p, bytes).unwrap();
        p
    }

    #[test]
    fn an_organised_ascii_pcd_with_a_viewpoint() {
        let text = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z confidence\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n\
                    WIDTH 2\nHEIGHT 2\nVIEWPOINT 0.1 0 1.4 1 0 0 0\nPOINTS 4\nDATA ascii\n\
                    0 0 1 0.9\n0.1 0 1 0.8\nnan nan nan 0\n0.1 0.1 1 0.7\n";
        let c = read_cloud(&tmp("a.pcd", text.as_bytes())).unwrap();
        assert_eq!((c.width, c.height, c.points.len()), (2, 2, 4));
        assert!(c.points[2][0].is_nan());
        assert_eq!(c.confidence.as_ref().unwrap()[3], 0.7);
        assert!((c.viewpoint.unwrap().translation.z - 1.4).abs() < 1e-12);
    }

    #[test]
    fn a_binary_pcd_and_a_binary_ply_read_the_same_points() {
        let pts = [[0.5f32, -0.25, 1.0], [1.5, 2.0, -3.0]];
        let mut pcd = b"VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary\n".to_vec();
        let mut ply = b"ply\nformat binary_big_endian 1.0\nelement vertex 2\nproperty double x\nproperty double y\nproperty double z\nend_header\n".to_vec();
        for p in &pts {
            for v in p {
                pcd.extend_from_slice(&v.to_le_bytes());
                ply.extend_from_slice(&(*v as f64).to_be_bytes());
            }
            pcd.extend_from_slice(&7u32.to_le_bytes());
        }
        assert_eq!(read_cloud(&tmp("b.pcd", &pcd)).unwrap().points, pts);
        let c = read_cloud(&tmp("b.ply", &ply)).unwrap();
        assert_eq!((c.points.clone(), c.height), (pts.to_vec(), 1));
    }

    #[test]
    fn a_binary_compressed_pcd_reads_like_the_binary_one() {
        let pts = [[0.5f32, -0.25, 1.0], [1.5, 2.0, -3.0], [0.5, -0.25, 1.0]];
        // Fields one after another: all x, all y, all z (4 bytes each).
        let mut soa = Vec::new();
        for axis in 0..3 {
            for p in &pts {
                soa.extend_from_slice(&p[axis].to_le_bytes());
            }
        }
        // LZF: each field's first 8 bytes as literals, its last 4 bytes a back-reference to its
        // first point (8 bytes back), as a compressor would find.
        let mut packed = Vec::new();
        for field in soa.chunks(12) {
            packed.push(7);
            packed.extend_from_slice(&field[..8]);
            packed.extend_from_slice(&[2 << 5, 7]);
        }
        let mut pcd = b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA binary_compressed\n".to_vec();
        pcd.extend_from_slice(&(packed.len() as u32).to_le_bytes());
        pcd.extend_from_slice(&(soa.len() as u32).to_le_bytes());
        pcd.extend_from_slice(&packed);
        assert_eq!(read_cloud(&tmp("z.pcd", &pcd)).unwrap().points, pts);
        let cut = &pcd[..pcd.len() - 5];
        let e = read_cloud(&tmp("zc.pcd", cut)).unwrap_err().to_string();
        assert!(
            e.contains("zc.pcd") && e.contains("compressed block"),
            "{e}"
        );
    }

    #[test]
    fn broken_files_say_where_and_what() {
        let short = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n4 5\n";
        let e = read_cloud(&tmp("c.ply", short.as_bytes()))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("point 1") && e.contains("line 9") && e.contains("expected 3 numbers"),
            "{e}"
        );
        let bad = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n";
        let e = read_cloud(&tmp("d.pcd", bad.as_bytes()))
            .unwrap_err()
            .to_string();
        assert!(e.contains("SIZE (2)"), "{e}");
        let trunc = b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nDATA binary\n\0\0\0\0";
        let e = read_cloud(&tmp("e.pcd", trunc)).unwrap_err().to_string();
        assert!(e.contains("need 24"), "{e}");
        assert!(matches!(
            read_cloud(&tmp("f.txt", b"hello")),
            Err(CloudIoError::UnknownFormat { .. })
        ));
        assert!(matches!(
            read_cloud(Path::new("/no/such/file.pcd")),
            Err(CloudIoError::Io { .. })
        ));
    }
}
