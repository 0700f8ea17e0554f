# The issue-11 speed target's table: the soup box to grasp and 9 other Table-I objects
# cluttered around it (10 objects). Read by `sim/benches/sim.rs` and
# `sim/examples/mission_timing.rs`, so the bench and the example time the same scene.
objects:
  - { from: soup_box, position: [0.62, -0.05] }
generate:
  from: [tape_roll, white_porcelain_cup, coffee_filters_small, paper_towel, assam_tea_box,
         can_of_peas, peppermint_tea_box, cookies, paper_cup]
  count: 9
  seed: 5
  clutter: true
  region: [0.42, -0.55, 1.1, 0.55]
