doubles:
  - match: arm
    statuses: [running]
    halt_ms: 300
