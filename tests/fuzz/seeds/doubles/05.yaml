doubles: [ { match: "ap*ch", statuses: [success] }, { match: "**", halt_ms: 1 } ]
