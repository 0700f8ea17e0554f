//! Scene files: what a user writes, and the errors they get when it is wrong.

use rosie_sim::{Scene, SimError};

#[test]
fn a_scene_names_library_objects_and_describes_its_own() {
    let yaml = "
table: { center: [0.75, 0.0], size: [0.8, 1.2], height: 0.72 }
objects:
  - { from: shower_gel, position: [0.62, -0.05], yaw_deg: 90 }
  - name: block
    shape: { box: { size: [0.05, 0.05, 0.12] } }
    mass: 0.2
    friction: 0.5
    reflectivity: 0.7
    position: [0.55, 0.12]
  - name: teapot_lying
    from: green_teapot
    friction: 0.9
    position: [0.7, 0.2]
    rpy_deg: [90, 0, 0]
";
    let scene = Scene::from_yaml(yaml, "kitchen.yaml").unwrap();
    assert_eq!(scene.bodies.len(), 3);
    let gel = &scene.bodies[0];
    assert_eq!(gel.name, "shower_gel");
    let lib = rosie_sim::library::object("shower_gel").unwrap();
    assert_eq!(gel.material, lib.material, "the library's material");
    assert!((gel.mass - lib.mass).abs() < 1e-12);
    // A bare `friction:` without a material is one coefficient for everything.
    assert_eq!(
        scene.bodies[1].material,
        rosie_sim::Material::uniform("custom", 0.5)
    );
    for b in &scene.bodies {
        let (lo, _) = rosie_sim::geometry::height_range(b);
        assert!((lo - 0.72).abs() < 1e-5, "{} rests at {lo}", b.name);
    }
    // `friction:` on a library object sets the static coefficient against the pads and keeps
    // the material's proportions.
    let pot = &scene.bodies[2];
    let lib = &rosie_sim::library::object("green_teapot").unwrap().material;
    let k = 0.9 / lib.pad.stick;
    assert!(
        (pot.material.pad.stick - 0.9).abs() < 1e-12,
        "override wins over the library"
    );
    assert!((pot.material.pad.sliding - lib.pad.sliding * k).abs() < 1e-12);
    assert!((pot.material.table.stick - lib.table.stick * k).abs() < 1e-12);
    assert!((pot.material.table.sliding - lib.table.sliding * k).abs() < 1e-12);
}

#[test]
fn an_object_names_a_library_material() {
    let yaml = "
objects:
  - name: carton
    shape: { box: { size: [0.06, 0.06, 0.12] } }
    mass: 0.1
    material: paperboard
    reflectivity: 0.7
    position: [0.6, 0.0]
  - { from: paper_cup, material: glazed_ceramic, position: [0.6, 0.2] }
  - { name: b, shape: { sphere: { radius: 0.03 } }, mass: 0.1, material: tinplate, friction: 0.4, reflectivity: 0.5, position: [0.7, 0.0] }
";
    let scene = Scene::from_yaml(yaml, "materials.yaml").unwrap();
    let lib = |n: &str| rosie_sim::library::material(n).unwrap().material();
    assert_eq!(scene.bodies[0].material, lib("paperboard"));
    assert_eq!(
        scene.bodies[1].material,
        lib("glazed_ceramic"),
        "the material wins over `from`"
    );
    assert_eq!(
        scene.bodies[2].material,
        lib("tinplate").with_pad_stick(0.4)
    );
    assert_eq!(scene.bodies[2].material.name, "tinplate");
}

#[test]
fn an_unknown_material_or_none_at_all_is_an_error() {
    let err = Scene::from_yaml(
        "objects:\n  - { from: paper_cup, material: paperbord, position: [0.6, 0] }\n",
        "m.yaml",
    )
    .unwrap_err();
    assert!(
        matches!(&err, SimError::UnknownMaterial { name, .. } if name == "paperbord"),
        "{err}"
    );
    assert!(
        err.to_string().contains("did you mean `paperboard`?"),
        "{err}"
    );
    let err = Scene::from_yaml(
        "objects:\n  - { name: b, shape: { sphere: { radius: 0.05 } }, mass: 1, reflectivity: 0.5, position: [0.6, 0] }\n",
        "m.yaml",
    )
    .unwrap_err();
    assert!(
        err.to_string().contains("`material` or `friction`"),
        "{err}"
    );
    let err = Scene::from_yaml("table: { friction: 0.45 }\n", "old.yaml").unwrap_err();
    assert!(
        matches!(&err, SimError::SceneInvalid { place, message, .. }
            if place == "table.friction" && message.contains("each object's material")),
        "{err}"
    );
}

#[test]
fn a_generated_scene_adds_objects_that_avoid_the_named_ones() {
    let yaml = "
objects:
  - { from: iced_tea, position: [0.6, 0.0] }
generate: { count: 6, seed: 3, clutter: true }
";
    let scene = Scene::from_yaml(yaml, "gen.yaml").unwrap();
    assert_eq!(scene.bodies.len(), 7);
    // Drawing from all 15 objects again: a second iced tea would get its own name.
    let names: std::collections::HashSet<_> = scene.bodies.iter().map(|b| &b.name).collect();
    assert_eq!(names.len(), 7);
    // Measured between the real shapes: the clutter gap (1 cm at least) everywhere.
    for (i, a) in scene.bodies.iter().enumerate() {
        for b in &scene.bodies[i + 1..] {
            let g = rosie_sim::geometry::gap(a, b);
            assert!(g >= 0.0099, "{} is {g} m from {}", a.name, b.name);
        }
    }
}

#[test]
fn a_syntax_error_names_the_file_line_and_column() {
    let yaml = "objects:\n  - { from: soup_box, position: [0.6, 0.0] \n  - oops\n";
    let err = Scene::from_yaml(yaml, "broken.yaml").unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, SimError::SceneSyntax { .. }), "{msg}");
    assert!(
        msg.starts_with("broken.yaml:3:") && msg.contains("YAML syntax error"),
        "{msg}"
    );
}

#[test]
fn an_unknown_field_is_reported_where_it_is() {
    let yaml = "objects:\n  - { from: soup_box, position: [0.6, 0.0], colour_name: red }\n";
    let msg = Scene::from_yaml(yaml, "s.yaml").unwrap_err().to_string();
    assert!(
        msg.starts_with("s.yaml:2:45: unknown field `colour_name`"),
        "{msg}"
    );
}

#[test]
fn a_misspelt_library_object_gets_a_suggestion() {
    let yaml = "objects:\n  - { from: shower_gell, position: [0.6, 0.0] }\n";
    let msg = Scene::from_yaml(yaml, "s.yaml").unwrap_err().to_string();
    assert!(
        msg.contains("objects[0]") && msg.contains("did you mean `shower_gel`"),
        "{msg}"
    );
}

#[test]
fn nonsense_values_are_refused_with_the_entry_named() {
    let cases = [
        (
            "objects:\n  - { name: b, shape: { box: { size: [0.1, 0.1, -0.1] } }, mass: 1, friction: 0.5, reflectivity: 0.5, position: [0.6, 0] }\n",
            "box size",
        ),
        (
            "objects:\n  - { name: b, shape: { sphere: { radius: 0.05 } }, friction: 0.5, reflectivity: 0.5, position: [0.6, 0] }\n",
            "needs `mass`",
        ),
        (
            "objects:\n  - { from: soup_box, position: [0.6] }\n",
            "position needs",
        ),
        (
            "objects:\n  - { from: soup_box, reflectivity: 1.5, position: [0.6, 0] }\n",
            "reflectivity",
        ),
        (
            "objects:\n  - { name: b, shape: { }, mass: 1, friction: 0.5, reflectivity: 0.5, position: [0.6, 0] }\n",
            "a shape needs one of",
        ),
        (
            "objects:\n  - { from: soup_box, position: [0.6, 0] }\n  - { from: soup_box, position: [0.7, 0.2] }\n",
            "two objects are named",
        ),
        ("generate: { count: 80, seed: 1 }\n", "cannot place 80"),
        (
            "robot: { arm_q: [0, 2.5, 0, 0, 0, 0, 0] }\n",
            "joint 2 at 2.5 rad is outside",
        ),
        ("robot: { tilt: 1.6 }\n", "robot.pan/tilt"),
        ("camera: { frame_period: 0.0 }\n", "frame_period"),
    ];
    for (yaml, expected) in cases {
        let msg = Scene::from_yaml(yaml, "s.yaml").unwrap_err().to_string();
        assert!(msg.contains(expected), "for {yaml:?}: {msg}");
    }
}

#[test]
fn unusable_camera_and_table_numbers_are_refused_with_file_and_field() {
    let cases = [
        (
            "camera: { reference_reflectivity: 0 }\n",
            "camera.reference_reflectivity",
        ),
        (
            "camera: { reference_reflectivity: .nan }\n",
            "camera.reference_reflectivity",
        ),
        ("camera: { range_bias: .nan }\n", "camera.range_bias"),
        ("camera: { range_bias: .inf }\n", "camera.range_bias"),
        (
            "camera: { max_incidence_deg: 95 }\n",
            "camera.max_incidence_deg",
        ),
        (
            "camera: { max_incidence_deg: -5 }\n",
            "camera.max_incidence_deg",
        ),
        (
            "camera: { max_incidence_deg: .nan }\n",
            "camera.max_incidence_deg",
        ),
        ("camera: { range_sigma: .nan }\n", "camera.range_sigma"),
        (
            "camera: { min_relative_amplitude: .nan }\n",
            "camera.min_relative_amplitude",
        ),
        (
            "camera: { confidence_scale: .nan }\n",
            "camera.confidence_scale",
        ),
        (
            "camera: { unit_range_bias: [0.01, 0.005] }\n",
            "camera.unit_range_bias",
        ),
        (
            "camera: { frame_range_bias_sigma: -1 }\n",
            "camera.frame_range_bias_sigma",
        ),
        ("camera: { frame_period: .nan }\n", "camera.frame_period"),
        ("table: { center: [.nan, 0] }\n", "table.center"),
        ("table: { center: [0.7, .inf] }\n", "table.center"),
        ("table: { thickness: .inf }\n", "table.thickness"),
        ("table: { thickness: 0 }\n", "table.thickness"),
        ("table: { friction: .nan }\n", "table.friction"),
        ("table: { reflectivity: .nan }\n", "table.reflectivity"),
        ("table: { height: .inf }\n", "table.height"),
    ];
    for (yaml, field) in cases {
        let err = Scene::from_yaml(yaml, "bad.yaml").expect_err(yaml);
        assert!(
            matches!(&err, rosie_sim::SimError::SceneInvalid { file, place, .. }
                if file == "bad.yaml" && place == field),
            "for {yaml:?}: {err}"
        );
    }
}

#[test]
fn a_missing_file_is_an_error_with_its_path() {
    let err = Scene::load(std::path::Path::new("/nonexistent/scene.yaml")).unwrap_err();
    assert!(err.to_string().contains("/nonexistent/scene.yaml"));
}

#[test]
fn generated_objects_never_take_a_named_objects_name() {
    for seed in 0..20 {
        let yaml = format!(
            "objects:\n  - {{ from: soup_box, position: [0.62, -0.05] }}\ngenerate: {{ count: 14, seed: {seed}, clutter: true, region: [0.42, -0.55, 1.1, 0.55] }}\n"
        );
        let scene =
            Scene::from_yaml(&yaml, "gen.yaml").unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        assert_eq!(scene.bodies[0].name, "soup_box");
        assert_eq!(scene.bodies.len(), 15);
    }
}

#[test]
fn the_shipped_example_scenes_load() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "yaml") {
            let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
            // Every scene but the bare table's has something on it.
            let bare = path.file_stem().is_some_and(|s| s == "empty");
            assert_eq!(scene.bodies.is_empty(), bare, "{}", path.display());
            n += 1;
        }
    }
    assert!(n >= 2);
}

#[test]
fn the_default_camera_mount_is_off_by_a_degree_or_two_and_none_is_ideal() {
    use rosie_sim::CalibrationError;
    let angle = |e: &CalibrationError| e.as_calibration().camera.rotation.angle().to_degrees();
    let default = angle(&CalibrationError::default());
    assert!(
        (1.0..=1.5).contains(&default),
        "default mount error {default} deg"
    );
    assert_eq!(angle(&CalibrationError::none()), 0.0);
    // What the robot sees: the believed camera is off the true one by the mount error, the
    // scene's as written without variation, the trial's own (0.5 to 2 deg) with it.
    let off = |scene: &Scene| {
        let sim = rosie_sim::Simulation::new(scene, 1);
        let believed = sim
            .frames()
            .in_world(rosie_drivers::frames::FrameId::Camera)
            .unwrap();
        let truth = sim.world().true_camera_in_world();
        let off = believed.rotation.angle_to(&truth.rotation).to_degrees();
        (off, sim.trial().camera_mount_deg)
    };
    let mut scene = Scene::single("soup_box").unwrap();
    let (varied, drawn) = off(&scene);
    assert!(
        (0.5..=2.0).contains(&varied),
        "believed camera {varied} deg off"
    );
    assert!(
        (varied - drawn).abs() < 1e-6,
        "{varied} deg off, {drawn} drawn"
    );
    scene.variation = rosie_sim::Variation::none();
    let (nominal, _) = off(&scene);
    assert!(
        (nominal - default).abs() < 1e-6,
        "believed camera {nominal} deg off"
    );
}

#[test]
fn scenes_read_the_same_yaml_as_trees_anchors_merge_keys_and_duplicate_keys() {
    let yaml = "objects:\n  - &can { from: soup_box, position: [0.6, 0.0] }\n  - { <<: *can, name: second_box, position: [0.6, 0.2] }\n";
    let scene = Scene::from_yaml(yaml, "s.yaml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.bodies.len(), 2);
    let yaml = "objects:\n  - { from: soup_box, position: [0.6, 0.0], position: [0.5, 0.0] }\n";
    let msg = Scene::from_yaml(yaml, "s.yaml").unwrap_err().to_string();
    assert!(
        msg.starts_with("s.yaml:2:45: duplicate key `position`"),
        "{msg}"
    );
}
