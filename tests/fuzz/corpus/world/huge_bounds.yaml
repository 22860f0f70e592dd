bounds: [0, 0, 1e308, 5]
start: {x: 1, y: 2, yaw_deg: 0}
goal: {x: 3, y: 2}
