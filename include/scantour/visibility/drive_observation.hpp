#pragma once
// Drive-by observation: what the scanner records while the vehicle drives. The drive is sampled
// every `sample_spacing` metres of its length; from each sampled pose the sensor sits
// `sensor_height` above the ground under it. A POI is observed from a pose when
//   - it lies within the sensor's range and vertical field of view (as at a stop),
//   - a sight line reaches its voxel (visibility::sight_lines, the rule of the viewpoints), and
//   - if the scenario sets them: the incidence angle (between the sight line and the POI's
//     surface normal) is at most `max_incidence`, and the expected point spacing on the surface
//     is at most `max_point_spacing`.
// A POI is credited to the drive when it is observed so from consecutive samples spanning at
// least (min_samples - 1) x sample_spacing (1 m) of the drive: a stretch, not a single place (a
// POI in view from one spot needs a stop).
// The expected point spacing at range r and incidence angle a is the larger of the spacing
// across the scan lines, r * angular_resolution / cos(a) (neighbouring beams, stretched on a
// surface seen at a slant), and the spacing along the drive, speed / line_rate (the distance
// driven between two scan lines); at a stop only the first counts. A POI without a known normal
// (none given and no surface around it in the map) has no incidence limit, and its spacing is
// taken at a = 0. The formula and the limits are SensorReach::quality and within_limits, which
// the stops' viewpoints apply too (a scanner standing still has the same incidence).
//
// Time: O(samples x POIs within range of a sample) sight lines, found through a grid of POIs
// with cells of the sensor's range; memory O(POIs) plus the observations.

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "scantour/core/arc_planner.hpp"
#include "scantour/core/ids.hpp"
#include "scantour/core/path_observer.hpp"
#include "scantour/core/scenario.hpp"
#include "scantour/core/status.hpp"
#include "scantour/density/navigability.hpp"
#include "scantour/density/occupancy_map.hpp"
#include "scantour/visibility/occlusion.hpp"
#include "scantour/visibility/viewpoints.hpp"

namespace scantour::visibility {

struct DriveObservationOptions : SensorReach {
  double sample_spacing = 1.0;
  double line_rate = 10.0;
  double speed = 3.0;  ///< m/s while driving
  /// A POI must be in view from consecutive samples over a stretch of the drive at least
  /// (min_samples - 1) x sample_spacing long to be credited (the leg's last pose, a sample too,
  /// counts only by its distance along): a POI seen from one place only is not scanned in
  /// passing, it needs a stop.
  int min_samples = 2;

  static DriveObservationOptions from_scenario(const Scenario& s);
  Status validate() const;
};

/// The scanner along a drive, against the map: core's PathObserver for the tour layer (the
/// drive-by credit), and the pass-by candidates' test. Not thread-safe (it counts the sight
/// lines it casts).
class DriveObserver final : public PathObserver {
 public:
  /// `pois` (local frame) and their normals (unset: estimated from the map) in POI order.
  DriveObserver(const density::NavigabilityGrid& grid, const density::OccupancyMap& map,
                const OcclusionQuery& occlusion, std::span<const Vec3d> pois,
                std::span<const std::optional<Vec3d>> normals,
                const DriveObservationOptions& options);

  /// The first observation of each POI seen along `path` (sampled from its start every
  /// sample_spacing m, its last pose included), the vehicle moving; `only` (if not empty, one
  /// flag per POI) limits the POIs looked at. Sorted by `along`, then by POI.
  std::vector<PoiObservation> along_path(std::span<const PathPose> path,
                                         std::span<const char> only = {}) const override;
  /// Whether POI `poi` is observed from a pose, moving (`moving`) or standing; fills `out`.
  bool observes(const Vec2d& at, double yaw, PoiId poi, bool moving, PoiObservation* out) const;
  /// The POIs observed in passing through `at` whichever way the drive goes: from `at` and from
  /// every passable point on the circle of radius (min_samples - 1) x sample_spacing around it
  /// (8 directions), moving. Empty when no two opposite points of the circle are passable (the
  /// vehicle cannot drive straight through). Sorted.
  std::vector<PoiId> seen_passing(const Vec2d& at) const;

  /// The normal used for a POI (unit; unset when none is known).
  const std::optional<Vec3d>& normal(PoiId poi) const { return normals_[poi.index()]; }
  std::size_t sight_lines_cast() const { return rays_; }
  const DriveObservationOptions& options() const { return opt_; }

 private:
  std::optional<Vec3d> eye_at(const Vec2d& at) const;
  /// Range, field of view, incidence and spacing (no occlusion): fills o; false if one fails.
  bool geometry_ok(const Vec3d& eye, std::size_t poi, bool moving, PoiObservation& o) const;
  void candidates(const Vec2d& at, std::vector<std::size_t>& out) const;

  const density::NavigabilityGrid* grid_;
  const density::OccupancyMap* map_;
  const OcclusionQuery* occlusion_;
  std::vector<Vec3d> pois_;
  std::vector<char> poi_occupied_;
  std::vector<std::optional<Vec3d>> normals_;
  DriveObservationOptions opt_;
  // POIs bucketed on a grid of cells max_range wide.
  double cell_ = 1.0, x0_ = 0.0, y0_ = 0.0;
  int nx_ = 1, ny_ = 1;
  std::vector<std::vector<std::size_t>> buckets_;
  mutable std::size_t rays_ = 0;
};

/// Pass-by candidates (`observe: drive`): places the drive may go through without stopping,
/// chosen for what the scanner sees there in passing. The reachable standable cells (the start's
/// component) are split into square blocks `spacing` m wide; each block's candidate is its cell
/// of largest clearance (the middle of the street through it; ties to the lower cell index),
/// kept when DriveObserver::seen_passing finds POIs there. A candidate whose POIs are a proper
/// subset of a neighbouring block's candidate's (or the same set at a lower clearance) is
/// dropped. What a candidate sees in passing it also sees standing there, so it is a valid stop
/// too (its `sees`).
///
/// Time: O(blocks x POIs within range) sight lines; memory O(candidates x POIs seen).
std::vector<Viewpoint> pass_by_viewpoints(const density::NavigabilityGrid& grid,
                                          const DriveObserver& observer, const Vec2d& start,
                                          double spacing);

/// The normal of the surface around a point: the direction of least spread of the occupied
/// voxel centres within `radius` (m) of it, when at least 6 voxels are there and they form a
/// surface (least spread below a fifth of the middle one); unset otherwise. Unit length.
std::optional<Vec3d> estimate_normal(const density::OccupancyMap& map, const Vec3d& point,
                                     double radius);

}  // namespace scantour::visibility
