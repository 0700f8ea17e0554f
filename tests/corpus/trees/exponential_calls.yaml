# expect: tree `main` expands to more than
# Each tree calls the next twice: 2^30 nodes if expanded.
trees:
  main: { root: { Sequence: [ SubTree: { tree: t1 }, SubTree: { tree: t1 } ] } }
  t1: { root: { Sequence: [ SubTree: { tree: t2 }, SubTree: { tree: t2 } ] } }
  t2: { root: { Sequence: [ SubTree: { tree: t3 }, SubTree: { tree: t3 } ] } }
  t3: { root: { Sequence: [ SubTree: { tree: t4 }, SubTree: { tree: t4 } ] } }
  t4: { root: { Sequence: [ SubTree: { tree: t5 }, SubTree: { tree: t5 } ] } }
  t5: { root: { Sequence: [ SubTree: { tree: t6 }, SubTree: { tree: t6 } ] } }
  t6: { root: { Sequence: [ SubTree: { tree: t7 }, SubTree: { tree: t7 } ] } }
  t7: { root: { Sequence: [ SubTree: { tree: t8 }, SubTree: { tree: t8 } ] } }
  t8: { root: { Sequence: [ SubTree: { tree: t9 }, SubTree: { tree: t9 } ] } }
  t9: { root: { Sequence: [ SubTree: { tree: t10 }, SubTree: { tree: t10 } ] } }
  t10: { root: { Sequence: [ SubTree: { tree: t11 }, SubTree: { tree: t11 } ] } }
  t11: { root: { Sequence: [ SubTree: { tree: t12 }, SubTree: { tree: t12 } ] } }
  t12: { root: { Sequence: [ SubTree: { tree: t13 }, SubTree: { tree: t13 } ] } }
  t13: { root: { Sequence: [ SubTree: { tree: t14 }, SubTree: { tree: t14 } ] } }
  t14: { root: { Sequence: [ SubTree: { tree: t15 }, SubTree: { tree: t15 } ] } }
  t15: { root: { Sequence: [ SubTree: { tree: t16 }, SubTree: { tree: t16 } ] } }
  t16: { root: { Sequence: [ SubTree: { tree: t17 }, SubTree: { tree: t17 } ] } }
  t17: { root: { Sequence: [ SubTree: { tree: t18 }, SubTree: { tree: t18 } ] } }
  t18: { root: { Sequence: [ SubTree: { tree: t19 }, SubTree: { tree: t19 } ] } }
  t19: { root: { Sequence: [ SubTree: { tree: t20 }, SubTree: { tree: t20 } ] } }
  t20: { root: { Sequence: [ SubTree: { tree: t21 }, SubTree: { tree: t21 } ] } }
  t21: { root: { Sequence: [ SubTree: { tree: t22 }, SubTree: { tree: t22 } ] } }
  t22: { root: { Sequence: [ SubTree: { tree: t23 }, SubTree: { tree: t23 } ] } }
  t23: { root: { Sequence: [ SubTree: { tree: t24 }, SubTree: { tree: t24 } ] } }
  t24: { root: { Sequence: [ SubTree: { tree: t25 }, SubTree: { tree: t25 } ] } }
  t25: { root: { Sequence: [ SubTree: { tree: t26 }, SubTree: { tree: t26 } ] } }
  t26: { root: { Sequence: [ SubTree: { tree: t27 }, SubTree: { tree: t27 } ] } }
  t27: { root: { Sequence: [ SubTree: { tree: t28 }, SubTree: { tree: t28 } ] } }
  t28: { root: { Sequence: [ SubTree: { tree: t29 }, SubTree: { tree: t29 } ] } }
  t29: { root: { Sequence: [ SubTree: { tree: t30 }, SubTree: { tree: t30 } ] } }
  t30: { root: AlwaysSuccess }
