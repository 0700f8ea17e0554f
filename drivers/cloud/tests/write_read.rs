//! What the writers write, the reader reads back: points bit for bit, NaN where there is no
//! return, the columns, the viewpoint.

mod common;

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use rosie_cloud::{
    Column, PointLabel, PointTable, Values, read_cloud, write_labelled_ply, write_pcd, write_ply,
};

fn frame() -> (Vec<[f32; 3]>, Vec<f32>, Vec<f32>) {
    let pts: Vec<_> = common::points().into_iter().map(|(p, _)| p).collect();
    let amplitude = (0..12)
        .map(|i| if i == 5 { 0.0 } else { 1000.0 + i as f32 })
        .collect();
    let confidence = common::points().into_iter().map(|(_, c)| c).collect();
    (pts, amplitude, confidence)
}

#[test]
fn an_organised_pcd_reads_back_bit_for_bit_with_its_viewpoint() {
    let (points, amplitude, confidence) = frame();
    let columns = [
        Column {
            name: "intensity",
            values: Values::F32(&amplitude),
        },
        Column {
            name: "confidence",
            values: Values::F32(&confidence),
        },
    ];
    let table = PointTable {
        width: 4,
        height: 3,
        points: &points,
        columns: &columns,
        comment: "a test\nframe",
    };
    let pose = Isometry3::from_parts(
        Translation3::new(0.1, -0.2, 1.4),
        UnitQuaternion::from_euler_angles(0.1, 0.9, -0.3),
    );
    let path = common::tmp("w.pcd", b"");
    write_pcd(&path, &table, Some(&pose)).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.starts_with(
            "# .PCD v0.7 - a test frame\nVERSION 0.7\nFIELDS x y z intensity confidence\n"
        ),
        "{text}"
    );
    assert!(text.contains("\nnan nan nan 0 0\n"), "{text}");
    let c = read_cloud(&path).unwrap();
    assert_eq!((c.width, c.height), (4, 3));
    for (a, b) in c.points.iter().zip(&points) {
        assert!(
            a.iter()
                .zip(b)
                .all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()))
        );
    }
    assert_eq!(c.confidence.as_deref(), Some(&confidence[..]));
    assert_eq!(c.amplitude.as_deref(), Some(&amplitude[..]));
    let v = c.viewpoint.unwrap();
    assert!((v.translation.vector - pose.translation.vector).norm() < 1e-12);
    assert!(v.rotation.angle_to(&pose.rotation) < 1e-9);
}

#[test]
fn a_ply_holds_the_valid_points_only() {
    let (points, amplitude, confidence) = frame();
    let columns = [
        Column {
            name: "intensity",
            values: Values::F32(&amplitude),
        },
        Column {
            name: "confidence",
            values: Values::F32(&confidence),
        },
    ];
    let table = PointTable {
        width: 4,
        height: 3,
        points: &points,
        columns: &columns,
        comment: "x",
    };
    let path = common::tmp("w.ply", b"");
    write_ply(&path, &table).unwrap();
    let c = read_cloud(&path).unwrap();
    let valid: Vec<_> = points
        .iter()
        .filter(|p| p[0].is_finite())
        .copied()
        .collect();
    assert_eq!((c.points, c.width, c.height), (valid, 11, 1));
    assert_eq!(c.confidence.unwrap().len(), 11);
}

#[test]
fn a_labelled_ply_colours_objects_and_the_table_and_leaves_out_omitted_points() {
    let points = [
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 1.0],
        [2.0, 0.0, 1.0],
        [f32::NAN; 3],
        [3.0, 0.0, 1.0],
        [4.0, 0.0, 1.0],
    ];
    let labels = [
        PointLabel::Object(0),
        PointLabel::Object(9),
        PointLabel::Support,
        PointLabel::Object(1),
        PointLabel::Omit,
    ];
    let path = common::tmp("labels.ply", b"");
    write_labelled_ply(&path, &points, &labels, "clusters").unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let body: Vec<&str> = text.split("end_header\n").nth(1).unwrap().lines().collect();
    assert_eq!(
        body,
        [
            "0 0 1 230 25 75 0",
            "1 0 1 60 180 75 9",
            "2 0 1 150 150 150 -1",
            "4 0 1 60 60 60 -1"
        ],
        "{text}"
    );
    assert_eq!(read_cloud(&path).unwrap().points.len(), 4);
}

#[test]
fn columns_that_do_not_match_the_points_are_an_error_not_a_short_file() {
    let (points, amplitude, _) = frame();
    let short = &amplitude[..5];
    let columns = [Column {
        name: "intensity",
        values: Values::F32(short),
    }];
    let table = PointTable {
        width: 4,
        height: 3,
        points: &points,
        columns: &columns,
        comment: "",
    };
    let path = common::tmp("bad.pcd", b"");
    let e = write_pcd(&path, &table, None).unwrap_err();
    assert_eq!(e.source.kind(), std::io::ErrorKind::InvalidInput);
    assert!(
        e.to_string()
            .contains("`intensity` has 5 values for 12 points"),
        "{e}"
    );
    let table = PointTable {
        width: 5,
        height: 3,
        columns: &[],
        ..table
    };
    assert!(write_ply(&path, &table).is_err());
    let spaced = [Column {
        name: "a b",
        values: Values::F32(&amplitude),
    }];
    let table = PointTable {
        width: 4,
        columns: &spaced,
        ..table
    };
    assert!(write_ply(&path, &table).is_err());
    let e = write_ply(
        std::path::Path::new("/no/such/dir/x.ply"),
        &PointTable {
            columns: &[],
            ..table
        },
    )
    .unwrap_err();
    assert_eq!(e.source.kind(), std::io::ErrorKind::NotFound);
}
