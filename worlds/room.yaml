# An open room with boxes: the default world. Units: metres and degrees (docs/worlds.md).
name: room
bounds: [0, 0, 8, 6]        # x_min, y_min, x_max, y_max; the outer walls stand on them
wall_height: 2.2
texture: {seed: 11, contrast: 1.0}
lighting: {ambient: 0.45, azimuth_deg: 30, elevation_deg: 60}
start: {x: 1.0, y: 1.0, yaw_deg: 30}
goal: {x: 7.0, y: 5.0}
objects:
  - box: {name: crate, center: [3.0, 2.2], size: [0.6, 0.5, 0.5], yaw_deg: 15, material: wood}
  - box: {name: tall box, center: [4.6, 3.6], size: [0.5, 0.7, 0.9], yaw_deg: -10, material: fabric}
  - box: {name: low box, center: [2.4, 4.4], size: [0.8, 0.4, 0.3], material: wood}
  - cylinder: {name: bin, center: [5.8, 2.0], radius: 0.2, height: 0.6, material: metal}
  - box: {name: shelf, center: [6.2, 4.2], size: [0.4, 1.0, 1.4], yaw_deg: 0, material: wood}
