# expect: ok
trees:
  main:
    description: >
      one
      two

      three
    root: AlwaysSuccess
