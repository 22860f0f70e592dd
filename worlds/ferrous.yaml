# Iron cabinets and radiators along the route: the compass errs by up to 180 degrees close to them.
name: ferrous
bounds: [0, 0, 12, 6]
wall_height: 2.4
texture: {seed: 53}
start: {x: 1.0, y: 1.5, yaw_deg: 0}
goal: {x: 11.0, y: 4.5}
objects:
  - box: {name: iron cabinet 1, center: [3.0, 0.35], size: [0.9, 0.5, 1.8], material: metal, ferrous: {strength: 8, radius: 0.5}}
  - box: {name: radiator 1, center: [5.5, 5.85], size: [1.2, 0.12, 0.6], material: metal, ferrous: {strength: 4, radius: 0.4}}
  - box: {name: iron cabinet 2, center: [7.5, 0.35], size: [0.9, 0.5, 1.8], material: metal, ferrous: {strength: 8, radius: 0.5}}
  - box: {name: radiator 2, center: [9.5, 5.85], size: [1.2, 0.12, 0.6], material: metal, ferrous: {strength: 4, radius: 0.4}}
  - cylinder: {name: iron pillar, center: [6.0, 3.0], radius: 0.2, height: 2.4, material: metal, ferrous: {strength: 6, radius: 0.3}}
  - box: {name: crate, center: [9.0, 2.5], size: [0.6, 0.6, 0.5], material: wood}
