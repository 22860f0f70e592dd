name: people
bounds: [0, 0, 8, 6]
start: {x: 1, y: 3, yaw_deg: 0}
goal: {x: 7, y: 3}
objects:
  - box: {center: [4, 0.6], size: [0.6, 0.6, 0.8]}
  - person: {name: walker, path: [[4, 1.5], [4, 5]], speed: 0.8}
  - person: {path: [[2.5, 1.2], [6, 1.8], [5.5, 4.8]], speed: 1.2, radius: 0.3, height: 1.8}
