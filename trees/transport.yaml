# Carry an object past obstacles to a place (seed paper, section VII-C, Fig. 12: "grasping an
# object and ordering the robot to drop it in a position where it would likely collide with
# obstacles on the way"). The other objects the look found are the carry's obstacles: the vector
# field keeps the arm and the hand clear of them.
#
#   cargo run --release -- run trees/transport.yaml --scene sim/scenes/transport.yaml
#
# Choices:
# - The object to carry is the one nearest `hint` (robot base frame, m), so a mission names it by
#   where it stands, not by what it is.
# - The lift is 25 cm, higher than a pick's 15 cm: the carried object hangs below the fingers, and
#   the field keeps only the hand clear of the obstacles, not what it holds.
# - `place` is where the palm lets go, over the far side of the obstacles.
include: [grasping.yaml]
main: transport
trees:
  transport:
    description: Pick the object nearest `hint`, carry it past the others and drop it at `place`.
    blackboard:
      hint: [0.55, -0.15, 0.80]
      place: [0.60, 0.22, 1.00]
      attempts: 3
      hold_s: 1.0
      force: 10.0
      relevance: can_touch      # which neighbours the planner counts (trees/clear_table.yaml)
    root:
      Sequence:
        name: mission
        children:
          - RetryUntilSuccessful:
              name: attempts
              num_attempts: "{attempts}"
              child:
                Sequence:
                  children:
                    - SubTree: { tree: look, _autoremap: true }
                    - SelectTarget: { view: "{view}", by: hint, hint: "{hint}", target: "{target}", obstacles: "{obstacles}" }
                    - SubTree: { tree: reach, _autoremap: true }
                    - Pinch: { force: "{force}", pinch: "{pinch}" }
                    - LiftCheck: { pinch: "{pinch}", height: 0.25, hold_s: "{hold_s}", view: "{view}", held: "{held}" }
          - Drop: { place: "{place}", view: "{view}", obstacles: "{obstacles}", carried: "{target}" }
          - ClearView: { view: "{view}", obstacles: "{obstacles}" }
