//! Issue 13's goal benchmark, a shorter run held to the figures: seeded hand goals
//! palm-down and sideways, some beside a known obstacle, one after another from the folded
//! start, noise and calibration error on (`examples/reach_benchmark.rs` runs 100 per seed and
//! prints what it measures).

#[path = "../examples/support/arm_rig.rs"]
mod arm_rig;
#[path = "../examples/support/draw.rs"]
mod draw;
#[path = "../examples/support/goal_run.rs"]
mod goal_run;

use goal_run::RunOptions;

#[test]
fn goals_the_preview_calls_reachable_are_reached_and_nothing_enters_an_obstacle_or_the_table() {
    let s = goal_run::run(&RunOptions {
        goals: 40,
        seed: 3,
        ..RunOptions::default()
    })
    .unwrap();
    println!("{s:?}");
    // The preview is not so cautious that it calls everything unreachable: about half of the
    // draw is (the hand alone cuts the table at a third of the goals).
    assert!(
        s.reachable >= 15,
        "only {} of 40 called reachable",
        s.reachable
    );
    assert!(
        s.arrived * 100 >= 95 * s.reachable,
        "{} of {} reached; missed {:?}",
        s.arrived,
        s.reachable,
        s.missed
    );
    assert!(
        s.deepest <= 0.0,
        "a part of the body went {:.1} mm into the obstacle or the table",
        s.deepest * 1e3
    );
}
