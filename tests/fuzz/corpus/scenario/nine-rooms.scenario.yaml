# scantour synthetic scene nine-rooms, seed 20240202
format: scantour-scenario/1
name: nine-rooms
start: {x: 22.5, y: 3.0, yaw: 0.0}
vehicle: {length: 1.2, width: 0.8, height: 1.6, min_turning_radius: 1.5, can_reverse: true}
sensor: {height: 1.2, max_range: 12.0}
map: {resolution: 0.2, max_ground_slope: 0.26, max_step: 0.1}
pois:
  - {id: SW, x: 7.5, y: 7.5, z: 0.8}
  - {id: S, x: 22.5, y: 7.5, z: 0.8}
  - {id: SE, x: 37.5, y: 7.5, z: 0.8}
  - {id: E, x: 37.5, y: 22.5, z: 0.8}
  - {id: NE, x: 37.5, y: 37.5, z: 0.8}
  - {id: N, x: 22.5, y: 37.5, z: 0.8}
  - {id: NW, x: 7.5, y: 37.5, z: 0.8}
  - {id: W, x: 7.5, y: 22.5, z: 0.8}
