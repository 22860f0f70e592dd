# An empty hall: room to drive UMBmark's squares in both directions (calibrate-odometry's default).
name: hall
bounds: [0, 0, 12, 12]
wall_height: 3.0
texture: {seed: 71}
start: {x: 4.0, y: 6.0, yaw_deg: 0}
goal: {x: 10.0, y: 6.0}
objects: []
