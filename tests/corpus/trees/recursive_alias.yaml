# expect: a recursive alias
trees:
  main:
    root: &r { Sequence: [ *r ] }
