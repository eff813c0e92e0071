start: {x: 0, y: 0, yaw: 0}
pois:
  - {id: a, x: 1, y: 2, z: 0.5}
