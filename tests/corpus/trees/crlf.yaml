# expect: ok
# CRLF line ends: no \r in quoted scalars.
trees:
  main:
    blackboard: { mode: "pick
      up" }
    root:
      Precondition: { if: "mode == 'pick up'", child: AlwaysSuccess }
