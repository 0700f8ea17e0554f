table: { center: [0.95, 0.0], size: [1.1, 1.2], height: 0.75 }
robot: { tilt: 0.75 }
variation: { position_radius: 0.0, yaw_deg: 0.0 }
generate: { count: 12, seed: 1002, clutter: true, region: [0.55, -0.4, 1.35, 0.4] }
