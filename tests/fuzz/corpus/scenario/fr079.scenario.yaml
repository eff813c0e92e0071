# FR-079 office floor (datasets/fr079-corridor/geb079.bt, OctoMap, 0.08 m): eight POIs in
# offices on both sides of the corridor, 1 m above the floor; the vehicle drives the corridor and
# looks in through the doors. Coordinates are the octree's own frame.
format: scantour-scenario/1
name: fr079-corridor
start: {x: 0.0, y: 0.0, yaw: 0.0}
vehicle: {length: 1.2, width: 0.8, height: 1.6, min_turning_radius: 1.5, can_reverse: true}
sensor: {height: 1.0, max_range: 8.0}
map: {resolution: 0.08, max_ground_slope: 0.26, max_step: 0.1}
pois:
  - {id: F1, x: -6.0, y: -4.0, z: 1.0}
  - {id: F2, x: -1.5, y: -4.0, z: 1.0}
  - {id: F3, x: -1.5, y: 4.0, z: 1.0}
  - {id: F4, x: 4.5, y: -4.0, z: 1.0}
  - {id: F5, x: 7.5, y: 4.0, z: 1.0}
  - {id: F6, x: 9.0, y: -4.0, z: 1.0}
  - {id: F7, x: 13.5, y: -6.0, z: 1.0}
  - {id: F8, x: 13.5, y: 6.0, z: 1.0}
