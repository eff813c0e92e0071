# KITTI odometry sequence 00, frames 0-5 merged and voxelised at 0.1 m (a street junction; the
# scan is not in this repository: KITTI is CC BY-NC-SA, non-commercial). It is read from
# ../shared/data/real/kitti00/frames0-5_merged_voxel10cm.pcd; see datasets/README.md.
# Coordinates are the first frame's Velodyne frame: the sensor 1.73 m above the road, x ahead.
# The six POIs of datasets/kitti00.scenario.yaml and 14 more along the street either side of
# the junction, about 0.7 m above the road (test_reverse: the drive's reverse stretches).
format: scantour-scenario/1
name: kitti00-street-20
start: {x: 8.0, y: 0.0, yaw: 0.0}
vehicle: {length: 1.2, width: 0.8, height: 1.6, min_turning_radius: 1.5, can_reverse: true}
sensor: {height: 1.0, max_range: 10.0}
map: {resolution: 0.3, max_ground_slope: 0.26, max_step: 0.15}
pois:
  - {id: K1, x: 10.0, y: 5.0, z: -1.0}
  - {id: K2, x: 1.4, y: -0.6, z: -1.0}
  - {id: K3, x: -13.4, y: 6.7, z: -1.0}
  - {id: K4, x: 9.3, y: -7.9, z: -1.0}
  - {id: K5, x: -8.0, y: -6.7, z: -1.0}
  - {id: K6, x: 25.2, y: 3.0, z: -1.0}
  - {id: K7, x: 15.0, y: 6.0, z: -1.0}
  - {id: K8, x: 18.0, y: -6.0, z: -1.0}
  - {id: K9, x: 30.0, y: 4.0, z: -1.0}
  - {id: K10, x: 35.0, y: -5.0, z: -1.0}
  - {id: K11, x: -20.0, y: 6.0, z: -1.0}
  - {id: K12, x: -25.0, y: -6.0, z: -1.0}
  - {id: K13, x: -5.0, y: 7.0, z: -1.0}
  - {id: K14, x: -3.0, y: -7.0, z: -1.0}
  - {id: K15, x: 4.0, y: 7.0, z: -1.0}
  - {id: K16, x: 5.0, y: -7.0, z: -1.0}
  - {id: K17, x: 20.0, y: 0.5, z: -1.0}
  - {id: K18, x: 40.0, y: 3.0, z: -1.0}
  - {id: K19, x: -30.0, y: 5.0, z: -1.0}
  - {id: K20, x: 12.0, y: -9.0, z: -1.0}
