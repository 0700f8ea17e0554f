# expect: `yes` is text in YAML 1.2, not a boolean
trees:
  main:
    root:
      RunOnce: { then_skip: yes, child: AlwaysSuccess }
