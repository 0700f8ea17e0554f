# expect: subtree cycle: a -> b -> a
# expect: unknown port `msc` of `Sleep`
# Two trees that only call each other are still checked.
main: m
trees:
  m:
    root: AlwaysSuccess
  a:
    root:
      Sequence: [ Sleep: { msc: 1 }, SubTree: { tree: b } ]
  b:
    root:
      SubTree: { tree: a }
