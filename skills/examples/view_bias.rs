//! How far a perceived object's Gaussian mean sits from the object's true centre, along the
//! camera's horizontal line of sight and across it, for each Table-I object: the measurement
//! behind `ObjectGaussian::resting_on` and `perception::ViewExtent` (the mean pulled toward the
//! camera, the middle of the seen extent not).
//!
//! `cargo run --release -p rosie-skills --example view_bias`: six placements of each object
//! alone on the table, x 0.52-0.60 m, y -0.20-0.00 m, yaws 47 degrees apart, seeds 100-105, every
//! noise and error model on. Negative "along" is toward the camera.

use nalgebra::Vector3;
use rosie_drivers::frames::FrameId;
use rosie_sim::{Scene, Simulation};
use rosie_skills::perception::{PerceptionConfig, perceive};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!(
        "{:22} {:>14} {:>14} {:>16}",
        "object", "mean along mm", "mean across mm", "extent along mm"
    );
    for name in rosie_sim::library::names() {
        let (mut mean_along, mut mean_across, mut extent_along, mut n) = (0.0, 0.0, 0.0, 0.0);
        for k in 0..6u64 {
            let (x, y, yaw) = (
                0.52 + 0.04 * (k % 3) as f64,
                -0.2 + 0.04 * k as f64,
                47.0 * k as f64,
            );
            let scene = Scene::from_yaml(
                &format!(
                    "objects:\n  - {{ from: {name}, position: [{x}, {y}], yaw_deg: {yaw} }}\n"
                ),
                "view_bias",
            )?;
            let sim = Simulation::new(&scene, 100 + k);
            let (frame, camera, truth) = {
                let mut w = sim.world();
                let frame = w.capture();
                let camera = w
                    .believed_frames()
                    .frame_in(FrameId::Camera, FrameId::RobotBase)
                    .map_err(|e| format!("camera frame: {e:?}"))?;
                let truth = w.body(name).ok_or("no such body")?.centre_of_mass;
                (frame, camera, truth)
            };
            let Ok(seen) = perceive(&frame, &camera, &PerceptionConfig::default()) else {
                continue;
            };
            let Some(g) = seen.objects.iter().max_by_key(|g| g.count) else {
                continue;
            };
            let view = (truth - camera.translation.vector).xy().normalize();
            let across = Vector3::new(-view.y, view.x, 0.0);
            let d = g.mean - truth;
            mean_along += d.xy().dot(&view);
            mean_across += d.dot(&across);
            if let Some(e) = &g.extent {
                extent_along += (e.centre_at(truth.z) - truth).xy().dot(&view);
            }
            n += 1.0;
        }
        println!(
            "{name:22} {:>+14.1} {:>+14.1} {:>+16.1}",
            1e3 * mean_along / n,
            1e3 * mean_across / n,
            1e3 * extent_along / n
        );
    }
    Ok(())
}
