//! One seed, one run: the same seed gives identical camera frames and identical arm and object
//! trajectories, step for step; another seed gives other noise.

use rosie_drivers::RangeFrame;
use rosie_sim::script::{PinchParams, PinchPhase, PinchScript, plan_top_pinch};
use rosie_sim::{Scene, Simulation};

struct Run {
    frames: Vec<RangeFrame>,
    arm: Vec<[f64; 7]>,
    torques: Vec<[[f64; 3]; 4]>,
    object: Vec<[f64; 3]>,
}

/// A cluttered scene, a frame before and after, and a scripted pinch on the soup box.
fn run(seed: u64) -> Run {
    run_reading_the_arm(seed, 0)
}

/// [`run`], reading the arm `extra_reads` more times every step.
fn run_reading_the_arm(seed: u64, extra_reads: usize) -> Run {
    let yaml = "objects:
  - { from: soup_box, position: [0.62, -0.05] }
generate: { count: 4, seed: 21, clutter: true }
";
    let scene = Scene::from_yaml(yaml, "clutter.yaml").unwrap();
    let sim = Simulation::new(&scene, seed);
    let mut frames = vec![sim.world().capture()];
    let plan = plan_top_pinch(&sim.world(), "soup_box", &PinchParams::default()).unwrap();
    let mut script = PinchScript::new(
        plan,
        PinchParams {
            hold: 1.0,
            ..Default::default()
        },
    );
    let (mut arm, mut torques, mut object) = (vec![], vec![], vec![]);
    let mut w = sim.world();
    while script.phase != PinchPhase::Done {
        script.tick(&mut w);
        w.step();
        for _ in 0..extra_reads {
            std::hint::black_box(w.arm_state());
        }
        arm.push(w.arm_state().q.into());
        torques.push(w.hand.torques_sensed);
        object.push(w.body("soup_box").unwrap().pose.translation.vector.into());
    }
    frames.push(w.capture());
    Run {
        frames,
        arm,
        torques,
        object,
    }
}

#[test]
fn the_same_seed_gives_identical_frames_and_trajectories() {
    let (a, b) = (run(42), run(42));
    assert_eq!(a.frames.len(), b.frames.len());
    for (fa, fb) in a.frames.iter().zip(&b.frames) {
        // Bit for bit, NaNs included.
        let bits = |f: &RangeFrame| {
            f.points
                .iter()
                .flat_map(|p| p.map(f32::to_bits))
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(fa), bits(fb));
        assert_eq!(fa.amplitude, fb.amplitude);
        assert_eq!(fa.confidence, fb.confidence);
    }
    assert_eq!(a.arm.len(), b.arm.len(), "same number of steps");
    assert_eq!(a.arm, b.arm, "arm trajectories differ");
    assert_eq!(a.torques, b.torques, "finger torque streams differ");
    assert_eq!(a.object, b.object, "object trajectories differ");
}

#[test]
fn another_seed_gives_other_noise_on_the_same_world() {
    let (a, b) = (run(1), run(2));
    assert_ne!(
        a.frames[0].points, b.frames[0].points,
        "camera noise ignores the seed"
    );
    assert_ne!(a.torques, b.torques, "sensor noise ignores the seed");
    // The world itself (scene, script, physics) does not depend on the noise seed.
    assert!(
        a.frames[0]
            .valid_count()
            .abs_diff(b.frames[0].valid_count())
            < 200
    );
}

#[test]
fn reading_the_arm_more_often_leaves_the_finger_torques_bit_identical() {
    let (a, b) = (run_reading_the_arm(42, 0), run_reading_the_arm(42, 5));
    assert!(
        a.torques.iter().flatten().flatten().any(|t| *t != 0.0),
        "the hand saw no torque"
    );
    let bits = |r: &Run| {
        r.torques
            .iter()
            .flat_map(|f| f.iter().flatten().map(|t| t.to_bits()))
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&a), bits(&b), "arm reads shifted the hand's noise");
    assert_eq!(a.arm, b.arm);
    assert_eq!(a.frames[1].points.len(), b.frames[1].points.len());
}

#[test]
fn reading_the_arm_is_pure_within_a_step() {
    let scene = Scene::from_yaml("objects: []\n", "empty.yaml").unwrap();
    let sim = Simulation::new(&scene, 3);
    sim.step();
    let w = sim.world();
    let first = w.arm_state();
    assert_eq!(first, w.arm_state(), "a second read saw other noise");
    assert!(
        first.torque_external.iter().any(|t| *t != 0.0),
        "the reading carries noise"
    );
}
