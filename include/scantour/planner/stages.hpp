#pragma once
// The plan's stages, each an object with typed inputs and a typed result that takes a
// StageControl (a StopCondition and a progress sink), in the manner of OMPL's planners under a
// PlannerTerminationCondition:
//
//   map          scan -> occupancy map, navigability grid           (map_job.hpp: MapJob)
//   visibility   map -> viewpoints and their visibility rows         (map_job.hpp: run_visibility)
//   pass_by      drive-by plans: pass-by candidates join the viewpoints    PassByStage
//   arcs         the tour problem's arc table: nodes, lower bounds, planned arcs    ArcTable
//   tour         the search (or the paper's method) on the arc table        TourStage
//   proof        ours, small problems: the exhaustive proof from the tour   ProofStage
//   drive_credit drive-by plans: what the legs see; stops kept or dropped   CreditStage
//   drive        the driven poses, legs, stops and observations of the plan DriveStage
//
// Planner (planner.hpp) composes them. Each runs alone from the previous stage's result, and
// the first four results can be stored and read back (planner/artefacts.hpp), which gives the
// same plan byte for byte as one run.

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "scantour/core/arc_planner.hpp"
#include "scantour/core/scenario.hpp"
#include "scantour/core/stop_condition.hpp"
#include "scantour/motion/smoother.hpp"
#include "scantour/planner/map_job.hpp"
#include "scantour/planner/plan.hpp"
#include "scantour/planner/planner.hpp"
#include "scantour/tour/arc_cache.hpp"
#include "scantour/tour/problem.hpp"
#include "scantour/tour/solvers.hpp"
#include "scantour/visibility/drive_observation.hpp"

namespace scantour::motion {
class HybridAStar;
}

namespace scantour::planner {

/// What every stage is given: when to stop, and where to say how far it got.
struct StageControl {
  StopCondition stop = StopCondition::never();
  /// Told how the stage goes (ProgressReport::stage and stage_fraction; the Planner maps them
  /// onto the whole plan's fraction); returns false to cancel. May be empty.
  std::function<bool(const ProgressReport&)> progress;
  bool report(const ProgressReport& r) const { return !progress || progress(r); }
};

/// The map stage: a scan (a point cloud or OctoMap file, a cloud or an occupancy map in memory)
/// -> the occupancy map and the navigability grid (map_job.hpp; MapJobOptions::viewpoints is
/// not read: the visibility stage runs apart). Reports the steps as stage "load" or "map" with
/// stage_fraction 0 (load), 0.4 (octree), 0.75 (navigability); stops before a step once
/// control.stop says so (the run's status then kBudgetSpent or kCancelled, out_of_time naming
/// the step).
class MapStage {
 public:
  MapStage(Scenario scenario, MapJobOptions options);
  MapJobRun run(const std::string& scan, const StageControl& control) const;
  MapJobRun run(cloud::PointCloud cloud, const StageControl& control) const;
  MapJobRun run(density::OccupancyMap map, std::string source, const StageControl& control) const;

 private:
  MapJobOptions with(const StageControl& control) const;
  Scenario scenario_;
  MapJobOptions options_;
};

/// The visibility stage: a job whose map stage is done -> its viewpoints, their visibility
/// rows and the occlusion query (into the job; run_visibility). Reports stage "visibility".
class VisibilityStage {
 public:
  explicit VisibilityStage(MapJobOptions options);
  /// `out_of_time`, when given, names the step a spent budget did not begin.
  Status run(MapJob& job, const StageControl& control, std::string* out_of_time = nullptr) const;

 private:
  MapJobOptions options_;
};

/// The drive-by observer of a job whose visibility stage is done: the scenario's POIs and
/// normals, the occlusion query, the sensor's drive-by options.
visibility::DriveObserver make_drive_observer(const MapJob& job);

/// Drive-by plans: pass-by candidates (visibility::pass_by_viewpoints) among the viewpoints,
/// one per block of PlannerOptions::pass_by_spacing m (0: a third of the sensor's range, 2 m at
/// least).
struct PassByCandidates {
  std::vector<visibility::Viewpoint> viewpoints;  ///< to append after the job's viewpoints
  double seconds = 0.0;
};
class PassByStage {
 public:
  PassByStage(const Scenario& scenario, const PlannerOptions& options);
  PassByCandidates run(const MapJob& job, const visibility::DriveObserver& observer,
                       const StageControl& control) const;
  /// Appends the candidates to job.viewpoints and rebuilds its matrix.
  static void apply(MapJob& job, PassByCandidates candidates);

 private:
  Vec2d start_;
  double spacing_;
};

/// The arc table of a tour problem: node 0 the start, node v + 1 the job's viewpoint v; arcs
/// planned lazily by the hybrid A* on the job's grid, kept in an tour::ArcCache, their lower bounds
/// from the grid's geodesic. Arcs planned before (an arc table artefact of the same grid,
/// vehicle, planner options and nodes) can be offered: they are then not planned again, and
/// the counts the searches budget by stay as if they were.
class ArcTable {
 public:
  ArcTable(const MapJob& job, const Scenario& scenario, const PlannerOptions& options);
  ~ArcTable();
  ArcTable(const ArcTable&) = delete;
  ArcTable& operator=(const ArcTable&) = delete;

  tour::CoverageProblem& problem() { return problem_; }
  tour::PlannerOracle& oracle() { return *oracle_; }
  tour::ArcCache& cache() { return *cache_; }
  const tour::ArcCache& cache() const { return *cache_; }
  const motion::HybridAStar& planner() const;
  std::size_t num_nodes() const { return cache_->nodes().size(); }

 private:
  std::shared_ptr<const motion::HybridAStar> planner_;
  std::shared_ptr<tour::ArcCache> cache_;
  std::unique_ptr<tour::PlannerOracle> oracle_;
  tour::CoverageProblem problem_;
};

/// The tour stage: the paper's method and 2-opt, or our search, on the arc table.
struct TourOutcome {
  tour::Tour tour;
  double local_search_cost = 0.0;  ///< ours: the search's cost (before any proof)
  double seconds = 0.0;
};
class TourStage {
 public:
  /// `candidates`: the viewpoints the search sizes its rounds by (pass-by candidates left out);
  /// `drive`: a drive-by plan (the refinement then plans half the real arcs).
  TourStage(const Scenario& scenario, const PlannerOptions& options, std::size_t candidates,
            bool drive);
  TourOutcome run(ArcTable& arcs, const StageControl& control) const;

 private:
  tour::Tour run_ours(ArcTable& arcs, const StageControl& control) const;
  PlannerOptions options_;
  tour::SearchOptions search_;
};

/// Ours: the exhaustive branch and bound from the search's tour, on problems of at most
/// PlannerOptions::prove_max_nodes candidates; proves the tour optimal or finds a better one.
struct ProofOutcome {
  PlanProof proof;
  tour::Tour tour;  ///< the tour after the proof (the better one, or the given one)
  double seconds = 0.0;
};
class ProofStage {
 public:
  explicit ProofStage(const PlannerOptions& options);
  /// Whether the proof runs on this tour (ours, a covering tour not proved yet, small enough).
  bool applies(ArcTable& arcs, const tour::Tour& tour) const;
  /// Why the proof is not started although it applies (empty: it starts): its estimated time,
  /// the real arcs it may plan (the ordered pairs of its nodes and the start not planned yet in
  /// any heading, about three headings each, at most PlannerOptions::prove_arcs) times the mean
  /// search expansions of the arcs planned so far at 35,000 a second (a count, so the same on every
  /// machine), over `budget_seconds`.
  std::string skip_reason(ArcTable& arcs, double budget_seconds) const;
  /// The new arcs `budget_seconds` affords at the same estimate (at most prove_arcs): a count,
  /// so that the proof ends at the same step on every machine and at every load, the clock
  /// being only its guard.
  std::size_t arc_budget(ArcTable& arcs, double budget_seconds) const;
  /// The proof from `tour`, planning at most `max_new_arcs` new arcs (and prove_arcs).
  ProofOutcome run(ArcTable& arcs, tour::Tour tour, const StageControl& control,
                   std::size_t max_new_arcs = static_cast<std::size_t>(-1)) const;

 private:
  struct Estimate {
    std::size_t nodes = 0;       ///< the start and the candidates that see a POI
    std::size_t pairs_left = 0;  ///< their ordered pairs not planned yet in any heading
    std::size_t new_arcs = 0;    ///< arcs the proof may plan (at most prove_arcs)
    double expansions_per_arc = 0.0;
    double arc_seconds = 0.0;  ///< at kExpansionsPerSecond
  };
  Estimate estimate(ArcTable& arcs) const;
  PlannerOptions options_;
};

/// Each arc's driven poses (smoothed, motion/smoother.hpp), made once and shared by the
/// drive-by credit and the drive. Past `late` the planned poses are kept as they are.
class SmoothedArcs {
 public:
  SmoothedArcs(const ArcTable& arcs, const motion::SmootherOptions& options, StopCondition late);
  const std::pair<std::vector<PathPose>, motion::SmoothingStats>& of(const ArcResult& arc);
  const std::vector<PathPose>& path(const ArcResult& arc) { return of(arc).first; }
  /// Some arc was left unsmoothed because `late` had passed.
  bool skipped() const { return skipped_; }

 private:
  const ArcTable* arcs_;
  motion::SmootherOptions options_;
  StopCondition late_;
  bool skipped_ = false;
  std::unordered_map<const ArcResult*, std::pair<std::vector<PathPose>, motion::SmoothingStats>>
      memo_;
};

/// Drive-by plans: which of the tour's nodes stay stops, which the drive passes through, which
/// go (tour/drive_credit.hpp), within `control.stop`.
struct CreditOutcome {
  std::vector<int> route;                         ///< tour nodes in driving order
  std::vector<char> stop;                         ///< per route entry
  std::vector<std::vector<PoiObservation>> legs;  ///< per leg
  std::vector<char> drive_covered;                ///< per POI
  std::size_t drops = 0;
  bool applied = false;  ///< the credit's route is used (else the tour's, stopping everywhere)
  /// The tour's legs when some were not planned (tour::Tour::estimated_legs; the credit is then
  /// not applied): the drive stage takes each estimated one as it is, a straight line.
  std::vector<tour::Arc> provisional;
};
class CreditStage {
 public:
  /// `pois`: the scenario's POIs.
  explicit CreditStage(std::size_t pois);
  CreditOutcome run(ArcTable& arcs, const MapJob& job, const tour::Tour& tour,
                    const visibility::DriveObserver& observer, SmoothedArcs& smoothed,
                    const StageControl& control) const;

 private:
  std::size_t pois_;
};

/// The drive: the route's arcs leg by leg with the arrival headings, smoothed; the stops and
/// what each observes first; drive-by observations. Fills plan.legs, drive, stops, pass_by,
/// observations, length, cost and smoothing. Its arcs are the tour's, planned already; the
/// smoothing keeps the planned poses once `smoothed`'s stop has passed. Reports stage "drive".
class DriveStage {
 public:
  explicit DriveStage(const Scenario& scenario);
  void run(ArcTable& arcs, const MapJob& job, const CreditOutcome& credit,
           const visibility::DriveObserver* observer, SmoothedArcs& smoothed, Plan& plan,
           const StageControl& control) const;

 private:
  const Scenario* scenario_;
};

}  // namespace scantour::planner
