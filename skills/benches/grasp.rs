//! The grasp pose optimiser (issue 4) with 0, 5 and 20 relevant obstacles around a target, in
//! the paper's search (first local minimum) and the global one. Figures go in BENCHMARKS.md.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Matrix3, Vector3};
use rosie_drivers::frames::FrameId;
use rosie_skills::grasp::{AnyPose, GraspConfig, GraspPlanner, SearchMode};
use rosie_skills::perception::ObjectGaussian;

fn gaussian(x: f64, y: f64, sd: [f64; 3], height: f64) -> ObjectGaussian {
    ObjectGaussian {
        mean: Vector3::new(x, y, 0.75 + height / 2.0),
        covariance: Matrix3::from_diagonal(&Vector3::from(sd).map(|s| s * s)),
        count: 400,
        frame: FrameId::RobotBase,
        touches_border: false,
        occluded: false,
        visible_fraction: 1.0,
        extent: None,
    }
}

fn benches(c: &mut Criterion) {
    let target = gaussian(0.62, 0.0, [0.03, 0.02, 0.04], 0.14);
    // Obstacles on rings 14-40 cm out, as tall as the target, so all pass (10)-(11).
    let obstacles: Vec<ObjectGaussian> = (0..20)
        .map(|k| {
            let a = k as f64 * 2.4;
            let r = 0.14 + 0.013 * k as f64;
            gaussian(0.62 + r * a.cos(), r * a.sin(), [0.02, 0.02, 0.04], 0.14)
        })
        .collect();
    for mode in [SearchMode::FirstLocalMinimum, SearchMode::Global] {
        let planner = GraspPlanner::new(GraspConfig {
            mode,
            ..Default::default()
        });
        for n in [0, 5, 20] {
            let obs = &obstacles[..n];
            let plan = planner
                .plan(&target, obs, &[], 0.75, &AnyPose)
                .expect("plan");
            eprintln!(
                "grasp bench {mode:?}: {n} obstacles, {} relevant, {} evaluations",
                plan.relevant_obstacles.len(),
                plan.evaluations
            );
            c.bench_function(&format!("grasp {mode:?}, {n} obstacles"), |b| {
                b.iter(|| {
                    planner
                        .plan(black_box(&target), obs, &[], 0.75, &AnyPose)
                        .expect("plan")
                })
            });
        }
    }
}

criterion_group!(group, benches);
criterion_main!(group);
