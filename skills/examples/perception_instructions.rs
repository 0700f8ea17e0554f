//! The perception's cost in instructions, which the shared machine's timing noise (up to 40 %
//! between runs) does not move: five `perceive` calls on the 12-object bench frame of
//! `benches/perception.rs`, rendered in-process, for callgrind to count (BENCHMARKS.md,
//! "Perception in clutter (issue 12)"):
//!
//! ```sh
//! cargo build --release -p rosie-skills --example perception_instructions
//! valgrind --tool=callgrind --toggle-collect='*perceive_cloud*' \
//!   target/release/examples/perception_instructions
//! ```
//!
//! Divide the "Collected" count by five. The program uses only `perceive` and
//! `PerceptionConfig::default()`, so the same file copied into an older checkout counts that
//! pipeline on the same frame.

use rosie_drivers::frames::FrameId;
use rosie_sim::{Scene, Simulation};
use rosie_skills::perception::{PerceptionConfig, perceive};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scene = Scene::from_yaml(
        "generate: { count: 12, seed: 7, clutter: true }\n",
        "bench.yaml",
    )?;
    let sim = Simulation::new(&scene, 1);
    let mut world = sim.world();
    let frame = world.capture();
    let camera = world
        .believed_frames()
        .frame_in(FrameId::Camera, FrameId::RobotBase)
        .map_err(|e| format!("camera frame: {e:?}"))?;
    let config = PerceptionConfig::default();
    for _ in 0..5 {
        std::hint::black_box(perceive(&frame, &camera, &config)?);
    }
    Ok(())
}
