# A corridor that ends in a wall with a doorway, and a room behind it.
name: corridor
bounds: [0, 0, 10, 4]
wall_height: 2.4
texture: {seed: 23, contrast: 0.9}
start: {x: 0.8, y: 1.0, yaw_deg: 0}
goal: {x: 9.0, y: 3.0}
objects:
  - wall: {name: corridor wall, from: [0.0, 2.0], to: [6.0, 2.0], thickness: 0.12, material: paint}
  - wall: {name: partition south, from: [6.0, 0.0], to: [6.0, 1.3], thickness: 0.12, material: paint}
  - wall: {name: partition north, from: [6.0, 2.2], to: [6.0, 4.0], thickness: 0.12, material: paint}
  - box: {name: boxes in the corridor, center: [3.5, 0.45], size: [0.5, 0.5, 0.6], material: wood}
  - cylinder: {name: bin, center: [8.0, 1.0], radius: 0.25, height: 0.7, material: metal}
