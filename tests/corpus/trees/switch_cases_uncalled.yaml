# expect: Switch with 2 cases needs 3 children
# A build-time check in a tree that nothing calls.
main: m
trees:
  m:
    root: AlwaysSuccess
  unused:
    root:
      Switch:
        variable: "{mode}"
        cases: [pick, place]
        children: [AlwaysSuccess, AlwaysFailure]
