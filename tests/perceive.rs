//! `rosie perceive` as a user meets it on a frame `rosie sim frame` saved: the `warnings` array
//! and the warnings on stderr (exit 0), each object's fit quality, the message for a file whose
//! VIEWPOINT places nothing, and `--picture`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn rosie(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rosie"))
        // Mission logs into the temporary directory, not the checkout.
        .env(
            "ROSIE_LOG_DIR",
            std::env::temp_dir().join("rosie-test-logs"),
        )
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("RUST_LOG")
        .args(args)
        .output()
        .expect("rosie runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// A directory of this test's own, and the can of peas saved there as `peas.pcd` (organised,
/// with the believed camera pose as VIEWPOINT, amplitude as `intensity`) and `peas.ply`.
fn frame(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rosie-perceive-{test}-{}", std::process::id()));
    for format in ["pcd", "ply"] {
        let out = rosie(&[
            "sim",
            "frame",
            "--object",
            "can_of_peas",
            "--format",
            format,
            "--out",
            dir.to_str().unwrap(),
            "--name",
            "peas",
        ]);
        assert!(out.status.success(), "{}", text(&out.stderr));
    }
    dir
}

fn perceive(file: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["perceive", file.to_str().unwrap()];
    args.extend_from_slice(extra);
    rosie(&args)
}

fn json(out: &Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {}", text(&out.stdout)))
}

#[test]
fn warnings_are_in_the_json_and_on_stderr_and_the_exit_stays_zero() {
    let dir = frame("warnings");
    let cloud = dir.join("peas.pcd");
    // The right settings: an empty array, and each object with its quality.
    let out = perceive(&cloud, &[]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let result = json(&out);
    assert_eq!(result["warnings"], serde_json::json!([]), "{result}");
    assert!(
        !text(&out.stderr).contains("warning:"),
        "{}",
        text(&out.stderr)
    );
    let object = &result["objects"][0];
    let quality = &object["quality"];
    assert_eq!(quality["points"], object["count"], "{object}");
    let visible = quality["visible_fraction"].as_f64().unwrap();
    assert!(visible > 0.5 && visible <= 1.0, "{quality}");
    assert_eq!(quality["occluded"], object["occluded"]);
    assert_eq!(quality["touches_border"], object["touches_border"]);

    // A tolerance far under the point spacing (1 mm, against 3.5 mm between neighbouring
    // rays at the can's range): nothing found, and two warnings that say why.
    let out = perceive(&cloud, &["--cluster-tolerance", "0.001"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let result = json(&out);
    assert_eq!(result["objects"], serde_json::json!([]));
    let warnings = result["warnings"].as_array().unwrap();
    let kinds: Vec<&str> = warnings
        .iter()
        .map(|w| w["kind"].as_str().unwrap())
        .collect();
    assert_eq!(kinds, ["no_objects", "tolerance_below_spacing"], "{result}");
    let spacing = &warnings[1];
    let mm = spacing["spacing_m"].as_f64().unwrap() * 1000.0;
    assert!((3.0..9.0).contains(&mm), "{spacing}");
    let message = spacing["message"].as_str().unwrap();
    assert!(
        message.contains(&format!("{mm:.1} mm between")),
        "{message}"
    );
    let stderr = text(&out.stderr);
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("warning: "))
        .collect();
    assert_eq!(lines.len(), 2, "{stderr}");
    assert!(lines[1].ends_with(message), "{stderr}");
    assert!(lines[1].contains("peas.pcd"), "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_identity_or_missing_viewpoint_is_refused_with_what_the_file_has() {
    let dir = frame("viewpoint");
    let pcd = std::fs::read_to_string(dir.join("peas.pcd")).unwrap();
    let with_viewpoint = |line: &str, name: &str| {
        let body: String = pcd
            .lines()
            .map(|l| {
                if l.starts_with("VIEWPOINT") {
                    line.to_string()
                } else {
                    format!("{l}\n")
                }
            })
            .collect();
        let path = dir.join(name);
        std::fs::write(&path, body).unwrap();
        path
    };
    let identity = with_viewpoint("VIEWPOINT 0 0 0 1 0 0 0\n", "identity.pcd");
    let out = perceive(&identity, &[]);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(
        err.contains("the file's VIEWPOINT is the identity (0 0 0 1 0 0 0), PCD's default"),
        "{err}"
    );
    assert!(err.contains("--pose 0 0 0 1 0 0 0 if the points really are in the robot base"));
    let none = with_viewpoint("", "none.pcd");
    let err = text(&perceive(&none, &[]).stderr);
    assert!(err.contains("the file has no VIEWPOINT line)"), "{err}");
    let err = text(&perceive(&dir.join("peas.ply"), &[]).stderr);
    assert!(err.contains("PLY files never have one"), "{err}");
    // The file's own VIEWPOINT is used.
    assert!(perceive(&dir.join("peas.pcd"), &[]).status.success());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_picture_shows_the_frame_four_times_as_large_with_the_object_in_colour() {
    let dir = frame("picture");
    let png_path = dir.join("peas.png");
    let out = perceive(
        &dir.join("peas.pcd"),
        &["--picture", png_path.to_str().unwrap()],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(&png_path).unwrap(),
    ));
    let mut reader = decoder.read_info().unwrap();
    let mut rgb = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut rgb).unwrap();
    assert_eq!((info.width, info.height), (176 * 4, 144 * 4));
    assert_eq!(info.color_type, png::ColorType::Rgb);
    let pixels: Vec<&[u8]> = rgb[..info.buffer_size()].chunks(3).collect();
    let coloured = pixels
        .iter()
        .filter(|p| p[0] != p[1] || p[1] != p[2])
        .count();
    // The can's pixels, each 16 times (its ~350 points): coloured; the rest grey.
    let points = json(&out)["objects"][0]["count"].as_u64().unwrap() as usize;
    assert_eq!(coloured, points * 16);
    // An unorganised cloud has no image: a clear error before any work.
    let out = perceive(
        &dir.join("peas.ply"),
        &[
            "--pan-tilt",
            "0",
            "0.9",
            "--picture",
            png_path.to_str().unwrap(),
        ],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("--picture needs an organised cloud"),
        "{}",
        text(&out.stderr)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
