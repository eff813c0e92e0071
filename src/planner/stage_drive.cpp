// The stages around the tour (planner/stages.hpp): the pass-by candidates, the arc table, the
// drive-by credit and the drive.

#include <algorithm>
#include <chrono>
#include <cmath>

#include "scantour/core/duration.hpp"
#include "scantour/core/timing.hpp"
#include "scantour/motion/hybrid_astar.hpp"
#include "scantour/planner/stages.hpp"
#include "scantour/tour/drive_credit.hpp"

namespace scantour::planner {

// ---- the map and the visibility

MapStage::MapStage(Scenario scenario, MapJobOptions options)
    : scenario_(std::move(scenario)), options_(std::move(options)) {
  options_.viewpoints = false;
}

MapJobOptions MapStage::with(const StageControl& control) const {
  MapJobOptions mo = options_;
  mo.stop = control.stop;
  mo.on_step = [&control](const char* step) {
    const std::string s = step;
    ProgressReport r;
    r.stage = s == "load" ? "load" : "map";
    r.stage_fraction = s == "octree" ? 0.4 : s == "navigability" ? 0.75 : 0.0;
    control.report(r);
  };
  return mo;
}

MapJobRun MapStage::run(const std::string& scan, const StageControl& control) const {
  return run_map_job_partial(scan, scenario_, with(control));
}

MapJobRun MapStage::run(cloud::PointCloud cloud, const StageControl& control) const {
  return run_map_job_partial(std::move(cloud), scenario_, with(control));
}

MapJobRun MapStage::run(density::OccupancyMap map, std::string source,
                        const StageControl& control) const {
  return run_map_job_partial(std::move(map), std::move(source), scenario_, with(control));
}

VisibilityStage::VisibilityStage(MapJobOptions options) : options_(std::move(options)) {}

Status VisibilityStage::run(MapJob& job, const StageControl& control,
                            std::string* out_of_time) const {
  MapJobOptions mo = options_;
  mo.stop = control.stop;
  mo.on_step = [&control](const char*) {
    ProgressReport r;
    r.stage = "visibility";
    control.report(r);
  };
  return run_visibility(job, mo, out_of_time);
}

visibility::DriveObserver make_drive_observer(const MapJob& job) {
  std::vector<Vec3d> pois;
  std::vector<std::optional<Vec3d>> normals;
  for (const Poi& p : job.scenario.pois) {
    pois.push_back(p.position - job.origin);
    normals.push_back(p.normal);
  }
  return visibility::DriveObserver(
      *job.grid, *job.map, *job.occlusion, pois, normals,
      visibility::DriveObservationOptions::from_scenario(job.scenario));
}

// ---- pass-by candidates

PassByStage::PassByStage(const Scenario& scenario, const PlannerOptions& options)
    : start_(scenario.start.x, scenario.start.y),
      spacing_(options.pass_by_spacing > 0.0 ? options.pass_by_spacing
                                             : std::max(2.0, scenario.sensor.max_range / 3.0)) {}

PassByCandidates PassByStage::run(const MapJob& job, const visibility::DriveObserver& observer,
                                  const StageControl& control) const {
  const auto t0 = std::chrono::steady_clock::now();
  PassByCandidates out;
  ProgressReport r;
  r.stage = "pass_by";
  control.report(r);
  out.viewpoints =
      visibility::pass_by_viewpoints(*job.grid, observer, start_ - job.origin.head<2>(), spacing_);
  out.seconds = seconds_since(t0);
  return out;
}

void PassByStage::apply(MapJob& job, PassByCandidates candidates) {
  if (candidates.viewpoints.empty()) return;
  auto& all = *job.viewpoints;
  std::vector<std::vector<PoiId>> rows;
  for (const auto& v : all.viewpoints) rows.push_back(v.sees);
  for (auto& v : candidates.viewpoints) {
    rows.push_back(v.sees);
    all.viewpoints.push_back(std::move(v));
  }
  all.matrix = VisibilityMatrix(job.scenario.pois.size(), std::move(rows));
  // A POI a candidate sees is no longer unobservable by the visibility stage: the tour observes
  // it or says why not (one entry per POI).
  std::erase_if(all.unobserved, [&](const visibility::UnobservedPoi& u) {
    return !all.matrix.column(u.poi).empty();
  });
}

// ---- the arc table

namespace {
std::vector<Vec2d> tour_nodes(const MapJob& job) {
  std::vector<Vec2d> nodes = {Vec2d(job.scenario.start.x, job.scenario.start.y) -
                              job.origin.head<2>()};
  for (const auto& v : job.viewpoints->viewpoints) nodes.push_back(v.sensor.head<2>());
  return nodes;
}
}  // namespace

ArcTable::ArcTable(const MapJob& job, const Scenario& scenario, const PlannerOptions& options)
    : planner_(
          std::make_shared<motion::HybridAStar>(*job.grid, scenario.vehicle, options.hybrid_astar)),
      cache_(std::make_shared<tour::ArcCache>(planner_, tour_nodes(job))),
      oracle_(std::make_unique<tour::PlannerOracle>(cache_, scenario.start.yaw, options.arc_seconds,
                                                    options.arc_expansions)),
      problem_{job.viewpoints->matrix, oracle_.get()} {
  // Time as the cost: seconds at survey speed in a drive-by plan (its legs may scan), else at
  // transit speed.
  oracle_->set_open_end(scenario.end == TourEnd::kAnywhere);
  if (options.cost == CostKind::kTime)
    oracle_->set_time_cost(
        tour::TimeCost{DurationModel::from(scenario),
                       options.observe.value_or(scenario.observe) == ObserveMode::kDrive});
}

ArcTable::~ArcTable() = default;

const motion::HybridAStar& ArcTable::planner() const {
  return *planner_;
}

// ---- smoothed arcs

SmoothedArcs::SmoothedArcs(const ArcTable& arcs, const motion::SmootherOptions& options,
                           StopCondition late)
    : arcs_(&arcs), options_(options), late_(std::move(late)) {}

const std::pair<std::vector<PathPose>, motion::SmoothingStats>& SmoothedArcs::of(
    const ArcResult& a) {
  auto it = memo_.find(&a);
  if (it != memo_.end()) return it->second;
  std::vector<PathPose> p = a.path;
  motion::SmoothingStats st;
  // Past the plan's time limit the planned poses are kept as they are.
  if (late_.expired()) {
    skipped_ = true;
  } else {
    st = motion::smooth_path(p, arcs_->planner().checker(), options_);
  }
  return memo_.emplace(&a, std::make_pair(std::move(p), st)).first->second;
}

// ---- the drive-by credit

CreditStage::CreditStage(std::size_t pois) : pois_(pois) {}

CreditOutcome CreditStage::run(ArcTable& arcs, const MapJob& job, const tour::Tour& t,
                               const visibility::DriveObserver& observer, SmoothedArcs& smoothed,
                               const StageControl& control) const {
  CreditOutcome out;
  out.route = t.nodes;
  out.stop.assign(out.route.size(), 1);
  out.drive_covered.assign(pois_, 0);
  ProgressReport r;
  r.stage = "drive-by credit";
  control.report(r);
  const auto credit =
      tour::credit_drive(t.nodes,
                         {.arcs = arcs.oracle(),
                          .visibility = job.viewpoints->matrix,
                          .observer = observer,
                          .driven = [&](const ArcResult& a) -> const std::vector<PathPose>& {
                            return smoothed.path(a);
                          }},
                         control.stop);
  if (credit.arcs.size() == credit.route.size() + 1) {
    out.route = credit.route;
    out.stop = credit.stop;
    out.legs = credit.observations;
    out.drive_covered = credit.drive_covered;
    out.drops = credit.drops;
    out.applied = true;
  }
  return out;
}

// ---- the drive

DriveStage::DriveStage(const Scenario& scenario) : scenario_(&scenario) {}

namespace {

/// The stop at viewpoint `to - 1`: what it sees, what it is the first to observe (not seen
/// before, not seen from the drive), and (drive-by plans) how.
PlanStop make_stop(const MapJob& job, int to, const ArcResult& arc, double along,
                   std::vector<char>& observed, const std::vector<char>& drive_covered,
                   const visibility::DriveObserver* observer, int stop_index,
                   std::vector<PlanObservation>& observations) {
  const auto& pois = job.scenario.pois;
  const auto& v = job.viewpoints->viewpoints[static_cast<std::size_t>(to - 1)];
  PlanStop stop;
  stop.viewpoint = to - 1;
  stop.sensor = v.sensor + job.origin;
  stop.arrival_yaw = arc.arrival.yaw;
  for (PoiId q : v.sees) {
    stop.sees.push_back(pois[q.index()].id);
    if (observed[q.index()] || drive_covered[q.index()]) continue;
    observed[q.index()] = 1;
    stop.observes.push_back(pois[q.index()].id);
    if (!observer) continue;
    const Vec3d d = pois[q.index()].position - stop.sensor;
    const double inc = observer->options().quality(d, observer->normal(q), 0.0).incidence;
    observations.push_back({pois[q.index()].id, false, stop_index, -1, along, stop.sensor,
                            stop.arrival_yaw, d.norm(), inc});
  }
  return stop;
}

/// A leg the time limit left unplanned (its tour::Arc estimated): the straight line from the
/// node `at` (heading `yaw`) to `to`, with the estimate's length and cost.
std::shared_ptr<const ArcResult> straight_leg(ArcTable& arcs, int at, double yaw, int to,
                                              const tour::Arc& estimate) {
  auto r = std::make_shared<ArcResult>();
  const Vec2d a = arcs.oracle().position(at), b = arcs.oracle().position(to);
  r->status = ArcStatus::kBudgetSpent;
  r->message = "not planned: the time limit ran out first";
  r->length = estimate.length;
  r->cost = estimate.cost;
  r->arrival = Pose2{b.x(), b.y(), estimate.arrival_yaw};
  r->path = {{a.x(), a.y(), yaw, false},
             {a.x(), a.y(), estimate.arrival_yaw, false},
             {b.x(), b.y(), estimate.arrival_yaw, false}};
  return r;
}

}  // namespace

void DriveStage::run(ArcTable& arcs, const MapJob& job, const CreditOutcome& credit,
                     const visibility::DriveObserver* observer, SmoothedArcs& smoothed, Plan& plan,
                     const StageControl& control) const {
  ProgressReport report;
  report.stage = "drive";
  control.report(report);
  const auto& pois = scenario_->pois;
  const DurationModel time = DurationModel::from(*scenario_);
  plan.cost_kind = arcs.oracle().time_cost() ? CostKind::kTime : CostKind::kLength;
  std::vector<char> observed(pois.size(), 0);
  std::vector<char> reported(pois.size(), 0);
  int at = 0;
  double yaw = scenario_->start.yaw;
  std::vector<int> seq = credit.route;
  // An open route (end: anywhere) ends at its last stop: no leg back to the start.
  if (scenario_->end != TourEnd::kAnywhere || seq.empty()) seq.push_back(0);
  double along = 0.0;  // m along the drive's poses
  std::pair<std::vector<PathPose>, motion::SmoothingStats> straight;
  for (std::size_t k = 0; k < seq.size(); ++k) {
    const int to = seq[k];
    const bool estimated = k < credit.provisional.size() && credit.provisional[k].estimated;
    const auto arc = estimated ? straight_leg(arcs, at, yaw, to, credit.provisional[k])
                               : arcs.oracle().full_arc(at, yaw, to);
    PlanLeg leg;
    leg.planned = !estimated;
    leg.length = arc->length;
    const bool enters_stop = to != 0 && credit.stop[k];
    leg.cost = arcs.oracle().cost_of(*arc, enters_stop);
    leg.gear_changes = arc->gear_changes;
    leg.first_pose = plan.drive.size();
    if (estimated) straight.first = arc->path;
    const auto& [path, smoothing] = estimated ? straight : smoothed.of(*arc);
    plan.smoothing += smoothing;
    for (std::size_t i = plan.drive.empty() ? 0 : 1; i < path.size(); ++i)
      plan.drive.push_back(path[i]);
    leg.last_pose = plan.drive.empty() ? 0 : plan.drive.size() - 1;
    if (k < credit.legs.size())
      for (const auto& o : credit.legs[k]) {
        if (reported[o.poi.index()]) continue;
        leg.surveying = true;
        reported[o.poi.index()] = observed[o.poi.index()] = 1;
        plan.observations.push_back({pois[o.poi.index()].id, true, -1, static_cast<int>(k),
                                     along + o.along, o.eye + job.origin, o.yaw, o.range,
                                     o.incidence});
      }
    along += motion::path_length(path);
    const PathMotion moved = measure_path(path);
    leg.duration = time.drive_seconds(moved, leg.surveying);
    plan.driving_seconds += moved.length() / time.speed(leg.surveying);
    plan.gear_change_seconds += moved.gear_changes * time.gear_change_seconds;
    if (enters_stop) plan.stop_seconds += time.stop_seconds;
    plan.legs.push_back(leg);
    plan.length += leg.length;
    plan.cost += leg.cost;
    if (to != 0 && !credit.stop[k]) {
      plan.pass_by.push_back(
          {to - 1,
           job.viewpoints->viewpoints[static_cast<std::size_t>(to - 1)].sensor + job.origin});
    } else if (to != 0) {
      plan.legs.back().stop = static_cast<int>(plan.stops.size());
      plan.stops.push_back(make_stop(job, to, *arc, along, observed, credit.drive_covered, observer,
                                     static_cast<int>(plan.stops.size()), plan.observations));
    }
    at = to;
    yaw = arc->arrival.yaw;
  }
  plan.overhead_seconds = time.shift_overhead_seconds;
  plan.duration =
      plan.driving_seconds + plan.gear_change_seconds + plan.stop_seconds + plan.overhead_seconds;
}

}  // namespace scantour::planner
