# expect: `SubTree` takes no children
trees:
  main:
    root:
      SubTree: { tree: lib, child: AlwaysSuccess }
  lib:
    root: AlwaysSuccess
