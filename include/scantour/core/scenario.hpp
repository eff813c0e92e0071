#pragma once
// The scenario: what the user asks scantour to plan. Coordinates are given in the scan's own
// frame (the frame of the file, before scantour shifts it to a local origin).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "scantour/core/geometry.hpp"
#include "scantour/core/status.hpp"

namespace scantour {

/// A point of interest that must be re-measured.
struct Poi {
  std::string id;
  Vec3d position = Vec3d::Zero();
  /// The surface's normal at the POI (any length > 0), for the incidence angle; unset: estimated
  /// from the occupied voxels around the POI where they form a surface.
  std::optional<Vec3d> normal = std::nullopt;
  /// What observing it is worth (>= 0; unset: 1): when the fleet cannot cover every POI, the
  /// shifts keep the most priority (docs/formats.md, "Shifts and vehicles").
  std::optional<double> priority = std::nullopt;
};

/// A car-like vehicle. The defaults describe a small survey platform (a sturdy research
/// robot, about the size of a golf trolley) that both synthetic scenes were designed for.
/// The smallest vehicle length, width and height (m), and turning radius (m): below a
/// millimetre OMPL's curves, which are solved in units of the radius, fail (motion/curves.hpp).
inline constexpr double kMinVehicleSize = 0.01;
inline constexpr double kMinTurningRadius = 1e-3;

struct VehicleParams {
  double length = 1.2;              ///< m, bumper to bumper
  double width = 0.8;               ///< m
  double height = 1.6;              ///< m, with the sensor mast; free space needed above ground
  double min_turning_radius = 1.5;  ///< m, of the rear-axle centre
  bool can_reverse = true;
  double speed = 3.0;  ///< m/s while scanning on the move (drive-by observation)
  /// m: the longest stretch driven in reverse in one go (between two gear changes, or a gear
  /// change and a leg's end). Unset: unlimited. Finite and > 0 when set.
  std::optional<double> max_reverse;
  /// Extra cost of a metre driven in reverse, in metres of driving forward (>= 0): the drive
  /// planner's cost of a reversed step is its forward cost times 1 + reverse_cost.
  double reverse_cost = 1.0;

  /// Empty if the numbers describe a vehicle that can exist; else names the bad field.
  Status validate() const;
};

/// The longest sensor range a scenario may give (m): beyond the reach of terrestrial scanners,
/// and small enough that every cell computation on it stays exact.
inline constexpr double kMaxSensorRange = 10000.0;

struct SensorParams {
  double height = 1.2;      ///< m above the ground the vehicle stands on, at most 20
  double max_range = 30.0;  ///< m, at most kMaxSensorRange; a POI further away is not observed
  /// Optional vertical field of view (radians, relative to horizontal). Unset: unlimited.
  std::optional<double> min_elevation;
  std::optional<double> max_elevation;
  /// Drive-by observation (`observe: drive`): the drive is sampled every `sample_spacing` m.
  double sample_spacing = 1.0;
  /// Optional limits of a good observation: the angle between the sight line and the POI's
  /// surface normal (rad), and the expected point spacing on the surface (m; see
  /// visibility/drive_observation.hpp for the formula).
  std::optional<double> max_incidence;
  std::optional<double> max_point_spacing;
  double angular_resolution = 0.0035;  ///< rad between neighbouring beams or scan points
  double line_rate = 10.0;             ///< Hz: scan lines (or rotations) per second
  /// m: a sight line to a POI in free space (not in an occupied voxel) that meets occupied
  /// voxels only closer than this to the POI has reached the POI's own surface and sees it
  /// (visibility::sight_lines). Unset: one voxel edge of the map (map.resolution).
  std::optional<double> surface_tolerance;

  Status validate() const;
};

/// The duration model's numbers (scenario key `time:`; core/duration.hpp computes with them).
/// Speeds in m/s, times in s.
struct TimeParams {
  /// Speed while the scanner records on the move (drive-by legs that observe something).
  /// Unset: vehicle.speed, the speed the drive-by observation model assumes.
  std::optional<double> survey_speed;
  /// Speed on legs that observe nothing while driving (every leg of a stop-and-go plan).
  /// Unset: the survey speed.
  std::optional<double> transit_speed;
  double stop_seconds = 0.0;            ///< scan time at each stop
  double gear_change_seconds = 0.0;     ///< each switch between forward and reverse
  double shift_overhead_seconds = 0.0;  ///< once per drive (e.g. IMU alignment at start and end)

  /// Empty if the speeds are finite and > 0 (at most 100 m/s) and the times finite and >= 0;
  /// else names the key (time.survey_speed, ...).
  Status validate() const;
};

/// Where the drive ends (scenario key `end:`): back at the start (the default, a closed tour) or
/// at its last stop (`anywhere`, an open route; stop-and-go plans only so far).
enum class TourEnd { kStart, kAnywhere };
const char* to_string(TourEnd e);

/// How POIs count as observed: only at the plan's stops (the paper's model), or also from the
/// drive between them, the scanner recording while the vehicle moves.
enum class ObserveMode { kStops, kDrive };
const char* to_string(ObserveMode m);

/// One vehicle of a fleet (scenario key `vehicles:`): its shifts start at `depot` and end at
/// `end` (unset: the depot), each at most `max_shift_seconds` long by the duration model, at most
/// `shifts` of them. For now every vehicle is the scenario's `vehicle:` (footprint, turning
/// radius, speed); the parser refuses a vehicle that differs.
struct FleetVehicle {
  std::string id;
  Pose2 depot;  ///< scan frame
  std::optional<Pose2> end;
  double max_shift_seconds = 0.0;  ///< > 0
  int shifts = 1;                  ///< >= 1
  VehicleParams vehicle;

  /// Kept from the scenario's validate(): `key` names it (vehicles[2]).
  Status validate(const std::string& key) const;
};

/// Parameters of the maps built from the scan.
struct MapParams {
  double resolution = 0.1;         ///< m, octree leaf and navigability cell size
  double max_ground_slope = 0.26;  ///< rad (15 degrees): steeper surfaces are not drivable
  double max_step = 0.1;           ///< m, the largest height step the vehicle climbs
  double fill_radius = 0.25;       ///< m, gaps in the scanned ground filled up to this radius
  /// How ground is found between scanned columns (docs/algorithms.md, "Ground on sparse
  /// sweeps"). kSweep: the scan is one sweep of a spinning LiDAR from `sensor_origin`: the gaps
  /// between its rings and its blind circle are filled. kScan: only `fill_radius` fills (merged
  /// scans, voxel maps). kAuto: kSweep for point clouds (the sensor at `sensor_origin`, default
  /// the scan frame's origin), kScan for OctoMap files unless `sensor_origin` is given.
  enum class Ground { kAuto, kScan, kSweep };
  Ground ground = Ground::kAuto;
  /// The sensor's position in the scan frame; unset: (0, 0, 0), where PCD and KITTI sweeps
  /// have it.
  std::optional<Vec3d> sensor_origin;
  /// rad, the largest angle between neighbouring beams of the LiDAR that reach the ground (1
  /// degree: a 64-beam sensor's lower block; a 16-beam one has 2 degrees).
  double beam_spacing = 0.01745;
  /// m, the widest unscanned gap between rings that is filled, whatever the range.
  double max_gap = 6.0;
  /// m: in a sweep, returns this close to the sensor (horizontally) in columns with nothing at
  /// or above the sensor are the vehicle carrying it and are dropped (0 keeps them). Unset:
  /// half the vehicle's diagonal plus 0.5 m. A parked car that close is dropped too.
  std::optional<double> self_radius;
  /// The most occupied voxels an OctoMap .bt scan may expand to (its pruned leaves count
  /// 8^(16-depth) each); unset: max(4,194,304, 64 per byte of the file). At most
  /// kMaxVoxelsCap. Scenario key map.max_voxels (docs/formats.md).
  std::optional<std::uint64_t> max_voxels;
  /// The largest map.max_voxels: 2^26 voxels, whose keys alone take 512 MiB and whose map
  /// stages (ground columns, distance fields, occlusion) stay under 4 GB (docs/formats.md).
  static constexpr std::uint64_t kMaxVoxelsCap = std::uint64_t{1} << 26;

  Status validate() const;
};

const char* to_string(MapParams::Ground g);

/// A region of the ground with a utility in [0, 1] (the paper's utility density): 0 keeps the
/// vehicle out, values below 1 make driving there more expensive. Polygon in the scan frame.
struct Zone {
  std::string name;
  double utility = 0.0;
  std::vector<Vec2d> polygon;
};

/// True if p lies inside the polygon (even-odd rule).
bool inside_polygon(const std::vector<Vec2d>& polygon, const Vec2d& p);

struct Scenario {
  std::string name;
  std::optional<int> epsg;  ///< EPSG code of the scan's frame, when it is georeferenced
  Pose2 start;
  VehicleParams vehicle;
  SensorParams sensor;
  MapParams map;
  std::vector<Poi> pois;
  std::vector<Zone> zones;
  ObserveMode observe = ObserveMode::kStops;
  TimeParams time;
  TourEnd end = TourEnd::kStart;
  /// The fleet (`vehicles:`): when given, the plan's drive is cut into shifts (plan.json
  /// `shifts`); empty: one drive, as without it.
  std::vector<FleetVehicle> vehicles;

  /// Checks the scenario on its own: every number finite and in range, POI ids unique.
  Status validate() const;
  /// Checks the scenario against the bounds of the scan it is planned on (scan frame): the
  /// start and every POI must lie within the bounds grown by `margin` metres.
  Status validate_against(const Box3d& scan_bounds, double margin) const;
};

}  // namespace scantour
