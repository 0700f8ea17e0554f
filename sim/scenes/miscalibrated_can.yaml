# A can seen through a camera mount that is off by 2 degrees in roll and pitch, run exactly as
# written (`variation: none`): perception places the can a few centimetres from where it is, the
# fingers meet it on the way in, and the mission backs off and plans around the touch.
objects:
  - { from: can_of_peas, position: [0.62, -0.05], yaw_deg: 30 }
robot: { calibration_error: { camera_rpy_deg: [2.0, -2.0, 0.0] } }
variation: none
