//! Valid files of every kind the reader reads, made here byte by byte, for the format tests and
//! as the seeds the mutation test starts from; and an LZF compressor to make
//! `binary_compressed` blocks with real back-references.

#![allow(dead_code)]

use std::path::PathBuf;

/// A file under the system's temp directory, unique to this test process.
pub fn tmp(name: &str, bytes: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rosie-cloud-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// The points of the seeds: a 4 x 3 organised patch with one pixel without return, and a
/// confidence per point.
pub fn points() -> Vec<([f32; 3], f32)> {
    (0..12)
        .map(|i| {
            let (u, v) = ((i % 4) as f32, (i / 4) as f32);
            if i == 5 {
                ([f32::NAN; 3], 0.0)
            } else {
                (
                    [0.01 * u - 0.02, 0.01 * v - 0.015, 1.0 + 0.001 * (u + v)],
                    0.5 + 0.04 * u,
                )
            }
        })
        .collect()
}

const PCD_FIELDS: &str =
    "FIELDS x y z _ confidence\nSIZE 4 4 4 1 4\nTYPE F F F U F\nCOUNT 1 1 1 2 1\n";

fn pcd_header(data: &str) -> String {
    format!(
        "# .PCD v0.7 - rosie-cloud test\nVERSION 0.7\n{PCD_FIELDS}WIDTH 4\nHEIGHT 3\n\
         VIEWPOINT 0.1 -0.2 1.4 0.7071068 0 0.7071068 0\nPOINTS 12\nDATA {data}\n"
    )
}

pub fn pcd_ascii() -> Vec<u8> {
    let mut s = pcd_header("ascii");
    for (p, c) in points() {
        if p[0].is_nan() {
            s.push_str("nan nan nan 7 9 0\n");
        } else {
            s.push_str(&format!("{} {} {} 7 9 {c}\n", p[0], p[1], p[2]));
        }
    }
    s.into_bytes()
}

/// One record: x y z, two padding bytes, confidence.
fn record(p: [f32; 3], c: f32) -> Vec<u8> {
    let mut r = Vec::new();
    for v in p {
        r.extend_from_slice(&v.to_le_bytes());
    }
    r.extend_from_slice(&[7, 9]);
    r.extend_from_slice(&c.to_le_bytes());
    r
}

pub fn pcd_binary() -> Vec<u8> {
    let mut b = pcd_header("binary").into_bytes();
    for (p, c) in points() {
        b.extend(record(p, c));
    }
    b
}

/// The fields one after another, as `binary_compressed` expands to.
pub fn fields_apart() -> Vec<u8> {
    let recs: Vec<Vec<u8>> = points().into_iter().map(|(p, c)| record(p, c)).collect();
    let mut soa = Vec::new();
    for (start, width) in [(0, 4), (4, 4), (8, 4), (12, 2), (14, 4)] {
        for r in &recs {
            soa.extend_from_slice(&r[start..start + width]);
        }
    }
    soa
}

pub fn pcd_compressed() -> Vec<u8> {
    let soa = fields_apart();
    let packed = lzf_compress(&soa);
    let mut b = pcd_header("binary_compressed").into_bytes();
    b.extend_from_slice(&(packed.len() as u32).to_le_bytes());
    b.extend_from_slice(&(soa.len() as u32).to_le_bytes());
    b.extend(packed);
    b
}

/// An unorganised ASCII PCD without COUNT, VIEWPOINT or confidence, with a comment in the
/// header and CRLF line ends.
pub fn pcd_ascii_unorganised() -> Vec<u8> {
    let mut s = String::from(
        "# a comment\r\nVERSION .7\r\nFIELDS x y z rgb\r\nSIZE 4 4 4 4\r\nTYPE F F F U\r\nWIDTH 3\r\nHEIGHT 1\r\nPOINTS 3\r\nDATA ascii\r\n",
    );
    s.push_str("1 2 3 4278190080\r\n\r\n-1.5 2.5e-3 1e1 0\r\n0 0 0 1\r\n");
    s.into_bytes()
}

fn ply_header(format: &str) -> String {
    format!(
        "ply\nformat {format} 1.0\ncomment rosie-cloud test\nelement vertex 12\n\
         property float x\nproperty float y\nproperty double z\nproperty uchar red\n\
         property float confidence\nelement face 1\nproperty list uchar int vertex_indices\n\
         end_header\n"
    )
}

pub fn ply_ascii() -> Vec<u8> {
    let mut s = ply_header("ascii");
    for (p, c) in points() {
        if !p[0].is_nan() {
            s.push_str(&format!("{} {} {} 200 {c}\n", p[0], p[1], p[2] as f64));
        } else {
            s.push_str("nan nan nan 0 0\n");
        }
    }
    s.push_str("3 0 1 2\n");
    s.into_bytes()
}

pub fn ply_binary(big_endian: bool) -> Vec<u8> {
    let format = if big_endian {
        "binary_big_endian"
    } else {
        "binary_little_endian"
    };
    let mut b = ply_header(format).into_bytes();
    let f32b = |v: f32| {
        if big_endian {
            v.to_be_bytes()
        } else {
            v.to_le_bytes()
        }
    };
    for (p, c) in points() {
        b.extend(f32b(p[0]));
        b.extend(f32b(p[1]));
        let z = p[2] as f64;
        b.extend(if big_endian {
            z.to_be_bytes()
        } else {
            z.to_le_bytes()
        });
        b.push(200);
        b.extend(f32b(c));
    }
    // The face: a count byte and three ints.
    b.push(3);
    b.extend([0u8; 12]);
    b
}

/// Every seed with its name (the extension tells the format apart when the bytes do not).
pub fn seeds() -> Vec<(&'static str, Vec<u8>)> {
    vec![
        ("ascii.pcd", pcd_ascii()),
        ("unorganised.pcd", pcd_ascii_unorganised()),
        ("binary.pcd", pcd_binary()),
        ("compressed.pcd", pcd_compressed()),
        ("ascii.ply", ply_ascii()),
        ("le.ply", ply_binary(false)),
        ("be.ply", ply_binary(true)),
    ]
}

/// A plain LZF compressor (greedy, longest match within the 8 KiB window), enough to make
/// blocks with literal runs, short and long back-references and overlapping runs.
pub fn lzf_compress(input: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut literals: Vec<u8> = Vec::new();
    let flush = |out: &mut Vec<u8>, lit: &mut Vec<u8>| {
        for chunk in lit.chunks(32) {
            out.push((chunk.len() - 1) as u8);
            out.extend_from_slice(chunk);
        }
        lit.clear();
    };
    let mut i = 0;
    while i < input.len() {
        let (mut best_len, mut best_dist) = (0, 0);
        for dist in 1..=i.min(8192) {
            let start = i - dist;
            let mut len = 0;
            while len < 264 && i + len < input.len() && input[start + len] == input[i + len] {
                len += 1;
            }
            if len > best_len {
                (best_len, best_dist) = (len, dist);
            }
        }
        if best_len >= 3 {
            flush(&mut out, &mut literals);
            let (len, off) = (best_len - 2, best_dist - 1);
            if len < 7 {
                out.push(((len << 5) | (off >> 8)) as u8);
            } else {
                out.push(((7 << 5) | (off >> 8)) as u8);
                out.push((len - 7) as u8);
            }
            out.push((off & 0xff) as u8);
            i += best_len;
        } else {
            literals.push(input[i]);
            i += 1;
        }
    }
    flush(&mut out, &mut literals);
    out
}
