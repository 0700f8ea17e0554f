doubles:
  - match: x
    statuses: [sucess]
    delay: 3
