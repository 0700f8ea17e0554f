# An object no library describes: a dense, slippery block written in place (1.2 kg of steel-like
# mass in a 6 x 6 x 10 cm box with a low friction). A 10 N pinch carries at most 2 x 0.35 x 10 N
# = 7 N of its 11.8 N weight, so the first lift slips, and the mission pinches again harder.
objects:
  - name: block
    shape: { box: { size: [0.06, 0.06, 0.10] } }
    mass: 1.2
    friction: 0.35
    reflectivity: 0.6
    position: [0.60, -0.05]
    yaw_deg: 15
