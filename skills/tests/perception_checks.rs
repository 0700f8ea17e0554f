//! The warnings of a perception result and the objects' fit quality, on simulated SR4000 frames:
//! each warning on a frame that must trigger it and on one that must not (the same frame with
//! the right camera pose or setting, where there is one), so each test can fail both ways; and
//! what the pipeline takes from a frame's confidences (refused when not one per point; the
//! floor of the faces seen near grazing).

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use rosie_drivers::RangeFrame;
use rosie_drivers::frames::FrameId;
use rosie_sim::{Scene, Simulation};
use rosie_skills::perception::{
    CloudView, MAX_TABLE_TILT_DEG, Perception, PerceptionConfig, PerceptionError,
    PerceptionWarning, SpacingBasis, SpacingRange, perceive, perceive_cloud,
};

/// Frame and believed camera pose (camera in the robot base) of `scene` with trial `seed`.
fn render(scene: &Scene, seed: u64) -> (RangeFrame, Isometry3<f64>) {
    let sim = Simulation::new(scene, seed);
    let mut w = sim.world();
    let frame = w.capture();
    let camera = w
        .believed_frames()
        .frame_in(FrameId::Camera, FrameId::RobotBase)
        .expect("camera frame");
    (frame, camera)
}

/// The can of peas alone on the table; seed 0 (the identity pose finds a plane on this frame).
fn peas() -> (RangeFrame, Isometry3<f64>) {
    render(&Scene::single("can_of_peas").unwrap(), 0)
}

fn kinds(p: &Perception) -> Vec<&'static str> {
    p.warnings.iter().map(|w| w.kind()).collect()
}

fn config() -> PerceptionConfig {
    PerceptionConfig::default()
}

#[test]
fn the_right_pose_and_settings_give_no_warning_on_a_table_scene() {
    let (frame, camera) = peas();
    let p = perceive(&frame, &camera, &config()).unwrap();
    assert_eq!(p.objects.len(), 1);
    assert!(p.warnings.is_empty(), "{:?}", p.warnings);
    // Six objects spread, and twelve in clutter: no warning either.
    for yaml in [
        "generate: { count: 6, seed: 3, clutter: false }\n",
        "generate: { count: 12, seed: 4, clutter: true }\n",
    ] {
        let (frame, camera) = render(&Scene::from_yaml(yaml, "g.yaml").unwrap(), 1);
        let p = perceive(&frame, &camera, &config()).unwrap();
        assert!(p.objects.len() >= 5, "{yaml}: {}", p.objects.len());
        assert!(p.warnings.is_empty(), "{yaml}: {:?}", p.warnings);
    }
}

#[test]
fn a_table_tilted_by_a_wrong_pose_warns_that_the_pose_is_wrong() {
    let (frame, camera) = peas();
    // The camera believed 8 degrees off about the robot's x axis (pitched, as a wrong head
    // angle would): the table comes out tilted by as much.
    let tilt = |deg: f64| {
        let off = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), deg.to_radians());
        let pose = Isometry3::from_parts(camera.translation, off * camera.rotation);
        perceive(&frame, &pose, &config()).unwrap()
    };
    let p = tilt(8.0);
    let w = p
        .warnings
        .iter()
        .find_map(|w| match w {
            PerceptionWarning::TableTilted {
                tilt_deg,
                limit_deg,
                ..
            } => Some((*tilt_deg, *limit_deg)),
            _ => None,
        })
        .unwrap_or_else(|| panic!("no tilt warning: {:?}", p.warnings));
    assert!(
        (w.0 - 8.0).abs() < 1.5 && w.1 == MAX_TABLE_TILT_DEG,
        "{w:?}"
    );
    let message = p.warnings[0].to_string();
    assert!(
        message.contains("tilts 8.") || message.contains("tilts 7."),
        "{message}"
    );
    assert!(
        message.contains("camera pose is probably wrong"),
        "{message}"
    );
    // 3 degrees off is within what a calibration error does: no warning.
    assert!(!kinds(&tilt(3.0)).contains(&"table_tilted"));
}

#[test]
fn the_table_seen_as_an_object_through_the_identity_pose_is_oversized() {
    let (frame, camera) = peas();
    let p = perceive(&frame, &Isometry3::identity(), &config()).unwrap();
    let big = p.warnings.iter().find_map(|w| match w {
        PerceptionWarning::OversizedObject {
            points,
            footprint_m2,
            outline_m2,
            ..
        } => Some((*points, *footprint_m2, *outline_m2)),
        _ => None,
    });
    let (points, footprint, outline) = big.unwrap_or_else(|| panic!("{:?}", p.warnings));
    assert!(points > 10_000 && footprint > outline, "{big:?}");
    let right = perceive(&frame, &camera, &config()).unwrap();
    assert!(!kinds(&right).contains(&"oversized_object"));
}

#[test]
fn a_flat_wide_cluster_looks_like_the_table() {
    let (frame, _) = peas();
    let p = perceive(&frame, &Isometry3::identity(), &config()).unwrap();
    let flat = p.warnings.iter().find_map(|w| match w {
        PerceptionWarning::TableLikeObject {
            thickness_sd_m,
            width_sd_m,
            angle_to_plane_deg,
            ..
        } => Some((*thickness_sd_m, *width_sd_m, *angle_to_plane_deg)),
        _ => None,
    });
    let (thick, wide, angle) = flat.unwrap_or_else(|| panic!("{:?}", p.warnings));
    assert!(thick < 0.01 && wide[0] > 0.05, "{flat:?}");
    // The wrong pose puts the table at an angle to the plane RANSAC took instead.
    assert!(angle > 15.0, "{angle}");
    assert!(
        p.warnings.iter().any(|w| w
            .to_string()
            .contains("the table itself seen through a wrong")),
        "{:?}",
        p.warnings
    );
    // A 40 x 30 cm tray 3 cm high on the table, right pose: flat, wide, parallel to the table.
    let tray = Scene::from_yaml(
        "variation: none\nobjects:\n  - { name: tray, shape: { box: { size: [0.3, 0.4, 0.03] } }, mass: 0.5, friction: 0.5, reflectivity: 0.7, position: [0.7, 0.0] }\n",
        "tray.yaml",
    )
    .unwrap();
    let (frame, camera) = render(&tray, 0);
    let p = perceive(&frame, &camera, &config()).unwrap();
    let parallel = p.warnings.iter().find_map(|w| match w {
        PerceptionWarning::TableLikeObject {
            angle_to_plane_deg, ..
        } => Some(*angle_to_plane_deg),
        _ => None,
    });
    assert!(parallel.is_some_and(|a| a < 15.0), "{:?}", p.warnings);
    assert!(!kinds(&p).contains(&"oversized_object"), "{:?}", p.warnings);
    // The can is neither flat nor wide.
    let (frame, camera) = peas();
    let right = perceive(&frame, &camera, &config()).unwrap();
    assert!(!kinds(&right).contains(&"table_like_object"));
}

#[test]
fn an_empty_table_warns_that_nothing_was_found() {
    let empty = Scene::from_yaml("objects: []\n", "empty.yaml").unwrap();
    let (frame, camera) = render(&empty, 0);
    let p = perceive(&frame, &camera, &config()).unwrap();
    assert!(p.objects.is_empty());
    let found = p.warnings.iter().find_map(|w| match w {
        PerceptionWarning::NoObjects {
            valid_points,
            above_table,
            ..
        } => Some((*valid_points, *above_table)),
        _ => None,
    });
    let (valid, above) = found.unwrap_or_else(|| panic!("{:?}", p.warnings));
    assert_eq!(valid, p.valid_points);
    assert!(above < 100, "{above}");
    assert!(p.warnings[0].to_string().starts_with("no object found"));
    let (frame, camera) = peas();
    assert!(!kinds(&perceive(&frame, &camera, &config()).unwrap()).contains(&"no_objects"));
}

#[test]
fn a_tolerance_below_the_point_spacing_warns_and_says_the_spacing() {
    let (frame, camera) = peas();
    let mut small = config();
    small.cluster_tolerance = 0.005;
    let p = perceive(&frame, &camera, &small).unwrap();
    let spacing = p.warnings.iter().find_map(|w| match w {
        PerceptionWarning::ToleranceBelowSpacing {
            spacing_m,
            range_m,
            range_of,
            basis,
            suggested_m,
            ..
        } => Some((*spacing_m, *range_m, *range_of, *basis, *suggested_m)),
        _ => None,
    });
    let (s, r, of, basis, suggested) = spacing.unwrap_or_else(|| panic!("{:?}", p.warnings));
    // The SR4000's 0.25-degree pitch at the can's 0.8 m: 3.5 mm across the rays.
    assert!(
        (0.003..0.004).contains(&s) && (0.78..0.9).contains(&r),
        "{s} {r}"
    );
    assert_eq!(basis, SpacingBasis::HorizontalNeighbours);
    // Pieces of the can are still found (the pixels that cannot link join them), so the range
    // is the objects'.
    assert_eq!(of, SpacingRange::Objects);
    assert!(suggested > 0.005 && suggested < 0.02, "{suggested}");
    let message = p
        .warnings
        .iter()
        .find(|w| w.kind() == "tolerance_below_spacing")
        .unwrap()
        .to_string();
    assert!(
        message.contains(&format!("{:.1} mm", s * 1000.0)),
        "{message}"
    );
    // The default tolerance: no warning.
    let right = perceive(&frame, &camera, &config()).unwrap();
    assert!(!kinds(&right).contains(&"tolerance_below_spacing"));

    // The same frame as an unorganised cloud: the spacing from nearest neighbours.
    let points: Vec<[f32; 3]> = frame
        .points
        .iter()
        .copied()
        .filter(|p| p.iter().all(|v| v.is_finite()))
        .collect();
    let view = CloudView {
        points: &points,
        confidence: None,
        width: points.len(),
        height: 1,
    };
    let p = perceive_cloud(view, &camera, &small).unwrap();
    let nearest = p.warnings.iter().find_map(|w| match w {
        PerceptionWarning::ToleranceBelowSpacing {
            spacing_m, basis, ..
        } => Some((*spacing_m, *basis)),
        _ => None,
    });
    assert!(
        nearest.is_some_and(|(s, b)| b == SpacingBasis::NearestNeighbours && s > 0.0025),
        "{:?}",
        p.warnings
    );
    let p = perceive_cloud(view, &camera, &config()).unwrap();
    assert!(
        !kinds(&p).contains(&"tolerance_below_spacing"),
        "{:?}",
        p.warnings
    );
}

#[test]
fn each_object_has_a_fit_quality_and_unorganised_clouds_are_fully_visible() {
    let (frame, camera) = peas();
    let p = perceive(&frame, &camera, &config()).unwrap();
    let q = p.objects[0].quality();
    assert_eq!(q.points, p.objects[0].count);
    assert!(
        q.visible_fraction > 0.5 && q.visible_fraction <= 1.0,
        "{q:?}"
    );
    let points: Vec<[f32; 3]> = frame.points.clone();
    let view = CloudView {
        points: &points,
        confidence: None,
        width: points.len(),
        height: 1,
    };
    let p = perceive_cloud(view, &camera, &config()).unwrap();
    assert!(p.objects.iter().all(|g| g.visible_fraction == 1.0));
}

/// The README's frame of 12 objects in 1-4 cm clutter (`docs/perception/clutter.yaml`, seed
/// 1002), with faces seen near grazing.
fn clutter() -> (RangeFrame, Isometry3<f64>) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../docs/perception/clutter.yaml"
    );
    let yaml = std::fs::read_to_string(path).expect("the README's scene");
    render(&Scene::from_yaml(&yaml, path).unwrap(), 1002)
}

#[test]
fn confidences_not_one_per_point_are_refused() {
    let (mut frame, camera) = peas();
    let points = frame.points.len();
    frame.confidence.truncate(points - 1);
    assert_eq!(
        perceive(&frame, &camera, &config()).unwrap_err(),
        PerceptionError::ConfidenceMismatch {
            points,
            confidences: points - 1
        }
    );
}

#[test]
fn only_confident_pixels_join_a_grazing_face_and_a_nan_confidence_is_not_under_the_floor() {
    let (frame, camera) = clutter();
    let joined = |frame: &RangeFrame, floor: f64| {
        let mut c = config();
        c.grazing_min_confidence = floor;
        perceive(frame, &camera, &c).unwrap().grazing
    };
    let by_floor: Vec<usize> = [0.0, 0.05, 0.5, 0.99]
        .iter()
        .map(|&f| joined(&frame, f))
        .collect();
    assert!(
        by_floor
            .windows(2)
            .all(|w| w[0] > w[1] || (w[0] == 0 && w[1] == 0))
            && by_floor[1] > 0,
        "pixels joined by floor 0, 0.05, 0.5, 0.99: {by_floor:?}"
    );
    let mut unknown = frame.clone();
    unknown.confidence.iter_mut().for_each(|c| *c = f32::NAN);
    assert_eq!(joined(&unknown, 0.99), joined(&unknown, 0.0));
    assert!(joined(&unknown, 0.99) > 0);
    let mut c = config();
    c.grazing_passes = 0;
    assert_eq!(perceive(&frame, &camera, &c).unwrap().grazing, 0);
}
