//! The bench's scripted 60 s approach-and-grasp on a 10-object table (no camera frames), timed
//! once, for side-by-side runs of two builds of the simulator on the same machine at the same
//! time (BENCHMARKS.md, "Simulator"). The criterion bench (`sim/benches/sim.rs`) is the figure
//! of record; this is the same work in a program that can be built at an older commit.
//!
//! ```sh
//! cargo run --release -p rosie-sim --example mission_timing -- 60
//! ```

use std::time::{Duration, Instant};

use rosie_sim::script::{PinchParams, PinchScript, plan_top_pinch};
use rosie_sim::{Scene, Simulation};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // The bench's scene (`sim/benches/sim.rs`), so the two time the same table.
    let scene = Scene::from_yaml(
        include_str!("../benches/ten_objects.yaml"),
        "ten_objects.yaml",
    )?;
    let seconds: u64 = match std::env::args().nth(1) {
        Some(s) => s.parse()?,
        None => 60,
    };
    let sim = Simulation::new(&scene, 11);
    let mut w = sim.world();
    let params = PinchParams {
        hold: 40.0,
        ..Default::default()
    };
    let plan = plan_top_pinch(&w, "soup_box", &params)?;
    let mut script = PinchScript::new(plan, params);
    let start = Instant::now();
    while w.time < Duration::from_secs(seconds) {
        script.tick(&mut w);
        w.step();
    }
    let cpu = start.elapsed().as_secs_f64();
    let held = w.body("soup_box").is_some_and(|b| b.is_held());
    println!(
        "{seconds} s simulated in {cpu:.2} s ({:.0}x real time), box held: {held}",
        seconds as f64 / cpu
    );
    Ok(())
}
