//! The backend end to end through the real loading path, against the stand-in library
//! (tests/standin/mesasr_standin.c) compiled here with the system C compiler (`$CC`, or `cc`).
//!
//! Each test picks its faults through options in the stand-in's address (see the C file), so
//! the tests can run in parallel in one process.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Arc, OnceLock};
use std::time::Duration;

use rosie_drivers::{CameraIntrinsics, DriverError, RangeCamera, RangeFrame};
use rosie_sr4000::{
    Address, AutoExposure, ModulationFrequency, Sr4000, Sr4000Config, Sr4000Error, probe,
};
use rosie_time::{Clock, VirtualClock};

/// The compiled stand-ins, built once per test process and kept until it exits.
struct Standins {
    dir: tempfile::TempDir,
    full: PathBuf,
    without_coord_trf: PathBuf,
}

fn compile(dir: &Path, name: &str, defines: &[&str]) -> PathBuf {
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/standin/mesasr_standin.c");
    let out = dir.join(name);
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let status = Command::new(&cc)
        .args(["-shared", "-fPIC", "-O1", "-Wall"])
        .args(defines)
        .arg("-o")
        .arg(&out)
        .arg(&source)
        .args(["-lm", "-lpthread"])
        .status()
        .unwrap_or_else(|e| panic!("cannot run the C compiler {cc:?}: {e}"));
    assert!(status.success(), "{cc} failed to build {}", out.display());
    out
}

fn standins() -> &'static Standins {
    static STANDINS: OnceLock<Standins> = OnceLock::new();
    STANDINS.get_or_init(|| {
        let dir = tempfile::tempdir().expect("temp dir");
        let full = compile(dir.path(), "libmesasr_standin.so", &[]);
        let without_coord_trf = compile(
            dir.path(),
            "libmesasr_no_coordtrf.so",
            &["-DSTANDIN_WITHOUT_COORD_TRF"],
        );
        Standins {
            dir,
            full,
            without_coord_trf,
        }
    })
}

/// A config for the stand-in's camera with `options` after the '#'. Timeouts are generous:
/// nothing here depends on how fast the machine is.
fn config(options: &str) -> Sr4000Config {
    let address = if options.is_empty() {
        "192.168.1.42".to_owned()
    } else {
        format!("192.168.1.42#{options}")
    };
    let mut config = Sr4000Config::new(Address::Ethernet(address));
    config.library = Some(standins().full.clone());
    config.timeout = Duration::from_secs(20);
    config.open_timeout = Duration::from_secs(20);
    config
}

fn clock() -> (VirtualClock, Arc<dyn Clock>) {
    let clock = VirtualClock::new();
    (clock.clone(), Arc::new(clock))
}

/// A minimal executor: the capture future must not need tokio.
use pollster::block_on;

fn capture(camera: &Sr4000) -> Result<RangeFrame, DriverError> {
    block_on(camera.capture())
}

/// The angle (rad) between a frame point and the intrinsics' ray through its pixel.
fn angle_to_ray(p: [f32; 3], intrinsics: &CameraIntrinsics, u: usize, v: usize) -> f64 {
    let ray = intrinsics.ray(u, v);
    let p = [f64::from(p[0]), f64::from(p[1]), f64::from(p[2])];
    let norm = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
    let dot = (p[0] * ray[0] + p[1] * ray[1] + p[2] * ray[2]) / norm;
    dot.clamp(-1.0, 1.0).acos()
}

#[test]
fn a_frame_of_the_table_scene_arrives_in_the_optical_frame() {
    let (_, clock) = clock();
    let camera = Sr4000::open(config(""), clock).expect("open");
    let intrinsics = camera.intrinsics().clone();
    assert_eq!((intrinsics.width, intrinsics.height), (176, 144));
    assert_eq!(intrinsics.fov_x, CameraIntrinsics::sr4000().fov_x);
    assert!(
        camera
            .device_string()
            .is_some_and(|d| d.contains("SR4000 stand-in")),
        "{:?}",
        camera.device_string()
    );

    let frame = capture(&camera).expect("frame");
    assert_eq!((frame.width, frame.height), (176, 144));
    assert_eq!(frame.points.len(), 176 * 144);
    assert_eq!(frame.amplitude.len(), 176 * 144);
    assert_eq!(frame.confidence.len(), 176 * 144);

    // The rows beyond the table's far edge read 0xFFFF and are dropped; the rest is table.
    let top = frame.index(88, 0);
    assert!(frame.points[top][2].is_nan() && frame.confidence[top] == 0.0);
    let valid = frame.valid_count();
    assert!(
        valid > 176 * 100 && valid < 176 * 144,
        "{valid} valid pixels"
    );

    // Every kept point lies on the intrinsics' ray through its pixel: the axis conversion and
    // the pixel order together give the optical frame (x right, y down, z forward).
    let mut checked = 0;
    for v in 0..frame.height {
        for u in 0..frame.width {
            let i = frame.index(u, v);
            let p = frame.points[i];
            if !p[2].is_finite() {
                continue;
            }
            let angle = angle_to_ray(p, &intrinsics, u, v);
            assert!(
                angle < 1e-4,
                "pixel ({u}, {v}): {p:?} is {angle} rad off its ray"
            );
            assert!((0.0..=1.0).contains(&frame.confidence[i]));
            checked += 1;
        }
    }
    assert_eq!(checked, valid);

    // The image centre sees the table 1.2 m along the optical axis (distance quantised to
    // 5 m / 65535); the box face is 0.85 m ahead, in front of the table.
    let centre = frame.points[frame.index(88, 72)];
    assert!(
        (frame.range(frame.index(88, 72)) - 1.2).abs() < 0.01,
        "{centre:?}"
    );
    let box_face = frame.points[frame.index(88, 100)];
    assert!((box_face[2] - 0.85).abs() < 1e-3, "{box_face:?}");
    // The table rises towards the top of the image: further rows are further away.
    let near = frame.range(frame.index(88, 140));
    let far = frame.range(frame.index(88, 40));
    assert!(near < far, "near {near}, far {far}");
}

#[test]
fn frames_are_stamped_with_the_run_clock_when_they_arrive() {
    let (virtual_clock, clock) = clock();
    let camera = Sr4000::open(config(""), clock).expect("open");
    virtual_clock.advance_to(Duration::from_millis(7_250));
    assert_eq!(
        capture(&camera).unwrap().stamp,
        Duration::from_millis(7_250)
    );
    virtual_clock.advance(Duration::from_millis(40));
    assert_eq!(
        capture(&camera).unwrap().stamp,
        Duration::from_millis(7_290)
    );
}

#[test]
fn captures_work_under_tokio_too() {
    let (_, clock) = clock();
    let camera = Sr4000::open(config(""), clock).expect("open");
    let runtime = tokio::runtime::Builder::new_current_thread()
        .build()
        .unwrap();
    let frames = runtime.block_on(async {
        let a = camera.capture().await;
        let b = camera.capture().await;
        (a, b)
    });
    assert!(frames.0.is_ok() && frames.1.is_ok());
}

#[test]
fn the_amplitude_threshold_reaches_the_camera_and_dark_pixels_are_dropped() {
    let (_, clock) = clock();
    let plain = Sr4000::open(config(""), clock.clone()).expect("open");
    let frame = capture(&plain).unwrap();
    // The dark stripe (columns 0-1, amplitude 5) has a range without a threshold...
    assert!(frame.points[frame.index(0, 100)][2].is_finite());
    assert_eq!(frame.amplitude[frame.index(0, 100)], 5.0);

    let mut cfg = config("");
    cfg.amplitude_threshold = Some(20);
    cfg.integration_time = Some(80);
    cfg.modulation_frequency = Some(ModulationFrequency::Mhz30);
    cfg.auto_exposure = Some(AutoExposure::SR4000_RECOMMENDED);
    let thresholded = Sr4000::open(cfg, clock).expect("open");
    let frame = capture(&thresholded).unwrap();
    // ...and distance 0 (dropped) with one.
    for v in 30..frame.height {
        for u in 0..2 {
            let i = frame.index(u, v);
            assert!(frame.points[i][0].is_nan(), "({u}, {v})");
            assert_eq!((frame.confidence[i], frame.amplitude[i]), (0.0, 0.0));
        }
        assert!(frame.points[frame.index(2, v)][2].is_finite(), "row {v}");
    }
}

#[test]
fn the_confidence_threshold_drops_low_confidence_pixels() {
    let (_, clock) = clock();
    let mut cfg = config("");
    cfg.min_confidence = 0.01;
    let camera = Sr4000::open(cfg, clock).expect("open");
    let frame = capture(&camera).unwrap();
    // The dark stripe's confidence is 80 / 65535 < 0.01.
    assert!(frame.points[frame.index(1, 100)][2].is_nan());
    assert!(frame.points[frame.index(2, 100)][2].is_finite());
    assert!(
        frame
            .confidence
            .iter()
            .all(|&c| c == 0.0 || (0.01..=1.0).contains(&c))
    );
}

#[test]
fn the_fifteen_megahertz_setting_sets_the_range() {
    let (_, clock) = clock();
    let mut cfg = config("");
    cfg.modulation_frequency = Some(ModulationFrequency::Mhz15);
    let camera = Sr4000::open(cfg, clock).expect("open");
    assert_eq!(camera.intrinsics().max_range, 10.0);
    // The stand-in now scales distance to 10 m: the centre still measures 1.2 m.
    let frame = capture(&camera).unwrap();
    assert!((frame.range(frame.index(88, 72)) - 1.2).abs() < 0.01);
}

#[test]
fn a_usb_camera_opens_by_serial() {
    let (_, clock) = clock();
    let mut cfg = config("");
    cfg.address = "usb:0x4000002f".parse().unwrap();
    let camera = Sr4000::open(cfg.clone(), clock.clone()).expect("open");
    assert!(capture(&camera).is_ok());

    cfg.address = Address::Usb(0x1234);
    let err = Sr4000::open(cfg, clock).err().expect("no camera");
    assert_eq!(
        err.to_string(),
        "no SR4000 answered at usb:0x00001234 (SR_OpenUSB returned -1)"
    );
}

#[test]
fn a_library_that_does_not_exist_says_what_to_do() {
    let (_, clock) = clock();
    let mut cfg = config("");
    let missing = standins().dir.path().join("no/such/libmesasr.so");
    cfg.library = Some(missing.clone());
    match Sr4000::open(cfg, clock) {
        Err(e @ Sr4000Error::LibraryNotFound { .. }) => {
            let text = e.to_string();
            assert!(
                text.starts_with(&format!("libmesasr not found at {}", missing.display())),
                "{text}"
            );
            assert!(
                text.contains("install the MESA driver or set `library:` in robot.yaml"),
                "{text}"
            );
        }
        Err(other) => panic!("unexpected error {other}"),
        Ok(_) => panic!("opened a library that does not exist"),
    }
}

#[test]
fn a_library_missing_a_symbol_is_refused_at_open() {
    let (_, clock) = clock();
    let mut cfg = config("");
    cfg.library = Some(standins().without_coord_trf.clone());
    match Sr4000::open(cfg, clock) {
        Err(Sr4000Error::MissingSymbol { library, symbol }) => {
            assert_eq!(symbol, "SR_CoordTrfFlt");
            assert_eq!(library, standins().without_coord_trf);
        }
        Err(other) => panic!("unexpected error {other}"),
        Ok(_) => panic!("opened a library without SR_CoordTrfFlt"),
    }
}

#[test]
fn no_camera_at_the_address() {
    let (_, clock) = clock();
    let mut cfg = config("");
    cfg.address = Address::Ethernet("192.168.1.77".into());
    let err = Sr4000::open(cfg, clock).err().expect("no camera");
    assert_eq!(
        err,
        Sr4000Error::NoCamera {
            address: "192.168.1.77".into(),
            call: "SR_OpenETH",
            code: -1
        }
    );
    assert_eq!(
        err.to_string(),
        "no SR4000 answered at 192.168.1.77 (SR_OpenETH returned -1)"
    );
}

#[test]
fn a_refused_setting_fails_the_open() {
    let (_, clock) = clock();
    let mut cfg = config("setting_fails");
    cfg.integration_time = Some(100);
    let err = Sr4000::open(cfg, clock).err().expect("refused");
    assert_eq!(
        err,
        Sr4000Error::Setting {
            call: "SR_SetIntegrationTime",
            value: "100".into(),
            code: -2
        }
    );
}

#[test]
fn an_absurd_frame_size_is_refused_at_open() {
    let (_, clock) = clock();
    let err = Sr4000::open(config("rows=2000"), clock.clone())
        .err()
        .expect("refused");
    assert!(
        matches!(
            err,
            Sr4000Error::FrameSize {
                cols: 176,
                rows: 2000,
                ..
            }
        ),
        "{err}"
    );
    let err = Sr4000::open(config("cols=0"), clock)
        .err()
        .expect("refused");
    assert!(
        matches!(err, Sr4000Error::FrameSize { cols: 0, .. }),
        "{err}"
    );
}

#[test]
fn a_failed_acquisition_is_a_lost_connection() {
    let (_, clock) = clock();
    let camera = Sr4000::open(config("acquire_fails"), clock).expect("open");
    assert_eq!(
        capture(&camera),
        Err(DriverError::ConnectionLost {
            device: "camera",
            reason: "SR_Acquire returned -1".into()
        })
    );
}

#[test]
fn a_missing_confidence_image_is_a_typed_fault() {
    let (_, clock) = clock();
    let camera = Sr4000::open(config("no_confidence"), clock).expect("open");
    match capture(&camera) {
        Err(DriverError::Faulted { device, reason }) => {
            assert_eq!(device, "camera");
            assert!(reason.contains("confidence image (2)"), "{reason}");
        }
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn a_camera_that_stops_answering_times_out() {
    let (_, clock) = clock();
    // The stand-in blocks in SR_Acquire for two minutes; the capture gives up after 200 ms
    // of wall time. Dropping the camera waits at most `open_timeout` for the wedged thread.
    let mut cfg = config("hang_ms=120000");
    cfg.timeout = Duration::from_millis(200);
    cfg.open_timeout = Duration::from_millis(500);
    let camera = Sr4000::open(cfg, clock).expect("open");
    assert_eq!(
        capture(&camera),
        Err(DriverError::Timeout {
            device: "camera",
            what: "a frame",
            after: Duration::from_millis(200)
        })
    );
}

#[test]
fn dropping_the_camera_closes_it_on_the_camera_thread() {
    let (_, clock) = clock();
    let marker = standins().dir.path().join("closed-by-drop");
    let camera =
        Sr4000::open(config(&format!("close_marker={}", marker.display())), clock).expect("open");
    capture(&camera).unwrap();
    assert!(!marker.exists());
    drop(camera);
    let text = std::fs::read_to_string(&marker).expect("SR_Close was called");
    // Every call, open to close, came from the one thread that opened the camera.
    assert_eq!(text.trim(), "closed same_thread=1");
}

#[test]
fn the_probe_reports_the_camera() {
    let report = probe(&config("")).expect("probe");
    assert_eq!((report.width, report.height), (176, 144));
    assert_eq!(report.library, standins().full);
    assert!(report.valid_pixels > 176 * 100 && report.valid_pixels < 176 * 144);
    assert!(
        report
            .device
            .as_deref()
            .is_some_and(|d| d.contains("Product:'SR4000 stand-in'"))
    );
    let text = report.to_string();
    assert!(text.starts_with("SR4000 at 192.168.1.42\n"), "{text}");
    assert!(text.contains("frame:   176 x 144"), "{text}");

    let mut cfg = config("");
    cfg.address = Address::Ethernet("192.168.1.43".into());
    assert!(matches!(probe(&cfg), Err(Sr4000Error::NoCamera { .. })));
    assert!(matches!(
        probe(&config("acquire_fails")),
        Err(Sr4000Error::Capture(DriverError::ConnectionLost { .. }))
    ));
}
