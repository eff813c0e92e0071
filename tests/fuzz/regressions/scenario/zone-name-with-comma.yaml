format: scantour-scenario/1
name: fuzz-seed
epsg: 25832
start: {x: 1.5, y: 0.5, yaw: 0.25}
vehicle:
  length: 0.2
  width: 0.8
  height: 1.6
  min_turning_radius: 1.5
  can_reverse: true
  speed: 3.0
sensor:
  height: 1.2
  max_range: 30.0
  min_elevation: -0.5
  max_elevation: 0.5
  sample_spacing: 1.0
  max_incidence: 1.2
  max_point_spacing: 0.05
  angular_resolution: 0.0035
  line_rate: 10.0
observe: drive
map:
  resolution: 0.1
  max_ground_slope: 0.26
  max_step: 0.1
  fill_radius: 0.25
  ground: sweep
  sensor_origin: [0, 0, 1.8]
  beam_spacing: 0.01745
  max_gap: 6.0
  self_radius: 2.5
zones:
  - {name: lsample_spacing0>0, polygon: [[10, 0], [20, 0], [20, 8], [10, 8]]}
  - name: s,low
    utility: 0.5
    polygon:
      - [0, 0]
      - [2, 0]
      - [2, 2]
pois:
  - {id: max_incidenceSW, x: 7.5, y: 7.5, z: 0.8}
  - {id: F1, x: 3.0, y: 9.9, z: 1.5, normal: [0, -1, 0]}
