//! The amplitude column (`amplitude`, else `intensity`) in every data format, and what a
//! `VIEWPOINT` line said: absent, the identity (PCD's default), or a pose.

mod common;

use rosie_cloud::parse_cloud;

/// `bytes` with the seeds' padding field (two u8, 7 and 9, per point) renamed `name`: its first
/// value is then the amplitude.
fn renamed(bytes: &[u8], name: &str) -> Vec<u8> {
    let text = String::from_utf8_lossy(bytes);
    let at = text.find("FIELDS x y z _ confidence").unwrap();
    let mut out = bytes[..at].to_vec();
    out.extend_from_slice(format!("FIELDS x y z {name} confidence").as_bytes());
    out.extend_from_slice(&bytes[at + "FIELDS x y z _ confidence".len()..]);
    out
}

#[test]
fn an_intensity_or_amplitude_field_is_read_in_ascii_binary_and_compressed_pcds() {
    for name in ["intensity", "amplitude"] {
        for (file, bytes) in [
            ("a.pcd", common::pcd_ascii()),
            ("b.pcd", common::pcd_binary()),
            ("z.pcd", common::pcd_compressed()),
        ] {
            let c = parse_cloud(&renamed(&bytes, name), file).unwrap();
            assert_eq!(c.amplitude, Some(vec![7.0; 12]), "{name} in {file}");
            // The confidence after it is still where it was.
            assert_eq!(c.confidence.as_ref().map(|v| v[3]), Some(0.5 + 0.04 * 3.0));
        }
    }
    let plain = parse_cloud(&common::pcd_binary(), "b.pcd").unwrap();
    assert_eq!(plain.amplitude, None);
}

#[test]
fn an_amplitude_without_confidence_lands_in_its_own_column() {
    let pcd = "FIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nWIDTH 2\nDATA ascii\n\
               0 0 1 250\n0.1 0 1 125.5\n";
    let c = parse_cloud(pcd.as_bytes(), "i.pcd").unwrap();
    assert_eq!(
        (c.amplitude, c.confidence),
        (Some(vec![250.0, 125.5]), None)
    );
    let ply = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n\
               property float z\nproperty ushort intensity\nend_header\n0 0 1 3\n1 0 1 4\n";
    let c = parse_cloud(ply.as_bytes(), "i.ply").unwrap();
    assert_eq!(c.amplitude, Some(vec![3.0, 4.0]));
}

#[test]
fn the_viewpoint_line_is_reported_as_written_identity_included() {
    let with = |line: &str| {
        let pcd =
            format!("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\n{line}DATA ascii\n0 0 1\n");
        parse_cloud(pcd.as_bytes(), "v.pcd").unwrap()
    };
    let none = with("");
    assert_eq!((none.viewpoint, none.viewpoint_values), (None, None));
    assert!(!none.viewpoint_is_identity());
    let identity = with("VIEWPOINT 0 0 0 1 0 0 0\n");
    assert_eq!(identity.viewpoint, None);
    assert_eq!(
        identity.viewpoint_values,
        Some([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
    );
    assert!(identity.viewpoint_is_identity());
    let posed = with("VIEWPOINT 0.1 0 1.2 1 0 0 0\n");
    assert!(posed.viewpoint.is_some() && !posed.viewpoint_is_identity());
    assert_eq!(
        posed.viewpoint_values,
        Some([0.1, 0.0, 1.2, 1.0, 0.0, 0.0, 0.0])
    );
    let ply = parse_cloud(&common::ply_ascii(), "a.ply").unwrap();
    assert_eq!(ply.viewpoint_values, None);
}
