# expect: not a regular file
include: [/dev/zero]
trees:
  main:
    root: AlwaysSuccess
