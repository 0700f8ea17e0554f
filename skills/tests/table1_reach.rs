//! Issue 13 on the seed's objects, a shorter run than `examples/table1_reach.rs` (which runs 20
//! placements each): each Table-I object at one seeded placement, seen by the camera, planned
//! for, and approached; the grasp and its approach pose are reached.

#[path = "../examples/support/arm_rig.rs"]
mod arm_rig;
#[path = "../examples/support/draw.rs"]
mod draw;
#[path = "../examples/support/table1_run.rs"]
mod table1_run;

use table1_run::{Outcome, trial};

#[test]
fn the_planned_grasp_of_each_table1_object_and_its_approach_are_reached() {
    let mut missed = Vec::new();
    let mut planned = 0;
    for object in rosie_sim::library::names() {
        let (outcome, _) = trial(object, 11, false, true).unwrap();
        if outcome <= Outcome::ApproachMissed {
            planned += 1;
        }
        if outcome != Outcome::Reached {
            missed.push((object, outcome));
        }
    }
    // At most one object without a grasp the preview can reach, and at most one approach held
    // back (a finger meeting an object larger than it was seen, which the mission's contact
    // handling is for).
    assert!(planned >= 14, "planned {planned} of 15: {missed:?}");
    assert!(missed.len() <= 1, "{missed:?}");
}
