# expect: ok
trees:
  shared:
    root: AlwaysSuccess
