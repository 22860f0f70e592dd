# A table to go round (too low) and one to go under (high enough), a ramp, and a door sill.
name: table_ramp
bounds: [0, 0, 9, 6]
wall_height: 2.2
texture: {seed: 37}
start: {x: 0.8, y: 3.0, yaw_deg: 0}
goal: {x: 8.2, y: 3.0}
objects:
  - table: {name: low table, center: [2.6, 4.3], size: [1.2, 0.8], height: 0.45, material: wood}
  - table: {name: high table, center: [4.4, 3.0], size: [1.4, 1.0], height: 0.9, material: wood}
  - ramp: {name: ramp, center: [6.0, 1.4], yaw_deg: 0, slope_deg: 8, length: 1.2, width: 1.2, top_length: 0.8}
  - sill: {name: door sill, from: [7.2, 2.0], to: [7.2, 4.0], height: 0.02, depth: 0.08}
  - box: {name: crate, center: [6.0, 4.6], size: [0.6, 0.6, 0.5], material: wood}
