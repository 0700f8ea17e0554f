# expect: a key must be text, not a list or a mapping
trees:
  main:
    blackboard:
      ? [a, b]
      : 1
    root: AlwaysSuccess
