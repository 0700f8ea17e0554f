# expect: ok
# Anchors, aliases and merge keys work as users expect.
trees:
  main:
    blackboard: { pose: &drop [0.5, -0.3, 0.9], copy: *drop }
    root:
      Sequence:
        - Sleep: &nap { msec: 1, name: nap }
        - Sleep: { <<: *nap, name: second_nap }
        - Timeout: { msec: 100, child: { Sleep: *nap } }
