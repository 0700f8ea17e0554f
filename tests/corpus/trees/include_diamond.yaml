# expect: ok
# Two includes of one file (a diamond) are legal.
include: [diamond_left.lib.yaml, diamond_right.lib.yaml]
trees:
  main:
    root:
      Sequence: [ SubTree: { tree: left }, SubTree: { tree: right }, SubTree: { tree: shared } ]
