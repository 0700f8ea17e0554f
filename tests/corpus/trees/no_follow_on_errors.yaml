# expect: unknown node kind `AlwaysSucess`
# expect: (in main/Sequence/2:Sleep)
# A child that cannot be read keeps its siblings' numbers and adds no false count error.
trees:
  main:
    blackboard: { v: a }
    root:
      Sequence:
        - Switch: { variable: "{v}", cases: [a], children: [AlwaysSucess, AlwaysFailure] }
        - [not, a, node]
        - Sleep: { msec: soon }
