# expect: include cycle: 
include: [include_cycle_b.yaml]
trees:
  main:
    root: AlwaysSuccess
