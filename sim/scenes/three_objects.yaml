# Three Table-I objects spread over the front of the table: a small table to clear.
objects:
  - { from: soup_box, position: [0.55, -0.12], yaw_deg: 10 }
  - { from: can_of_peas, position: [0.62, 0.02] }
  - { from: peppermint_tea_box, position: [0.70, -0.15], yaw_deg: 80 }
