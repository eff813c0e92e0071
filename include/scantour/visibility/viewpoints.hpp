#pragma once
// Viewpoints: from where the POIs can be seen. Candidate positions are the cells of the
// NavigabilityGrid where the vehicle can stand; the sensor sits `sensor_height` above their
// ground. A POI is seen from a position when it lies within the sensor's range (and vertical
// field of view, when set) and the segment from the sensor to the POI, stopped `end_margin`
// short of the POI, is not occluded.
//
// Direct viewpoints (one per POI): among the reachable positions that see the POI from within
// `direct_radius`, the most open one (largest clearance, so the vehicle can manoeuvre there);
// if none is that close, the nearest that sees it. Indirect
// viewpoints: clusters of reachable cells that see two or more POIs, and each cluster's hot spot
// (most POIs seen; ties to the larger clearance, then to the lower cell index).

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "scantour/core/grid2d.hpp"
#include "scantour/core/ids.hpp"
#include "scantour/core/visibility_matrix.hpp"
#include "scantour/density/navigability.hpp"
#include "scantour/visibility/occlusion.hpp"

namespace scantour::visibility {

struct ViewpointOptions {
  double sensor_height = 1.2;
  double max_range = 30.0;
  std::optional<double> min_elevation, max_elevation;  ///< rad from horizontal
  /// How far short of a POI the sight line stops (m), so that a POI on a surface can be seen.
  /// Negative: one voxel of the map.
  double end_margin = -1.0;
  /// Direct viewpoints are chosen among positions this close to their POI (m, sensor to POI).
  double direct_radius = 2.5;
  /// Test every n-th standable cell in x and y (1 = all).
  int stride = 1;
  int threads = 2;

  static ViewpointOptions from_scenario(const Scenario& s);
  Status validate() const;
};

enum class ViewpointKind { kDirect, kIndirect };
const char* to_string(ViewpointKind k);

struct Viewpoint {
  ViewpointKind kind = ViewpointKind::kDirect;
  int cell_i = 0, cell_j = 0;
  Vec3d sensor = Vec3d::Zero();  ///< local frame
  float clearance = 0.0f;
  std::vector<PoiId> sees;  ///< sorted
  PoiId for_poi;            ///< direct viewpoints: the POI it was chosen for
  int cluster = -1;         ///< indirect viewpoints: its cluster
};

enum class Unobservable { kInsideObstacle, kOutOfRange, kNotReachable, kOccluded };
const char* to_string(Unobservable r);

struct UnobservedPoi {
  PoiId poi;
  Unobservable reason;
  std::string message;
};

struct ViewpointSet {
  std::vector<Viewpoint> viewpoints;  ///< direct ones first (in POI order), then indirect ones
  VisibilityMatrix matrix;            ///< rows = viewpoints, columns = POIs
  std::vector<UnobservedPoi> unobserved;
  Grid2D<std::uint16_t> seen_count;  ///< POIs seen from each standable reachable cell
  int num_clusters = 0;
  std::size_t rays_cast = 0;
  double ray_seconds = 0.0;  ///< wall time spent casting rays
};

/// `pois` and `start` in the local frame. Fails (Status) when the start is not on passable
/// ground; a POI that cannot be observed is reported in `unobserved`, not as a failure.
Result<ViewpointSet> compute_viewpoints(const density::NavigabilityGrid& grid,
                                        const density::OccupancyMap& map,
                                        const OcclusionQuery& occlusion,
                                        std::span<const Vec3d> pois, const Vec2d& start,
                                        const ViewpointOptions& options);

}  // namespace scantour::visibility
