# The seed paper's Fig. 4: the robot looks at a cup on the table.
objects:
  - { from: white_porcelain_cup, position: [0.62, -0.05], yaw_deg: 30 }
