//! The goal benchmark of issue 13: seeded hand goals across the grasp region, palm down and
//! palm sideways, some beside a known spherical obstacle, run one after another as a mission
//! runs them, on the simulator with its noise and calibration error on.
//!
//! ```sh
//! cargo run --release -p rosie-skills --example reach_benchmark -- [--goals N] [--seed S]
//!     [--start folded|ready] [--verbose] [--try-unreachable] [--braking DELAY_MS DECELERATION]
//! ```
//!
//! `--try-unreachable` also runs the plain field on the goals the preview refuses (the hand
//! alone clear at the goal) and counts those it arrives at anyway; `TRACE=K` prints goal K's
//! progress every 100 ms (`TRACE_MS` to change that); `--braking 0 1e9` runs the controller with
//! braking that does nothing (no delay, a deceleration too large to stretch anything).
//!
//! For each goal the preview (`MotionPreview`) is asked from the arm's measured joints; a goal
//! it calls reachable is pursued (`Pursuit`: handed to the controller exactly as previewed,
//! previewed again where it stalls or overruns) for up to 12 s of arm time. Counted: goals the preview calls reachable and those of them the arm arrived at
//! within 5 mm and 2 degrees (the hand as the robot measures it: forward kinematics of the
//! measured joints on the believed model; the true hand's error, which adds the arm base's
//! calibration error, is reported beside it), the time to arrive, and the deepest any part of
//! the robot's true body (the simulator's own shapes, posed on the true model) went into the
//! known obstacle or the table over the whole run.
//!
//! Goals (a seeded draw, the same for a seed): hand position x 0.45-0.85 m, y -0.35-0.35 m in
//! the world, the palm 0.05-0.35 m above the table top; half palm-down (palm z down, turned
//! -90..90 degrees about the vertical), half palm-sideways (palm z horizontal, pointing -35..35
//! degrees from +x); 28 in 100 beside a sphere of radius 5-10 cm whose surface is 4-10 cm from
//! the palm centre, horizontally, its centre no lower than its radius above the table.

#[path = "support/arm_rig.rs"]
mod arm_rig;
#[path = "support/draw.rs"]
mod draw;
#[path = "support/goal_run.rs"]
mod goal_run;

use std::time::Duration;

use goal_run::{RunOptions, percentile};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut n = 100;
    let mut seed = 1;
    let mut ready = false;
    let mut verbose = false;
    let mut try_unreachable = false;
    let mut braking = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--goals" => n = args.next().ok_or("--goals N")?.parse()?,
            "--seed" => seed = args.next().ok_or("--seed S")?.parse()?,
            "--start" => {
                ready = match args.next().as_deref() {
                    Some("ready") => true,
                    Some("folded") => false,
                    _ => return Err("--start folded|ready".into()),
                }
            }
            "--verbose" => verbose = true,
            "--try-unreachable" => try_unreachable = true,
            "--braking" => {
                let ms: u64 = args
                    .next()
                    .ok_or("--braking DELAY_MS DECELERATION")?
                    .parse()?;
                let a: f64 = args
                    .next()
                    .ok_or("--braking DELAY_MS DECELERATION")?
                    .parse()?;
                braking = Some((Duration::from_millis(ms), a));
            }
            other => return Err(format!("unknown argument {other}").into()),
        }
    }
    let trace: Option<usize> = std::env::var("TRACE").ok().and_then(|v| v.parse().ok());
    let mut s = goal_run::run(&RunOptions {
        goals: n,
        seed,
        ready,
        verbose,
        try_unreachable,
        trace,
        braking,
    })?;
    let rate = |a: usize, b: usize| 100.0 * a as f64 / b.max(1) as f64;
    println!(
        "seed {seed}, start {}: {n} goals ({} beside an obstacle); the preview calls {} reachable; arrived at {} of them ({:.1} %)",
        if ready { "ready" } else { "folded" },
        s.near,
        s.reachable,
        s.arrived,
        rate(s.arrived, s.reachable)
    );
    println!("re-previews after a stall: {}", s.replans);
    println!(
        "unreachable: {:?} ({} with the hand alone at the goal inside the table or the obstacle); missed: {:?}",
        s.shortfalls, s.hand_infeasible, s.missed
    );
    if try_unreachable {
        println!(
            "of the {} called unreachable with the hand clear at the goal, the plain field arrived at {}",
            s.unreachable_tried, s.unreachable_arrived
        );
    }
    // (`percentile` sorts in place: the second quantile of a list reads it sorted.)
    println!(
        "time to arrive: median {:.2} s, p90 {:.2} s; error median {:.2} mm, p90 {:.2} mm (true hand: median {:.2} mm, p90 {:.2} mm)",
        percentile(&mut s.times, 0.5),
        percentile(&mut s.times, 0.9),
        percentile(&mut s.errors, 0.5),
        percentile(&mut s.errors, 0.9),
        percentile(&mut s.true_errors, 0.5),
        percentile(&mut s.true_errors, 0.9),
    );
    println!(
        "deepest penetration of the true body into the obstacle or the table: {:.1} mm ({})",
        s.deepest * 1e3,
        if s.deepest > 0.0 { "ENTERED" } else { "none" }
    );
    println!(
        "preview wall time: median {:.1} ms, p90 {:.1} ms, max {:.1} ms",
        percentile(&mut s.preview_ms, 0.5),
        percentile(&mut s.preview_ms, 0.9),
        percentile(&mut s.preview_ms, 1.0)
    );
    Ok(())
}
