# expect: tag `!pose` is not supported
trees:
  main:
    blackboard: { p: !pose [1, 2, 3] }
    root: AlwaysSuccess
