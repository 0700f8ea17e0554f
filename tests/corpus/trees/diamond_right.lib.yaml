# expect: ok
include: [diamond_shared.lib.yaml]
trees:
  right:
    root: { SubTree: { tree: shared } }
