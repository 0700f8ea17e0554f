# Test doubles for trees/demo.yaml: the first approach fails, the second succeeds.
doubles:
  - match: "**/approach"
    statuses: [failure, success]
    delay_ms: 300
