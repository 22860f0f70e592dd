name: every kind
bounds: [0, 0, 4, 3]
start: {x: 0.5, y: 1.5, yaw_deg: 0}
goal: {x: 3.5, y: 1.5}
objects:
  - table: {center: [1.5, 2.3], size: [0.6, 0.4], height: 0.45}
  - ramp: {center: [2.5, 0.7], yaw_deg: 90, slope_deg: 8, length: 0.6, width: 0.6, top_length: 0.2}
  - sill: {from: [3.0, 1.0], to: [3.0, 2.0], height: 0.02, depth: 0.08}
  - box: {center: [2.0, 1.5], size: [0.3, 0.3, 0.5], material: metal}
