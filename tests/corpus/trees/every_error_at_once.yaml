# expect: unknown node kind `Sequnce`
# expect: Switch with 1 case needs 2 children
# expect: `Parallel`: `success_count: 5` does not fit 2 children
# expect: duplicate key `msec` (first at line 12, column 20)
# expect: duplicate key `name` (first at line 12, column 29)
# One misspelt kind hides nothing; every duplicate key is reported.
trees:
  main:
    root:
      Sequnce:
        - Switch: { variable: "{x}", cases: [a], children: [AlwaysSuccess] }
        - Sleep: { msec: 1, name: a, msec: 2, name: b }
        - Parallel: { success_count: 5, children: [AlwaysSuccess, AlwaysSuccess] }
    blackboard: { x: a }
