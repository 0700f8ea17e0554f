# expect: a second YAML document starts here
trees:
  main:
    root: AlwaysSuccess
---
trees: {}
