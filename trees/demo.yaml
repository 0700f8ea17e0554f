# The shape of a pick-and-place mission, on the built-in nodes only: the robot skills replace the
# Sleep placeholders as they land. Run it with the doubles beside it, which make the first
# approach fail so the retry shows:
#
#   cargo run -- run trees/demo.yaml --doubles trees/demo.doubles.yaml -v
main: demo
trees:
  demo:
    description: Check the battery, then try up to three times to pick, then drop.
    blackboard:
      battery: 0.8
      attempts: 3
      drop_pose: [0.5, -0.3, 0.9]
    root:
      Sequence:
        name: mission
        children:
          - Precondition:
              if: "battery > 0.2"
              child: AlwaysSuccess
          - RetryUntilSuccessful:
              name: pick
              num_attempts: "{attempts}"
              child:
                SubTree: { tree: attempt }
          - SetBlackboard: { value: "{drop_pose}", output_key: "{placed_at}" }
          - Sleep: { msec: 200, name: drop }
  attempt:
    description: One grasp attempt.
    root:
      Sequence:
        - Sleep: { msec: 100, name: perceive }
        - Timeout:
            msec: 1000
            child: { Sleep: { msec: 300, name: approach } }
        - Sleep: { msec: 100, name: pinch }
