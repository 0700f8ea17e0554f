# The grasping skills of the seed system, as subtrees the mission trees share (a library: no main
# tree). Copy and change them; `rosie validate trees/grasping.yaml` checks each.
#
# Keys (with _autoremap, the caller's keys of the same names):
#   view       TableView             what the last look saw (written by `look`)
#   target     ObjectGaussian        the object being picked
#   obstacles  Vec<ObjectGaussian>   every other object (kept clear of, planned around)
#   contacts   Vec<Contact>          touches felt on this target's approaches (planned around)
#   grasp      GraspChoice           the grasp being tried
#   pinch      PinchRecord           the settled pinch, for the lift check
#   relevance  String                which neighbours the planner counts (can_touch, printed)
trees:
  look:
    description: >
      Out of the camera's view, look at the table, and see what is on it. A fresh look forgets
      the contacts of the last one: the objects may have moved.
    root:
      Sequence:
        children:
          - ClearView: { view: "{view}", obstacles: "{obstacles}" }
          - LookAt: { pan: 0.0, tilt: 0.85 }
          - Perceive: { view: "{view}" }
          - SetBlackboard: { value: [], output_key: "{contacts}" }
          - SetBlackboard: { value: false, output_key: "{touched}" }

  reach:
    description: >
      Plan a grasp and approach it. A touch on the way backs the hand off and plans again with the
      touch as an obstacle (seed paper, section VI-A); three plans at most, then the caller looks
      again.
    root:
      RetryUntilSuccessful:
        num_attempts: 3
        child:
          Fallback:
            children:
              - Sequence:
                  children:
                    - PlanGrasp:
                        view: "{view}"
                        target: "{target}"
                        obstacles: "{obstacles}"
                        contacts: "{contacts}"
                        relevance: "{relevance}"
                        grasp: "{grasp}"
                    - Approach: { grasp: "{grasp}", touch: "{touch}", touched: "{touched}" }
              # The approach failed: back off whatever happened, remember a touch, and fail this
              # try so the retry plans afresh.
              - Sequence:
                  children:
                    - Retreat: { distance: 0.10, view: "{view}" }
                    - Precondition:
                        if: "touched"
                        child: { AddContactObstacle: { touch: "{touch}", contacts: "{contacts}" } }
                        else: success
                    - AlwaysFailure

  grasp:
    description: >
      Pinch the object in the hand and lift it, checking from the fingers that it stays; `hold_s`
      is how long it must stay (the seed's protocol: 10 s). An object that slipped out is
      pinched with twice the force on the next attempt (`force`, up to 20 N: two thirds of the
      hand's 30 N): the hand has no model of the object's weight, and a slip is the evidence.
    root:
      Sequence:
        children:
          - Pinch: { force: "{force}", pinch: "{pinch}" }
          - Fallback:
              children:
                - LiftCheck: { pinch: "{pinch}", height: 0.15, hold_s: "{hold_s}", view: "{view}", held: "{held}" }
                - Sequence:
                    children:
                      - SetBlackboard: { value: 20.0, output_key: "{force}" }
                      - AlwaysFailure
