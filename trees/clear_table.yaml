# Clear the table: pick the objects one after another and drop each beside the table (seed paper,
# section VII-B, Fig. 11: "the task is to clear the table by picking up the objects one after the
# other"). Run it on a cluttered scene:
#
#   cargo run --release -- run trees/clear_table.yaml --scene sim/scenes/clutter.yaml
#
# Choices:
# - The nearest object first (`by: nearest`, to the arm's base): it is the one whose neighbours
#   stand furthest out of the arm's way, and taking it clears the way to the next.
# - Every pick starts from a fresh look: the last pick may have moved what stood beside it.
# - `place` is past the table's right edge, beside the robot (robot base frame, m): what is dropped
#   there leaves the table, as a bin beside it would take it.
# - An object that could not be taken is passed over for the next nearest (up to `attempts`
#   tries a pick, each a look: more than a table of 8-12 holds, since in clutter most objects are
#   hemmed in until a neighbour has gone); the next pick tries them again.
# - The mission succeeds when a look finds the table empty, and fails when no object could be
#   picked in `attempts` tries (they stay on the table: a person should look at them).
include: [grasping.yaml]
main: clear_table
trees:
  clear_table:
    description: Pick every object off the table, nearest first, until a look finds none.
    blackboard:
      place: [0.45, -0.70, 0.95]
      attempts: 12
      max_objects: 16
      hold_s: 1.0
      force: 10.0
      # Which neighbours the grasp planner counts: `can_touch` (those a finger can reach) or
      # `printed` (eq. 11 as printed: none nearer than the finger length). BENCHMARKS.md has the
      # clutter experiment that chose the default.
      relevance: can_touch
    root:
      Fallback:
        name: mission
        children:
          # One object after another; fails when a pick fails, or when the table is empty
          # (the look inside finds nothing).
          - Repeat:
              name: objects
              num_cycles: "{max_objects}"
              child: { SubTree: { tree: pick_one, _autoremap: true } }
          # Why did it stop? Only a table seen empty is success.
          - Sequence:
              children:
                - ForceSuccess: { child: { SubTree: { tree: look, _autoremap: true } } }
                - TableIsClear: { view: "{view}" }

  pick_one:
    description: >
      Pick the nearest object and drop it at `place`, with `attempts` tries, each from a fresh
      look. An object that could not be taken this time (no grasp the arm reaches among its
      neighbours, the fingers closed on nothing, it slipped) is passed over for the next nearest:
      taking that one may open the way, and the next pick gives it another chance.
    root:
      Sequence:
        children:
          - SetBlackboard: { value: [], output_key: "{passed_over}" }
          - RetryUntilSuccessful:
              num_attempts: "{attempts}"
              child:
                Sequence:
                  children:
                    - SetBlackboard: { value: 10.0, output_key: "{force}" }
                    - SubTree: { tree: look, _autoremap: true }
                    - SelectTarget: { view: "{view}", by: nearest, exclude: "{passed_over}", target: "{target}", obstacles: "{obstacles}" }
                    - Fallback:
                        children:
                          - Sequence:
                              children:
                                - SubTree: { tree: reach, _autoremap: true }
                                - SubTree: { tree: grasp, _autoremap: true }
                          - Sequence:
                              children:
                                - ExcludeTarget: { target: "{target}", excluded: "{passed_over}" }
                                - AlwaysFailure
          - Drop: { place: "{place}", view: "{view}", obstacles: "{obstacles}", carried: "{target}" }
