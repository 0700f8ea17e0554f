# expect: value of `n` is not a u64
main: m
trees:
  m:
    root: AlwaysSuccess
  unused:
    blackboard: { n: soon }
    root:
      Sleep: { msec: "{n}" }
