# expect: unknown port `msec:1` of `Sleep`
# In YAML `{msec:1}` is one key `msec:1`, not `msec: 1`.
trees:
  main:
    root:
      Sleep: {msec:1}
