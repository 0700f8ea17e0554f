//! Issue 13's second figure: for each Table-I object at seeded placements, the grasp the planner
//! chooses from what the camera saw, and its approach pose, reached by the controller.
//!
//! ```sh
//! cargo run --release -p rosie-skills --example table1_reach -- [--placements N] [--seed S]
//!     [--object NAME] [--bare] [--verbose]
//! ```
//!
//! Each trial: the object alone on the table at a seeded place and turn (x 0.50-0.72 m, y -0.25
//! to 0.10 m, any yaw; the simulator's own variation, noise and calibration error on), the arm
//! folded beside the table as missions start; one camera frame; `perceive` with its defaults;
//! the target the largest Gaussian; the planner with the preview-based reachability
//! ([`ArmReachability`], the table and the other Gaussians as obstacles); then the chosen
//! approach on the simulated arm: the approach pose, then the grasp pose, each within 12 s.
//! Counted as reached when the hand (as the robot measures it) ends within 5 mm and 2 degrees
//! of each. The object is physically there: a finger that touches it on the way holds the hand
//! back, and that counts as a miss; with `--bare` the legs run on the same robot with the table
//! bare, which measures the controller's reach alone.

#[path = "support/arm_rig.rs"]
mod arm_rig;
#[path = "support/draw.rs"]
mod draw;
#[path = "support/table1_run.rs"]
mod table1_run;

use table1_run::{Outcome, trial};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (mut placements, mut first, mut verbose) = (20u64, 1u64, false);
    let mut only: Option<String> = None;
    let mut with_object = true;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--placements" => placements = args.next().ok_or("--placements N")?.parse()?,
            "--seed" => first = args.next().ok_or("--seed S")?.parse()?,
            "--verbose" => verbose = true,
            "--bare" => with_object = false,
            "--object" => only = Some(args.next().ok_or("--object NAME")?),
            other => return Err(format!("unknown argument {other}").into()),
        }
    }
    let mut total = std::collections::BTreeMap::<Outcome, usize>::new();
    let (mut tops, mut sides) = (0, 0);
    for object in rosie_sim::library::names() {
        if only.as_deref().is_some_and(|o| o != object) {
            continue;
        }
        let mut counts = std::collections::BTreeMap::<Outcome, usize>::new();
        for seed in first..first + placements {
            let (o, top) = trial(object, seed, verbose, with_object)?;
            *counts.entry(o).or_default() += 1;
            *total.entry(o).or_default() += 1;
            match top {
                Some(true) => tops += 1,
                Some(false) => sides += 1,
                None => {}
            }
        }
        println!("{object:22} {counts:?}");
    }
    let planned: usize = total
        .iter()
        .filter(|(o, _)| **o <= Outcome::ApproachMissed)
        .map(|(_, n)| n)
        .sum();
    let reached = total.get(&Outcome::Reached).copied().unwrap_or(0);
    println!(
        "all: {total:?}; grasps planned {planned} ({tops} top, {sides} side), both legs reached {reached} ({:.1} %)",
        100.0 * reached as f64 / planned.max(1) as f64
    );
    Ok(())
}
