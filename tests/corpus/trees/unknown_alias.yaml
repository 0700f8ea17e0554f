# expect: YAML syntax error
trees:
  main:
    root: *nowhere
