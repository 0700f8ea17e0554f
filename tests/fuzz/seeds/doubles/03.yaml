doubles:
  - match: "**/approach"
    statuses: [failure, success]
    delay_ms: 300
    halt_ms: 100
  - match: "main/**/perceive"
    outputs: { objects: 3 }
