# Pick one object off the table and drop it where asked: the seed system's mission (seed paper,
# section VI: clear the view, perceive, plan, approach dealing with collisions, pinch, lift and
# evaluate, drop). Run it on the simulated robot:
#
#   cargo run --release -- run trees/pick_and_place.yaml --scene sim/scenes/cup.yaml
#
# Choices:
# - Up to three attempts, each from a fresh look: a grasp that failed (nothing closed on, the
#   object slipped) has usually moved the object, so the old view is stale.
# - Within an attempt, touches are replanned around (trees/grasping.yaml, `reach`).
# - The object chosen is the largest seen (`by: largest`); `--set by=nearest`, or `by: hint` with
#   `--set hint=[0.6,0.0,0.8]`, choose otherwise.
# - `place` is the palm's position when it lets go, in the robot base frame (m): beside the
#   objects, over the front right of the table.
include: [grasping.yaml]
main: pick_and_place
trees:
  pick_and_place:
    description: Pick the chosen object and drop it at `place`.
    blackboard:
      place: [0.50, -0.45, 0.95]
      by: largest
      attempts: 3
      hold_s: 2.0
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
                  name: attempt
                  children:
                    - SubTree: { tree: look, _autoremap: true }
                    - SelectTarget: { view: "{view}", by: "{by}", target: "{target}", obstacles: "{obstacles}" }
                    - SubTree: { tree: reach, _autoremap: true }
                    - SubTree: { tree: grasp, _autoremap: true }
          - Drop: { place: "{place}", view: "{view}", obstacles: "{obstacles}", carried: "{target}" }
          - ClearView: { view: "{view}", obstacles: "{obstacles}" }
