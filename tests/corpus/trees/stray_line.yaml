# expect: YAML syntax error
trees:
  main:
    root:
      Sequence:
        - AlwaysSuccess
      stray
    description: x
