# expect: `maybe` is not a valid value for port `then_skip`
main: m
trees:
  m:
    root: AlwaysSuccess
  unused:
    blackboard: { flag: true }
    root:
      Sequence:
        - RunOnce: { then_skip: maybe, child: AlwaysSuccess }
        - Precondition: { if: "flag", child: AlwaysSuccess }
