# The transport task of the seed paper's Fig. 12: a box to carry from the robot's right past two
# tall objects to the left of the table (trees/transport.yaml's `hint` and `place`).
objects:
  - { name: target, from: soup_box, position: [0.55, -0.16], yaw_deg: 20 }
  - { name: first_obstacle, from: assam_tea_box, position: [0.58, 0.02] }
  - { name: second_obstacle, from: coffee_filters_big, position: [0.70, 0.06] }
