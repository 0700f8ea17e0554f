//! Perception on one simulated 176 x 144 SR4000 frame (issue 4): 6 and 12 Table-I objects in
//! 1-4 cm clutter, every pixel used (no downsampling), one thread. Figures go in BENCHMARKS.md.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use rosie_drivers::frames::FrameId;
use rosie_sim::{Scene, Simulation};
use rosie_skills::perception::{PerceptionConfig, perceive};

fn frame(count: usize) -> (rosie_drivers::RangeFrame, nalgebra::Isometry3<f64>, usize) {
    let yaml = format!("generate: {{ count: {count}, seed: 7, clutter: true }}\n");
    let scene = Scene::from_yaml(&yaml, "bench.yaml").expect("bench scene");
    let sim = Simulation::new(&scene, 1);
    let mut w = sim.world();
    let f = w.capture();
    let pose = w
        .believed_frames()
        .frame_in(FrameId::Camera, FrameId::RobotBase)
        .expect("camera");
    (f, pose, count)
}

fn benches(c: &mut Criterion) {
    let config = PerceptionConfig::default();
    for count in [6, 12] {
        let (f, pose, n) = frame(count);
        let found = perceive(&f, &pose, &config)
            .expect("perception")
            .objects
            .len();
        eprintln!("perception bench: {n} objects placed, {found} clusters found");
        c.bench_function(&format!("perceive 176x144 frame, {n} objects"), |b| {
            b.iter(|| perceive(black_box(&f), &pose, &config).expect("perception"))
        });
    }
}

criterion_group!(group, benches);
criterion_main!(group);
