# expect: ok
include: [diamond_shared.lib.yaml]
trees:
  left:
    root: { SubTree: { tree: shared } }
