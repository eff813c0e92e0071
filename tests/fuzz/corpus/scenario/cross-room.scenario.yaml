# scantour synthetic scene cross-room, seed 20240101
format: scantour-scenario/1
name: cross-room
start: {x: 0.0, y: -8.5, yaw: 0.0}
vehicle: {length: 1.2, width: 0.8, height: 1.6, min_turning_radius: 1.5, can_reverse: true}
sensor: {height: 1.2, max_range: 3.5}
map: {resolution: 0.1, max_ground_slope: 0.26, max_step: 0.1}
pois:
  - {id: A1, x: 1.0, y: 1.0, z: 0.8}
  - {id: A2, x: -1.0, y: 1.0, z: 0.8}
  - {id: A3, x: -1.0, y: -1.0, z: 0.8}
  - {id: A4, x: 1.0, y: -1.0, z: 0.8}
