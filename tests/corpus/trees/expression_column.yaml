# expect: expression_column.yaml:4:49: in expression
trees:
  main:
    root: { AlwaysSuccess: { _skip_if: "ééééé > > 1" } }
