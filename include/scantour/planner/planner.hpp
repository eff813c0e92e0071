#pragma once
// scantour::planner::Planner: scan + scenario in, plan out (in the manner of OMPL's
// SimpleSetup). It composes the stages of planner/stages.hpp: map (occupancy, navigability),
// visibility (viewpoints and their rows), pass-by candidates, the arc table, the tour, the
// proof, the drive-by credit and the drive; each stage takes a StopCondition and a progress
// sink, and the first four can be stored and read back (PlannerOptions::artefacts). The scan
// comes as a file (point cloud or OctoMap .bt), as a point cloud in memory, as an occupancy map
// in memory, or as stored artefacts.
//
// Statuses: plan() fails with a Status for bad input (kInvalidInput, kIoError), for a budget or
// a cancel that ended it before there was any tour (kBudgetSpent, kCancelled); otherwise it
// returns the best plan so far, whose Plan::tour_status says how the tour ended
// (tour::TourStatus: optimal, local optimum, budget spent, infeasible, cancelled) and
// Plan::complete() whether every POI is observed. Plan::summary().brief_report() is one line.
// The files that show a plan are written by io/plan_files.hpp.

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scantour/core/scenario.hpp"
#include "scantour/core/stop_condition.hpp"
#include "scantour/density/occupancy_map.hpp"
#include "scantour/motion/hybrid_astar.hpp"
#include "scantour/motion/smoother.hpp"
#include "scantour/planner/map_job.hpp"
#include "scantour/planner/plan.hpp"
#include "scantour/planner/poi_merge.hpp"
#include "scantour/tour/search.hpp"
#include "scantour/tour/solvers.hpp"

namespace scantour::planner {

class ArcTable;
class ArtefactStore;
class MapStage;
struct StageControl;

struct PlannerOptions {
  using Method = planner::Method;
  Method method = Method::kOurs;
  /// What the tour search minimises (CostKind): the planner's metres (default) or seconds by
  /// the scenario's duration model (`time:`).
  CostKind cost = CostKind::kLength;
  std::uint64_t seed = 1;
  int threads = 2;  ///< ray casting threads (results do not depend on it)
  /// Budgets. The plan depends only on the counts (expansions, rounds, arcs: deterministic);
  /// `tour_seconds` bounds the wall time of the whole tour stage (the search, its refinement
  /// with real arcs, the bound and, unless prove_seconds is given, the proof) and makes the
  /// plan depend on the machine only when it binds (the tour's status then says budget_spent).
  std::size_t arc_expansions = 200000;  ///< per hybrid A* arc
  double arc_seconds = 30.0;            ///< per arc, a guard
  double tour_seconds = 60.0;
  /// The whole plan's wall time, from plan() on (unset: none). Every stage honours it: the map
  /// steps are not begun once it has passed (MapJobOptions::stop), the tour stage takes at most
  /// 90% of what is left (and tour_seconds), the drive-by credit what is left of that, and the
  /// drive's smoothing is skipped once it has passed. The best result so far is returned, and
  /// Plan::time_limit_hit names the first stage it cut short.
  std::optional<double> time_limit;
  /// Seconds per navigability grid cell kept back from time_limit, once the grid is known, for
  /// what the caller does after plan() (the command writes the pictures: about a microsecond a
  /// cell); at most half the time left. 0: none.
  double output_seconds_per_cell = 0.0;
  /// The same per POI of the scenario (the pictures draw each one): not applied by the planner
  /// (the POIs are known before plan(): the caller keeps it back from time_limit). 0: none.
  double output_seconds_per_poi = 0.0;
  /// Ruin-and-recreate rounds of our search (0: 4 per candidate, at least 500, at most 20,000).
  std::size_t search_iterations = 0;
  /// Real arcs the refinement may plan (0: 8 per stop, and 200).
  std::size_t refine_arcs = 0;
  /// What turning back at a stop costs in the first, heading-free search
  /// (tour::SearchOptions::turn_weight); negative: pi times the vehicle's turning radius.
  double turn_weight = -1.0;
  /// Ours, after the local search: an exhaustive branch and bound from its tour proves the
  /// optimum (or finds a better tour) when there are at most `prove_max_nodes` candidate nodes,
  /// within `prove_steps` search steps and `prove_arcs` newly planned arcs; the tour is then
  /// "optimal". 0 steps turns the proof off.
  int prove_max_nodes = 24;
  std::size_t prove_steps = 2'000'000;
  std::size_t prove_arcs = 400;
  /// The proof's own wall-time budget (s), from when it begins; it also ends with the plan's
  /// time_limit and a cancel. Unset (the default): a tenth of the tour stage's budget
  /// (tour_seconds, capped by the time limit), within what is left of it. Either way a proof
  /// whose estimated time is over its budget is not started (Plan::proof.skipped says why).
  std::optional<double> prove_seconds;
  std::optional<double> resolution;  ///< overrides the scenario's map.resolution
  /// Smoothing of the final drive (motion/smoother.hpp); the tour's lengths and costs, its
  /// bound and gap stay those of the planned arcs, and plan.json reports both.
  motion::SmootherOptions smoothing;
  /// Overrides the scenario's `observe` (stops: the paper's model; drive: drive-by credit).
  std::optional<ObserveMode> observe;
  /// Drive-by plans: pass-by candidates (visibility::pass_by_viewpoints) join the viewpoints,
  /// one per block of `pass_by_spacing` m (0: a third of the sensor's range, 2 m at least), so
  /// that the tour may go through places for what is seen there in passing.
  bool pass_by = true;
  double pass_by_spacing = 0.0;
  /// How the scan file is cleaned when it is read: crop box, range filter, voxel downsampling
  /// (cloud::CleanOptions); not applied to a cloud handed over in memory.
  cloud::CleanOptions clean;
  /// The hybrid A* that plans every arc (its expansions and wall time per arc are
  /// arc_expansions and arc_seconds above).
  motion::HybridAStarOptions hybrid_astar;

  /// The viewpoints' reachable cells and cluster lattice (visibility::ViewpointOptions): by
  /// default a plan's (the start's component, unbounded clusters); a tile of a larger scan
  /// (planner/tile.hpp) takes every passable cell and clusters within blocks of cluster_block m.
  bool reachable_from_start = true;
  double cluster_block = 0.0;
  /// A folder of stored stage artefacts (empty: none). plan() reads back each stage whose
  /// manifest there matches its inputs and options (the map, the visibility, the pass-by
  /// candidates, the arc table), computes the others, and writes what it computed, each stage
  /// all or nothing (docs/formats.md, "Stage artefacts"). The plan is the same bytes either way.
  std::string artefacts;

  /// Checks every field and every options struct it holds or derives (smoothing, clean,
  /// hybrid_astar, and the map job's, the search's and the proof's options built from it); the
  /// message names the option.
  Status validate() const;
  /// The map job's options these make (its `stop` and `on_step` unset).
  MapJobOptions map_job_options() const;
  /// The tour search's options for `candidates` viewpoints (pass-by candidates not counted), as
  /// the tour stage runs it; `drive`: a drive-by plan. validate() checks the same struct.
  tour::SearchOptions search_options(const Scenario& scenario, std::size_t candidates,
                                     bool drive) const;
  /// The exhaustive proof's options (no incumbent, no progress), as the proof stage runs it.
  tour::ExhaustiveOptions proof_options() const;
};

class Planner {
 public:
  /// Progress: called with a stage name and a fraction in [0, 1]; return false to cancel.
  using Progress = std::function<bool(const std::string& stage, double fraction)>;

  /// The richer form: stage, fractions, an estimate of the time left; return false to cancel.
  using ProgressReporter = std::function<bool(const ProgressReport&)>;

  Planner(Scenario scenario, PlannerOptions options);
  ~Planner();
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;
  /// Called at every stage and, within the tour and proof stages, as they go (at most about
  /// ten times a second), on the thread that runs plan().
  void set_progress(Progress p) { progress_ = std::move(p); }
  void set_progress_report(ProgressReporter p) { reporter_ = std::move(p); }

  /// Plans the drive on a scan (point cloud or OctoMap .bt), until `stop` (with
  /// PlannerOptions::time_limit and cancel()) says to end. Fails on bad input; with
  /// StatusCode::kBudgetSpent when the time ran out in the map or visibility stage (nothing is
  /// planned yet; out_of_time() names the step); with kCancelled when a cancel (cancel(), or a
  /// cancel flag of `stop`) came before the search had a drivable tour. Otherwise it returns a
  /// plan: after a cancel the best one so far with tour_status kCancelled; when the tour
  /// stage's time ran out, the best so far with kBudgetSpent (or, with no drivable tour yet,
  /// no stops and every POI a viewpoint sees unobserved for `time_limit`). A plan that leaves
  /// POIs unobserved lists them.
  Result<Plan> plan(const std::string& scan, const StopCondition& stop = StopCondition::never());
  /// The same on a cloud already in memory (`options.clean` is not applied to it).
  Result<Plan> plan(cloud::PointCloud cloud, const StopCondition& stop = StopCondition::never());
  /// The same on an occupancy map already in memory (in the scan's frame, as read from a .bt
  /// file: the plan is the one of that file); `source` names it in the outputs.
  Result<Plan> plan(density::OccupancyMap map, std::string source = "occupancy map",
                    const StopCondition& stop = StopCondition::never());
  /// The same from the stored artefacts in `dir` (written by a plan() with
  /// PlannerOptions::artefacts, or by `scantour tile`): the map stage is read back (its
  /// manifest must match this scenario and these options; there is no scan to compute it from)
  /// and so is every later stage whose manifest matches. The same plan as the run that wrote
  /// them, byte for byte.
  Result<Plan> plan_from_artefacts(const std::string& dir,
                                   const StopCondition& stop = StopCondition::never());

  /// The same from a job whose map and visibility stages are done (job.map, job.grid and
  /// job.viewpoints set; a campaign's stitched job): the stages from the pass-by candidates on.
  /// The job's scenario is this Planner's.
  Result<Plan> plan(planner::MapJob job, const StopCondition& stop = StopCondition::never());

  /// After plan(): the map job (occupancy, grid, viewpoints), for pictures and benchmarks.
  /// After a plan() that failed once the navigability grid was built (no drivable ground, the
  /// start off navigable ground), job() still holds the maps, so that they can be written
  /// (io::write_map_outputs) for the user to pick a start.
  const planner::MapJob* job() const { return job_ ? &*job_ : nullptr; }

  /// After a plan() that reached the tour stage, on its tour problem (node 0 the start, node
  /// v + 1 the job's viewpoint v) with its arcs (those planned already are reused):
  /// tour::exhaustive (e.g. the ground truth of a benchmark), tour::evaluate, and the drive of
  /// a tour (its planned poses, not smoothed, from the start and back). Fail before that.
  Result<tour::Tour> exhaustive_tour(const tour::ExhaustiveOptions& options,
                                     const StopCondition& stop);
  Result<tour::Tour> evaluate_tour(const std::vector<int>& nodes);
  /// After a plan() that reached the tour stage: its arc table (the arcs planned, their lower
  /// bounds); null before.
  const ArcTable* arc_table() const { return arcs_.get(); }
  Result<std::vector<PathPose>> tour_drive(const std::vector<int>& nodes);

  /// Cancels a plan() running on another thread (safe to call from any thread, also from a
  /// signal handler): every stage ends at its next check; plan() returns the best plan so far
  /// with tour_status kCancelled, or StatusCode::kCancelled when there was no tour yet. A
  /// cancelled Planner stays cancelled.
  void cancel() { cancel_.store(true); }
  bool cancelled() const { return cancel_.load(); }
  /// After a plan() that failed because its time ran out in the map stage: the step it did
  /// not begin ("octree", "navigability", "visibility", "viewpoints"), else "".
  const std::string& out_of_time() const { return out_of_time_; }

 private:
  struct Run;  // one plan()'s state (planner.cpp)
  bool report(const std::string& stage, double f);
  bool report(const ProgressReport& r);
  Result<Plan> plan_job(planner::MapJobRun run, Run& r);
  Result<Plan> run_stages(Run& r, Plan plan);
  /// `merge`: colocated POIs merged (planner/poi_merge.hpp) into scenario_; not where the
  /// visibility is given (plan(MapJob): its columns are the given scenario's POIs).
  Status begin(Run& r, const StopCondition& stop, bool merge = true);
  Status tour_ready() const;
  /// A stage's control: the run's stop, and its progress mapped onto [lo, hi] of the plan's.
  StageControl control(const Run& r, double lo, double hi);
  MapStage map_stage() const;
  Status visibility_stage(Run& r, Plan& plan);
  Status pass_by_stage(Run& r, Plan& plan);
  void arc_stage(Run& r, Plan& plan);
  void store_arcs(Run& r, Plan& plan);
  bool drive_mode() const {
    return options_.observe.value_or(scenario_.observe) == ObserveMode::kDrive;
  }

  /// The scenario as given, and the one planned: with colocated POIs merged (merge_).
  Scenario input_;
  Scenario scenario_;
  PoiMerge merge_;
  PlannerOptions options_;
  Progress progress_;
  ProgressReporter reporter_;
  double reported_ = 0.0;
  std::optional<planner::MapJob> job_;
  std::unique_ptr<ArcTable> arcs_;
  std::atomic<bool> cancel_{false};
  std::string out_of_time_;
};

}  // namespace scantour::planner

namespace scantour {
// The planner's types live in scantour::planner; these names keep code written against
// scantour::Planner and friends compiling.
using planner::Plan;
using planner::PlanLeg;
using planner::Planner;
using planner::PlannerOptions;
using planner::PlanObservation;
using planner::PlanPassBy;
using planner::PlanProof;
using planner::PlanStop;
using planner::PlanSummary;
using planner::ProgressReport;
using planner::StageSeconds;
using planner::UnobservedPoi;
using planner::UnobservedReason;
}  // namespace scantour
