doubles:
  - match: "demo/mission/*"
    statuses: [running, failure]
  - match: "**/pick/**"
    outputs: { placed_at: [1, 2, 3] }
    delay_ms: 5
  - match: "**/1:Timeout/**"
    statuses: [skipped]
