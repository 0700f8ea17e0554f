# expect: `-5` is not a count
main: m
trees:
  m:
    root: AlwaysSuccess
  unused:
    root:
      Repeat: { num_cycles: -5, child: AlwaysSuccess }
