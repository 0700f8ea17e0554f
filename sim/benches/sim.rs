//! The simulator's speed targets (issue 3): one camera frame of a 15-object scene, one 2 ms step
//! with the hand in contact, and a scripted 60 s approach-and-grasp mission (target: under 3 s of
//! CPU, 20x real time). Figures go in BENCHMARKS.md.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use rosie_sim::script::{PinchParams, PinchPhase, PinchScript, plan_top_pinch};
use rosie_sim::{Scene, Simulation};

/// The soup box to grasp, and the other 14 Table-I objects cluttered around it on the table.
fn fifteen_objects() -> Scene {
    let yaml = "
objects:
  - { from: soup_box, position: [0.62, -0.05] }
generate:
  from: [tape_roll, white_porcelain_cup, blue_porcelain_cup, coffee_filters_small, paper_towel,
         coffee_filters_big, assam_tea_box, can_of_peas, green_teapot, peppermint_tea_box,
         shower_gel, iced_tea, cookies, paper_cup]
  count: 14
  seed: 5
  clutter: true
  region: [0.42, -0.55, 1.1, 0.55]
";
    Scene::from_yaml(yaml, "bench-15.yaml").expect("bench scene")
}

/// The soup box to grasp and 9 other Table-I objects cluttered around it: the issue-11 speed
/// target's table (10 objects).
fn ten_objects() -> Scene {
    Scene::from_yaml(include_str!("ten_objects.yaml"), "ten_objects.yaml").expect("bench scene")
}

/// Run the scripted mission: look (two frames), approach, descend, pinch, lift, hold, until
/// 60 s of virtual time, with a frame after the lift and one at the end. Returns whether the
/// box is still in the hand.
fn mission(scene: &Scene) -> bool {
    let sim = Simulation::new(scene, 11);
    let mut w = sim.world();
    black_box(w.capture());
    black_box(w.capture());
    let params = PinchParams {
        hold: 40.0,
        ..Default::default()
    };
    let plan = plan_top_pinch(&w, "soup_box", &params).expect("reachable");
    let mut script = PinchScript::new(plan, params);
    let mut looked_after_lift = false;
    while w.time < Duration::from_secs(60) {
        script.tick(&mut w);
        w.step();
        if script.phase == PinchPhase::Hold && !looked_after_lift {
            black_box(w.capture());
            looked_after_lift = true;
        }
    }
    black_box(w.capture());
    w.body("soup_box").is_some_and(|b| b.is_held())
}

fn benches(c: &mut Criterion) {
    let scene = fifteen_objects();

    let sim = Simulation::new(&scene, 1);
    c.bench_function("camera frame, 15-object scene (176x144 rays)", |b| {
        let mut w = sim.world();
        b.iter(|| black_box(w.capture()))
    });

    // The same frame with the camera's noise and artefacts off: the central rays alone, what a
    // frame cost before the footprints and multipath (the ratio is their price).
    let mut ideal = scene.clone();
    ideal.camera.noise = false;
    let sim_ideal = Simulation::new(&ideal, 1);
    c.bench_function(
        "camera frame, 15-object scene, noise off (central rays only)",
        |b| {
            let mut w = sim_ideal.world();
            b.iter(|| black_box(w.capture()))
        },
    );

    // Bring the hand into a pinch on the box, then time steps while it holds.
    let sim = Simulation::new(&scene, 2);
    let plan = plan_top_pinch(&sim.world(), "soup_box", &PinchParams::default()).unwrap();
    let mut script = PinchScript::new(
        plan,
        PinchParams {
            hold: 1e9,
            ..Default::default()
        },
    );
    {
        let mut w = sim.world();
        while script.phase != PinchPhase::Hold {
            script.tick(&mut w);
            w.step();
        }
        assert!(
            w.body("soup_box").unwrap().is_held(),
            "the bench must step a hand in contact"
        );
        assert!(w.contacts.len() >= 3);
    }
    c.bench_function("one 2 ms step, hand holding an object", |b| {
        let mut w = sim.world();
        b.iter(|| {
            script.tick(&mut w);
            w.step();
        })
    });

    let mut group = c.benchmark_group("mission");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(20));
    let ten = ten_objects();
    group.bench_function(
        "scripted 60 s approach-and-grasp, 10 objects, 4 frames",
        |b| {
            b.iter(|| {
                assert!(
                    black_box(mission(&ten)),
                    "the mission must end with the box held"
                )
            })
        },
    );
    group.bench_function(
        "scripted 60 s approach-and-grasp, 15 objects, 4 frames",
        |b| {
            b.iter(|| {
                assert!(
                    black_box(mission(&scene)),
                    "the mission must end with the box held"
                )
            })
        },
    );
    group.finish();
}

criterion_group!(sim_benches, benches);
criterion_main!(sim_benches);
