# expect: `<<` merges a mapping or a list of mappings
trees:
  main:
    root:
      Sleep: { <<: 5, msec: 1 }
