#pragma once
// The map job: scan -> occupancy -> navigability (the map stage) -> viewpoints and visibility
// matrix (the visibility stage). The first half of the pipeline; `scantour map` is a thin shell
// over it. The files that show a job (occupancy.bt, navigability.pgm, viewpoints.json, map.png)
// are written by io/plan_files.hpp.

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "scantour/cloud/cloud.hpp"
#include "scantour/core/arc_planner.hpp"
#include "scantour/core/scenario.hpp"
#include "scantour/core/stop_condition.hpp"
#include "scantour/density/navigability.hpp"
#include "scantour/density/occupancy_map.hpp"
#include "scantour/motion/hybrid_astar.hpp"
#include "scantour/visibility/occlusion.hpp"
#include "scantour/visibility/viewpoints.hpp"

namespace scantour::planner {

/// The map stage's steps on `points` points: a quick estimate of the seconds they need at least
/// (octree and navigability, each at kMapPointsPerSecond, the rate of a fast 2-core machine;
/// a slower or busier machine takes longer), so that a time limit that cannot hold them fails
/// at once instead of after a step. `bytes`: the scan file's size, for the load before it
/// (kMapBytesPerSecond; 16 bytes a point).
inline constexpr double kMapPointsPerSecond = 10e6;
inline constexpr double kMapBytesPerSecond = 100e6;
inline double map_steps_seconds(double points) {
  return 2.0 * points / kMapPointsPerSecond;
}
inline double map_stage_seconds_from_bytes(double bytes) {
  return bytes / kMapBytesPerSecond + map_steps_seconds(bytes / 16.0);
}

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
  /// The viewpoints' reachable cells and cluster lattice (visibility::ViewpointOptions): a
  /// plan's (the start's component, unbounded clusters) or a tile's (every passable cell,
  /// clusters within blocks of this many metres).
  bool reachable_from_start = true;
  double cluster_block = 0.0;
  /// With reachable_from_start: the viewpoints the vehicle is shut in at (drop_shut_in) go, so
  /// that the map's "reachable" is the drive planner's; by this hybrid A*'s options (the plan's).
  bool drop_shut_in = true;
  motion::HybridAStarOptions hybrid_astar;
  /// Overrides the scenario's `observe` for the viewpoints (ViewpointOptions::drive: in drive
  /// mode the car need not stand to see).
  std::optional<ObserveMode> observe;
  /// Told the name of each step as it begins: "load", "octree", "navigability", "visibility"
  /// (may be empty).
  std::function<void(const char* step)> on_step;
  /// The time budget (scantour plan --time-limit) and cancel flags, read between the steps: a
  /// step that begins after it has passed is not run, and the job ends with
  /// StatusCode::kBudgetSpent naming the step (MapJobRun::out_of_time; what was built is kept),
  /// or kCancelled. A step under way is not interrupted.
  std::optional<StopCondition> stop;
  /// The largest navigability grid (cells) a job may build: the scan's extent over the
  /// resolution squared, estimated before the octree is built. About 30 bytes a cell for the
  /// map and as much again for a plan's distance fields; 2^26 cells (67 M: an 8 km x 8 km scan
  /// at 1 m, 820 m at 0.1 m) is about 4 GB.
  std::size_t max_grid_cells = std::size_t{1} << 26;

  /// The message names the option (resolution, fill_radius, threads, stride, max_grid_cells,
  /// clean).
  Status validate() const;
};

struct StageTimes {
  double load = 0, octree = 0, navigability = 0, occlusion_build = 0, viewpoints = 0;
  double shut_in = 0;  ///< of `viewpoints`: the shut-in check (drop_shut_in)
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
  /// When the start is not on navigable ground: the standable cells nearest it (local frame),
  /// nearest first; the last one lies in the largest drivable area when that is another. When
  /// the start is in collision (check_start_pose): the positions of the free poses nearest it.
  std::vector<Vec2d> start_suggestions;
  /// When the start is not on navigable ground: what to change so that it is (a larger
  /// map.fill_radius or a coarser resolution, when one of those was tried and works), as a
  /// sentence that error messages append; empty when nothing tried helps.
  std::string navigability_hint;
  StageTimes times;
  /// `scantour map`: colocated POIs merged (planner/poi_merge.hpp) before the job, so that
  /// `scenario` holds one POI per set; per POI of `scenario`, the ids of the others it stands for
  /// (viewpoints.json's `merged`, map.png's "id (+N)"). Empty when none merged; a Planner's job
  /// leaves it empty (the plan lists its sets itself: Plan::merged_pois).
  std::vector<std::vector<std::string>> merged_ids;
};

/// What a job got to: the job as far as it went, and why it stopped.
struct MapJobRun {
  /// Set once the navigability grid is built, also when a later step failed (no drivable
  /// ground, a start off navigable ground), so that the maps can still be written.
  std::optional<MapJob> job;
  Status status;  ///< ok when the job ran through
  /// The time budget (MapJobOptions::stop) ran out before this step ("" when it did not, and
  /// after a cancel: the status is then StatusCode::kCancelled).
  std::string out_of_time;
};

/// Runs the job. `scan` is a point cloud or an OctoMap .bt file.
Result<MapJob> run_map_job(const std::string& scan, const std::optional<Scenario>& scenario,
                           const MapJobOptions& options);
/// The same, keeping what was built before a failure (see MapJobRun).
MapJobRun run_map_job_partial(const std::string& scan, const std::optional<Scenario>& scenario,
                              const MapJobOptions& options);
/// The same on a cloud already in memory (`options.clean` is not applied again: the cloud is
/// taken as it is; its `source` names it in the outputs).
MapJobRun run_map_job_partial(cloud::PointCloud cloud, const std::optional<Scenario>& scenario,
                              const MapJobOptions& options);
/// The same on an occupancy map already in memory (in the scan's frame, as read from an
/// OctoMap .bt file: the job is that file's); `source` names it in the outputs.
MapJobRun run_map_job_partial(density::OccupancyMap map, std::string source,
                              const std::optional<Scenario>& scenario,
                              const MapJobOptions& options);

/// The visibility stage on a job whose map stage is done (job.grid set, a scenario given):
/// the occlusion query (Embree) and the viewpoints with their visibility rows, into
/// job.viewpoints and job.occlusion. Fails when the start is not on navigable ground (the
/// message names the nearest navigable cells, job.start_suggestions), with kBudgetSpent or
/// kCancelled when options.stop says so before a step (MapJobRun::out_of_time's names).
Status run_visibility(MapJob& job, const MapJobOptions& options,
                      std::string* out_of_time = nullptr);

/// The occlusion query (Embree over the occupied voxels) of a job whose map stage is done, into
/// job.occlusion (run_visibility makes it too; a job read back from stored artefacts needs it
/// for drive-by observation).
Status build_occlusion(MapJob& job, const MapJobOptions& options);

/// Issue 28, item 1: the viewpoints of `job` (local frame) that the vehicle cannot drive into
/// although the grid calls their cells reachable (the start's component of cells with room for
/// the footprint's half width; a notch whose way in the turning radius or the footprint does
/// not fit), found by the hybrid A*'s pocket check (HybridAStar::shut_in: at most
/// kShutInExpansions expansions each, and only for pockets within its pocket_escape() of the
/// viewpoint), are taken out; the POIs only they saw become not_reachable. Returns how many
/// went, and keeps the cells of the pockets in the set's pocket_cells (the pictures' "reachable
/// on the grid, not by the car"). Vehicles that may not reverse are not checked.
inline constexpr std::size_t kShutInExpansions = 4000;
/// The viewpoints checked at a time (in parallel), each chunk sharing what the chunks before it
/// found (motion::EscapeMemo): the flags are the same for every thread count.
inline constexpr std::size_t kShutInChunk = 128;
std::size_t drop_shut_in(MapJob& job, const motion::HybridAStarOptions& options, int threads,
                         const StopCondition& stop);
/// The check of drop_shut_in() on any viewpoints of `job`'s map (the pass-by candidates): 1
/// for each the vehicle is shut in at. `pocket_cells`, when given, receives the cells the
/// shut-in searches covered (ViewpointSet::pocket_cells: sorted, unique; memory of the
/// pockets' cells only).
std::vector<char> shut_in_flags(const MapJob& job, const std::vector<visibility::Viewpoint>& vps,
                                const motion::HybridAStarOptions& options, int threads,
                                const StopCondition& stop,
                                std::vector<std::uint32_t>* pocket_cells = nullptr);

/// The standable cells nearest the scenario's start when the start is not on navigable ground
/// (local frame, nearest first; the last one in the largest drivable area when that is
/// another), else none.
std::vector<Vec2d> start_suggestions(const MapJob& job);

/// The start pose checked with the drive planner's collision model (motion::FootprintChecker
/// with `heading_bins`, the hybrid A*'s start check): kInvalidInput when the start lies on
/// passable ground but the vehicle's footprint does not fit there at the start's heading, naming
/// the nearest free poses (the nearest position at that heading, on a lattice of a quarter cell
/// within max(2 m, the vehicle's diagonal); the start's position in the nearest heading that
/// fits), which become job.start_suggestions (map.png rings them). Ok otherwise: a start off
/// passable ground is the visibility stage's to refuse (run_visibility).
Status check_start_pose(MapJob& job, int heading_bins);

}  // namespace scantour::planner
