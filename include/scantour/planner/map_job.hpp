#pragma once
// The map job: scan -> occupancy -> navigability -> viewpoints and visibility matrix, and the
// files that show them. The first half of the pipeline; `scantour map` is a thin shell over it.

#include <memory>
#include <optional>
#include <string>

#include "scantour/cloud/cloud.hpp"
#include "scantour/core/arc_planner.hpp"
#include "scantour/core/scenario.hpp"
#include "scantour/density/navigability.hpp"
#include "scantour/density/occupancy_map.hpp"
#include "scantour/io/files.hpp"
#include "scantour/io/map_io.hpp"
#include "scantour/visibility/occlusion.hpp"
#include "scantour/visibility/viewpoints.hpp"

namespace scantour::planner {

struct MapJobOptions {
  /// Octree and grid resolution; unset: the scenario's map.resolution.
  std::optional<double> resolution;
  cloud::CleanOptions clean;
  /// Overrides the scenario's map.fill_radius.
  std::optional<double> fill_radius;
  /// Insert the scan by rays from this sensor origin (scan frame) instead of occupied cells.
  std::optional<Vec3d> ray_origin;
  visibility::EmbreeGeometry geometry = visibility::EmbreeGeometry::kExposedQuads;
  int threads = 2;
  int stride = 1;
  /// With a scenario: also compute the viewpoints (needs the scenario's start on passable ground).
  bool viewpoints = true;
};

struct StageTimes {
  double load = 0, octree = 0, navigability = 0, occlusion_build = 0, viewpoints = 0;
};

struct MapJob {
  std::string source;
  Vec3d origin = Vec3d::Zero();            ///< scan frame of the local origin
  std::optional<cloud::PointCloud> cloud;  ///< absent when the input was an OctoMap file
  std::optional<density::OccupancyMap> map;
  std::optional<density::NavigabilityGrid> grid;
  Scenario scenario;
  bool has_scenario = false;
  std::optional<visibility::ViewpointSet> viewpoints;  ///< computed when a scenario is given
  /// The occlusion query the viewpoints were found with (Embree), kept for drive-by observation.
  std::shared_ptr<const visibility::OcclusionQuery> occlusion;
  StageTimes times;
};

/// Runs the job. `scan` is a point cloud or an OctoMap .bt file.
Result<MapJob> run_map_job(const std::string& scan, const std::optional<Scenario>& scenario,
                           const MapJobOptions& options);

/// Writes occupancy.bt, navigability.pgm + .yaml, viewpoints.json (with a scenario) and map.png
/// into `dir`; checks every target before it writes any.
Status write_map_outputs(const MapJob& job, const std::string& dir, io::Overwrite overwrite);

/// What the map picture of the job shows, with an optional drive and numbered stops (local
/// frame).
io::MapDrawing map_drawing(const MapJob& job, const std::vector<PathPose>& drive = {},
                           const std::vector<Vec2d>& stops = {});
/// The map picture as PNG bytes.
Result<std::string> map_picture(const MapJob& job, const std::vector<PathPose>& drive = {},
                                const std::vector<Vec2d>& stops = {});

/// The viewpoints, POIs and visibility as JSON text (scan frame coordinates).
std::string viewpoints_json(const MapJob& job);

}  // namespace scantour::planner
