doubles:
  - match: "**/approach"
    statuses: [failure, success]
    delay_ms: 20
