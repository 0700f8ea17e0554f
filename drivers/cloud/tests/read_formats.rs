//! Every kind of file the reader reads gives the points that were written into it.

mod common;

use std::path::Path;

use rosie_cloud::{Format, ReadError, ReadOptions, parse_cloud, read_cloud};

/// The seed points as the reader should give them (PLY's z went through f64 and back).
fn expected() -> Vec<[f32; 3]> {
    common::points().into_iter().map(|(p, _)| p).collect()
}

fn same_points(got: &[[f32; 3]], want: &[[f32; 3]]) -> bool {
    got.len() == want.len()
        && got.iter().zip(want).all(|(a, b)| {
            a.iter()
                .zip(b)
                .all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()))
        })
}

#[test]
fn an_organised_ascii_pcd_with_a_viewpoint_and_padding() {
    let c = read_cloud(&common::tmp("a.pcd", &common::pcd_ascii())).unwrap();
    assert_eq!((c.width, c.height, c.organised()), (4, 3, true));
    assert!(same_points(&c.points, &expected()), "{:?}", c.points);
    let conf = c.confidence.as_ref().unwrap();
    assert_eq!((conf[5], conf[3]), (0.0, 0.5 + 0.04 * 3.0));
    let v = c.viewpoint.unwrap();
    assert!((v.translation.z - 1.4).abs() < 1e-12);
    assert!((v.rotation.angle() - std::f64::consts::FRAC_PI_2).abs() < 1e-6);
}

#[test]
fn binary_and_binary_compressed_pcds_read_like_the_ascii_one() {
    let ascii = parse_cloud(&common::pcd_ascii(), "a.pcd").unwrap();
    for (name, bytes) in [
        ("b.pcd", common::pcd_binary()),
        ("z.pcd", common::pcd_compressed()),
    ] {
        let c = parse_cloud(&bytes, name).unwrap();
        assert!(same_points(&c.points, &ascii.points), "{name}");
        assert_eq!(c.confidence, ascii.confidence, "{name}");
        assert_eq!(
            (c.width, c.height, c.viewpoint),
            (4, 3, ascii.viewpoint),
            "{name}"
        );
    }
}

#[test]
fn the_compressed_seed_uses_long_and_overlapping_back_references() {
    // So the format test above covers every kind of LZF instruction.
    let soa = common::fields_apart();
    let packed = common::lzf_compress(&soa);
    assert!(
        packed.len() < soa.len() * 3 / 4,
        "{} of {}",
        packed.len(),
        soa.len()
    );
    assert!(
        packed.iter().any(|&b| b >> 5 == 7),
        "no long back-reference"
    );
}

#[test]
fn an_unorganised_ascii_pcd_with_crlf_comments_and_no_count() {
    let c = parse_cloud(&common::pcd_ascii_unorganised(), "u.pcd").unwrap();
    assert_eq!(
        c.points,
        vec![[1.0, 2.0, 3.0], [-1.5, 2.5e-3, 10.0], [0.0, 0.0, 0.0]]
    );
    assert_eq!((c.width, c.height, c.organised()), (3, 1, false));
    assert_eq!((c.confidence, c.viewpoint), (None, None));
}

#[test]
fn ascii_and_binary_plys_of_both_byte_orders_read_the_same_points() {
    for (name, bytes) in [
        ("a.ply", common::ply_ascii()),
        ("le.ply", common::ply_binary(false)),
        ("be.ply", common::ply_binary(true)),
    ] {
        let c = parse_cloud(&bytes, name).unwrap();
        assert!(
            same_points(&c.points, &expected()),
            "{name}: {:?}",
            c.points
        );
        assert_eq!((c.width, c.height, c.viewpoint), (12, 1, None), "{name}");
        assert_eq!(c.confidence.as_ref().map(Vec::len), Some(12), "{name}");
    }
}

#[test]
fn the_format_comes_from_the_first_bytes_then_the_extension() {
    let here = Path::new("x.txt");
    assert_eq!(Format::detect(b"ply\n", here), Some(Format::Ply));
    assert_eq!(Format::detect(b"# .PCD v0.7", here), Some(Format::Pcd));
    assert_eq!(Format::detect(b"FIELDS x", here), Some(Format::Pcd));
    assert_eq!(
        Format::detect(b"WIDTH 1", Path::new("a.PCD")),
        Some(Format::Pcd)
    );
    assert_eq!(Format::detect(b"hello", here), None);
    assert!(matches!(
        read_cloud(&common::tmp("f.txt", b"hello")),
        Err(ReadError::UnknownFormat { .. })
    ));
    assert!(matches!(
        read_cloud(Path::new("/no/such/file.pcd")),
        Err(ReadError::Io { .. })
    ));
}

#[test]
fn a_file_at_the_limit_is_read_and_one_byte_more_is_refused() {
    let bytes = common::pcd_binary();
    let path = common::tmp("limit.pcd", &bytes);
    let at = ReadOptions {
        max_bytes: bytes.len() as u64,
    };
    assert_eq!(at.read(&path).unwrap().points.len(), 12);
    let under = ReadOptions {
        max_bytes: bytes.len() as u64 - 1,
    };
    let e = under.read(&path).unwrap_err();
    assert!(matches!(e, ReadError::TooLarge { .. }), "{e}");
    assert!(e.to_string().contains("limit.pcd"), "{e}");
    assert!(matches!(
        under.parse(&bytes, "limit.pcd", Format::Pcd),
        Err(ReadError::TooLarge { .. })
    ));
}

#[test]
fn a_176_by_144_frame_reads_in_every_pcd_kind() {
    // The SR4000's frame size: a smoke test that a real-sized organised cloud goes through.
    let (w, h) = (176, 144);
    let mut header = format!(
        "VERSION 0.7\nFIELDS x y z confidence\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n\
         WIDTH {w}\nHEIGHT {h}\nPOINTS {}\nDATA ",
        w * h
    );
    let mut ascii = header.clone() + "ascii\n";
    header.push_str("binary\n");
    let mut binary = header.into_bytes();
    for i in 0..w * h {
        let p = [(i % w) as f32 * 0.001, (i / w) as f32 * 0.001, 1.0, 0.9];
        ascii.push_str(&format!("{} {} {} {}\n", p[0], p[1], p[2], p[3]));
        for v in p {
            binary.extend_from_slice(&v.to_le_bytes());
        }
    }
    let a = parse_cloud(ascii.as_bytes(), "frame.pcd").unwrap();
    let b = parse_cloud(&binary, "frame.pcd").unwrap();
    assert_eq!(a, b);
    assert_eq!((a.width, a.height, a.points.len()), (w, h, w * h));
}
