# expect: include cycle: 
include: [include_cycle_a.yaml]
trees:
  lib:
    root: AlwaysSuccess
