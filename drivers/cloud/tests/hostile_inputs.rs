//! The inputs that broke the reader this crate replaced (panics, aborts asking for terabytes,
//! hundreds of megabytes for a few of newlines), and the errors they give now: each says the
//! file, where (line or byte) and what.

mod common;

use rosie_cloud::{CloudFile, Place, ReadError, ReadOptions, parse_cloud};

fn pcd(rest: &str) -> Vec<u8> {
    format!("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n{rest}").into_bytes()
}

fn err(bytes: &[u8], name: &str) -> ReadError {
    match parse_cloud(bytes, name) {
        Ok(c) => panic!("{name} was read: {} points", c.points.len()),
        Err(e) => e,
    }
}

fn header_line(e: &ReadError) -> usize {
    match e {
        ReadError::Header { line, .. } => *line,
        other => panic!("not a header error: {other}"),
    }
}

fn data_place(e: &ReadError) -> Place {
    match e {
        ReadError::Data { at, .. } => *at,
        other => panic!("not a data error: {other}"),
    }
}

#[test]
fn width_times_height_past_2_to_the_64_is_an_error_not_a_panic() {
    let e = err(
        &pcd("WIDTH 4294967296\nHEIGHT 4294967296\nDATA binary\n"),
        "wh.pcd",
    );
    assert_eq!(header_line(&e), 6, "{e}");
    assert!(e.to_string().contains("more points than"), "{e}");
}

#[test]
fn points_times_the_record_size_past_2_to_the_64_is_an_error_not_a_panic() {
    let b = pcd("WIDTH 1537228672809129302\nDATA binary\n");
    let e = err(&b, "rb.pcd");
    assert_eq!(data_place(&e), Place::Byte(b.len()), "{e}");
    assert!(
        e.to_string().contains("than this machine can address"),
        "{e}"
    );
    let e = err(
        &pcd("WIDTH 1\nPOINTS 18446744073709551616\nDATA binary\n"),
        "p.pcd",
    );
    assert_eq!(header_line(&e), 6, "{e}");
    let e = err(&pcd("WIDTH -1\nDATA binary\n"), "neg.pcd");
    assert!(e.to_string().contains("got `-1`"), "{e}");
}

#[test]
fn a_field_with_count_0_is_refused_at_its_line() {
    let mut b = pcd("COUNT 1 1 0\nWIDTH 1\nDATA binary\n");
    b.extend([0u8; 8]);
    let e = err(&b, "c0.pcd");
    assert_eq!(header_line(&e), 5, "{e}");
    assert!(e.to_string().contains("`z` has COUNT 0"), "{e}");
    // All zero: the record would be 0 bytes, and 10^12 empty records no bytes at all.
    let e = err(
        &pcd("COUNT 0 0 0\nWIDTH 1000000000000\nDATA binary\n"),
        "c00.pcd",
    );
    assert_eq!(header_line(&e), 5, "{e}");
}

#[test]
fn an_ascii_header_asking_for_32_gb_or_32_tb_is_refused_before_allocating() {
    for (points, name) in [("1000000000", "32gb.pcd"), ("1000000000000", "32tb.pcd")] {
        let e = err(&pcd(&format!("WIDTH {points}\nDATA ascii\n1 2 3\n")), name);
        assert_eq!(data_place(&e), Place::Line(7), "{e}");
        assert!(
            e.to_string()
                .contains(&format!("after 1 of {points} points")),
            "{e}"
        );
    }
    let ply = "ply\nformat ascii 1.0\nelement vertex 1000000000000\nproperty float x\n\
               property float y\nproperty float z\nend_header\n";
    let e = err(ply.as_bytes(), "32tb.ply");
    assert!(
        e.to_string()
            .starts_with("32tb.ply: line 7: the file ends after 0 of"),
        "{e}"
    );
}

#[test]
fn binary_and_ply_element_counts_are_held_against_the_bytes_there() {
    let ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 4294967296\n\
                property double x\nproperty double y\nproperty double z\nend_header\n\0\0\0";
    let e = err(ply, "big.ply");
    assert!(e.to_string().contains("need 103079215104"), "{e}");
    let mut short = pcd("WIDTH 2\nHEIGHT 1\nDATA binary\n");
    short.extend([0u8; 4]);
    let e = err(&short, "e.pcd");
    assert!(e.to_string().contains("need 24"), "{e}");
}

#[test]
fn a_compressed_block_smaller_than_points_times_the_record_is_refused() {
    // The 200-byte file that makes pcd-rs 0.13 panic: 2 points of 12 bytes, a block of 4.
    let mut b = pcd("WIDTH 2\nDATA binary_compressed\n");
    let offset = b.len();
    b.extend(5u32.to_le_bytes());
    b.extend(4u32.to_le_bytes());
    b.extend([3, 1, 2, 3, 4]);
    b.resize(200, b' ');
    let e = err(&b, "small.pcd");
    assert_eq!(data_place(&e), Place::Byte(offset + 4), "{e}");
    assert!(
        e.to_string()
            .contains("expands to 4 bytes, 2 points of 12 bytes need 24"),
        "{e}"
    );
}

#[test]
fn a_compressed_block_announcing_4_gb_in_a_tiny_file_allocates_nothing() {
    // 357913941 points x 12 bytes = 4294967292, just under u32::MAX: the old reader reserved
    // 4 GB for this 99-byte file before looking at the block.
    let mut b = pcd("WIDTH 357913941\nDATA binary_compressed\n");
    b.extend(5u32.to_le_bytes());
    b.extend(4294967292u32.to_le_bytes());
    b.extend([3, 1, 2, 3, 4]);
    let e = err(&b, "4gb.pcd");
    assert!(e.to_string().contains("more than the limit"), "{e}");
    let unlimited = ReadOptions {
        max_bytes: u64::MAX,
    };
    let e = unlimited
        .parse(&b, "4gb.pcd", rosie_cloud::Format::Pcd)
        .unwrap_err();
    assert!(
        e.to_string()
            .contains("a 5-byte LZF block cannot expand to 4294967292 bytes"),
        "{e}"
    );
}

#[test]
fn a_compressed_block_cut_short_says_where() {
    let whole = common::pcd_compressed();
    let cut = &whole[..whole.len() - 5];
    let e = err(cut, "zc.pcd");
    assert!(e.to_string().starts_with("zc.pcd: byte "), "{e}");
    assert!(e.to_string().contains("compressed block is"), "{e}");
    // The sizes themselves cut off.
    let header_end = whole
        .windows(23)
        .position(|w| w == b"DATA binary_compressed\n")
        .unwrap()
        + 23;
    let e = err(&whole[..header_end + 6], "zs.pcd");
    assert_eq!(data_place(&e), Place::Byte(header_end + 6), "{e}");
}

#[test]
fn an_lzf_back_reference_before_the_start_of_the_output_is_refused() {
    let mut b = pcd("WIDTH 1\nDATA binary_compressed\n");
    let header = b.len();
    b.extend(4u32.to_le_bytes());
    b.extend(12u32.to_le_bytes());
    b.extend([0, 1, 1 << 5, 9]);
    let e = err(&b, "ref.pcd");
    match &e {
        ReadError::Compressed { offset, source, .. } => {
            assert_eq!(*offset, header + 8 + 2, "{e}");
            assert!(matches!(
                source,
                rosie_cloud::lzf::LzfError::BadReference { .. }
            ));
        }
        other => panic!("{other}"),
    }
    assert!(
        e.to_string().contains("reaches 10 bytes back, but only 1"),
        "{e}"
    );
}

#[test]
fn truncated_ascii_data_says_the_line_and_the_point() {
    let short = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
                 property float z\nend_header\n1 2 3\n4 5\n6 7 8\n";
    let e = err(short.as_bytes(), "c.ply");
    assert_eq!(data_place(&e), Place::Line(9), "{e}");
    assert!(
        e.to_string()
            .contains("point 1: expected 3 numbers, found 2"),
        "{e}"
    );
    let ended = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
                 property float z\nend_header\n1 2 3\n\n\n\n";
    let e = err(ended.as_bytes(), "d.ply");
    assert!(e.to_string().contains("after 1 of 3 points"), "{e}");
    let word = pcd("WIDTH 1\nDATA ascii\n1 2 three\n");
    let e = err(&word, "w.pcd");
    assert_eq!(data_place(&e), Place::Line(7), "{e}");
    assert!(e.to_string().contains("`three` is not a number"), "{e}");
}

#[test]
fn header_mistakes_name_their_line() {
    let bad = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n";
    let e = err(bad.as_bytes(), "d.pcd");
    assert_eq!(header_line(&e), 3, "{e}");
    assert!(e.to_string().contains("SIZE (2)"), "{e}");
    let e = err(&pcd("WIDTH 1\nHEIGHT 1\nPOINTS 2\nDATA ascii\n"), "p.pcd");
    assert_eq!(header_line(&e), 7, "{e}");
    let e = err(&pcd("WIDTH 1\nDATA lzma\n"), "f.pcd");
    assert!(e.to_string().contains("unknown DATA format `lzma`"), "{e}");
    let e = err(&pcd("WIDTH 1\nCOLOUR red\nDATA ascii\n"), "k.pcd");
    assert_eq!(header_line(&e), 6, "{e}");
    let e = err(
        b"FIELDS a b c\nSIZE 4 4 4\nTYPE F F F\nWIDTH 0\nDATA ascii\n",
        "n.pcd",
    );
    assert!(e.to_string().contains("need fields x, y and z"), "{e}");
    let e = err(
        b"ply\nformat ascii 1.0\nelement vertex 1\nproperty list uchar int x\nend_header\n",
        "l.ply",
    );
    assert_eq!(header_line(&e), 4, "{e}");
}

#[test]
fn a_header_without_its_end_costs_no_memory_per_line() {
    // 20 MB of newlines: the old reader kept every line (650 MB); this one keeps none.
    let newlines = vec![b'\n'; 20_000_000];
    let e = err(&newlines, "nl.pcd");
    assert_eq!(header_line(&e), 20_000_000, "{e}");
    assert!(
        e.to_string().contains("never reaches its `DATA` line"),
        "{e}"
    );
    let mut ply = b"ply\n".to_vec();
    ply.extend(&newlines[..1000]);
    let e = err(&ply, "nl.ply");
    assert!(
        e.to_string()
            .contains("never reaches its `end_header` line"),
        "{e}"
    );
}

#[test]
fn a_header_line_of_a_million_values_is_refused() {
    let many = format!("VERSION 0.7\nFIELDS{}\n", " x".repeat(1_000_000));
    let e = err(many.as_bytes(), "many.pcd");
    assert_eq!(header_line(&e), 2, "{e}");
    assert!(e.to_string().contains("more than 1024 values"), "{e}");
    let mut ply = String::from("ply\nformat ascii 1.0\nelement vertex 0\n");
    for i in 0..1100 {
        ply.push_str(&format!("property float p{i}\n"));
    }
    let e = err(ply.as_bytes(), "many.ply");
    assert!(
        e.to_string().contains("more than 1024 vertex properties"),
        "{e}"
    );
}

#[test]
fn a_huge_word_is_quoted_short() {
    let long = "9".repeat(100_000);
    let e = err(&pcd(&format!("WIDTH {long}\nDATA ascii\n")), "w.pcd");
    assert!(e.to_string().len() < 300, "{}", e.to_string().len());
    let e = err(
        &pcd(&format!("WIDTH 1\nDATA ascii\n1 2 {long}x\n")),
        "v.pcd",
    );
    assert!(e.to_string().len() < 300, "{}", e.to_string().len());
}

#[test]
fn a_viewpoint_without_a_rotation_is_refused() {
    for (vp, name) in [
        ("0 0 0 1e300 1e300 0 0", "inf.pcd"),
        ("0 0 0 0 0 0 0", "zero.pcd"),
        ("0 0 nan 1 0 0 0", "nan.pcd"),
        ("0 0 0 1 0 0", "six.pcd"),
    ] {
        let e = err(
            &pcd(&format!("WIDTH 1\nVIEWPOINT {vp}\nDATA ascii\n1 2 3\n")),
            name,
        );
        assert_eq!(header_line(&e), 6, "{e}");
    }
    let c: CloudFile = parse_cloud(
        &pcd("WIDTH 1\nVIEWPOINT 1 2 3 2 0 0 0\nDATA ascii\n1 2 3\n"),
        "ok.pcd",
    )
    .unwrap();
    let v = c.viewpoint.unwrap();
    assert_eq!(v.rotation.angle(), 0.0);
    assert_eq!(v.translation.vector.x, 1.0);
}

#[test]
fn control_characters_from_the_file_are_escaped_in_messages() {
    // A terminal escape sequence as a header keyword must not clear the user's screen.
    let e = err(
        b"VERSION 0.7\n\x1b[2J\x1b[31mBOO 1\nDATA ascii\n",
        "esc.pcd",
    );
    assert_eq!(
        e.to_string(),
        "esc.pcd:2: unknown header keyword `\\u{1b}[2J\\u{1b}[31mBOO`"
    );
}
