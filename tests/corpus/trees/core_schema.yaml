# expect: ok
# 0o17 and 0x1F are integers, `|+` keeps its newlines, `? key` works, and `...` ends the document.
---
trees:
  main:
    description: |+
      kept

    ? blackboard
    : { a: 0o17, b: 0x1F, c: .inf, d: -.inf, e: .nan }
    root:
      Sequence:
        - Sleep: { msec: 0o17 }
        - Sleep: { msec: 0x1F }
...
