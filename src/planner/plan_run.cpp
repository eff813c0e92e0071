// Planner, after the map stage: the visibility, pass-by and arc stages (read back from stored
// artefacts where their manifests match), then the tour, the proof, the drive-by credit and
// the drive.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "planner_run.hpp"
#include "scantour/core/text.hpp"
#include "scantour/core/timing.hpp"
#include "scantour/motion/curves.hpp"
#include "scantour/planner/planner.hpp"
#include "scantour/planner/shifts.hpp"
#include "scantour/planner/stages.hpp"

namespace scantour::planner {
namespace {

using Clock = std::chrono::steady_clock;

/// A stage's progress sink: its stage_fraction mapped onto [lo, hi] of the whole plan.
template <class Report>
std::function<bool(const ProgressReport&)> sink(Report report, double lo, double hi) {
  return [report, lo, hi](const ProgressReport& p) {
    ProgressReport q = p;
    q.fraction = lo + (hi - lo) * p.stage_fraction;
    return report(q);
  };
}

/// A stored stage that could not be read back: why, for StageRun::detail.
std::string unreadable(const Status& s) {
  return "stored stage not read (" + s.message() + "); computed";
}

}  // namespace

Result<Plan> Planner::plan_job(MapJobRun run, Run& r) {
  job_.reset();
  if (run.job) job_.emplace(std::move(*run.job));
  out_of_time_ = run.out_of_time;
  if (!run.status.ok()) return run.status;
  if (r.stop.cancelled()) return cancelled_in("map");
  // A map read back was not checked against this vehicle's curves (its key has no radius).
  if (job_->grid)
    if (auto s = motion::check_turning_radius(scenario_.vehicle.min_turning_radius,
                                              job_->grid->geometry());
        !s.ok())
      return s.with_context(job_->source);
  Plan plan;
  plan.method = options_.method;
  plan.seed = options_.seed;
  plan.pois = scenario_.pois.size();
  plan.stages.push_back({"map", r.from_artefacts,
                         job_->times.load + job_->times.octree + job_->times.navigability,
                         job_->source});
  // A map read back was checked against its scenario when it was made, not against this one.
  if (r.from_artefacts && !r.visibility_given) {
    Box3d b = job_->map->occupied_bounds();
    b.min += job_->origin;
    b.max += job_->origin;
    if (auto s = scenario_.validate_against(b, 0.5 * scenario_.sensor.max_range); !s.ok())
      return s.with_context(job_->source);
  }
  // A map read back carries no start suggestions: where the start is off navigable ground,
  // the visibility stage names the nearest navigable cells.
  if (options_.reachable_from_start && job_->start_suggestions.empty())
    job_->start_suggestions = start_suggestions(*job_);
  // The start checked with the drive planner's own footprint check before any work: a start the
  // vehicle cannot leave is an input error naming the nearest free poses.
  if (options_.reachable_from_start)
    if (auto s = check_start_pose(*job_, options_.hybrid_astar.heading_bins); !s.ok()) return s;
  if (auto s = visibility_stage(r, plan); !s.ok()) return s;
  plan.seconds.load = job_->times.load;
  plan.seconds.octree = job_->times.octree;
  plan.seconds.navigability = job_->times.navigability;
  plan.seconds.visibility = job_->times.occlusion_build + job_->times.viewpoints;
  // Drive-by plans: the sensor along the drive, and the pass-by candidates among the viewpoints.
  plan.observe = options_.observe.value_or(scenario_.observe);
  if (plan.observe == ObserveMode::kDrive) {
    if (!job_->occlusion)
      if (auto s = build_occlusion(*job_, options_.map_job_options()); !s.ok()) return s;
    r.observer.emplace(make_drive_observer(*job_));
    if (options_.pass_by)
      if (auto s = pass_by_stage(r, plan); !s.ok()) return s;
  }
  const auto& vs = *job_->viewpoints;
  for (const auto& u : vs.unobserved)
    plan.unobserved.push_back({scenario_.pois[u.poi.index()].id, to_reason(u.reason), u.message});
  if (!report("tour", 0.3)) return cancelled_in("tour");
  arc_stage(r, plan);
  auto result = run_stages(r, std::move(plan));
  if (result.ok()) {
    expand_plan(merge_, input_, *result);
    if (merge_.any()) result->merge_tolerance = merge_.tolerance;
    if (auto s = check_consistency(*result); !s.ok()) return s;
  }
  return result;
}

Status detail::visibility_stage(const std::optional<ArtefactStore>& store, const std::string* key,
                                MapJob& job, const VisibilityStage& stage,
                                const StageControl& control, std::string* out_of_time,
                                StageRun& run) {
  const auto t0 = Clock::now();
  run.stage = "visibility";
  if (store && key && store->matches("visibility", *key)) {
    auto vs = store->read_visibility(*key, job.scenario.pois.size());
    if (vs.ok()) {
      job.viewpoints.emplace(std::move(vs).value());
      run.reused = true;
    } else {
      run.detail = unreadable(vs.status());
    }
  }
  std::string note = run.detail;
  if (!run.reused) {
    if (auto s = stage.run(job, control, out_of_time); !s.ok()) return s;
    if (store && key)
      if (auto s = store->write_visibility(*key, *job.viewpoints); !s.ok())
        note += (note.empty() ? "" : "; ") + std::string("not stored: ") + s.message();
  }
  run.detail = std::to_string(job.viewpoints->viewpoints.size()) + " viewpoints" +
               (note.empty() ? "" : "; " + note);
  run.seconds = seconds_since(t0);
  return Status::Ok();
}

Status Planner::visibility_stage(Run& r, Plan& plan) {
  StageRun run;
  if (r.visibility_given) {
    plan.stages.push_back({"visibility", true, 0.0, "given"});
    return Status::Ok();
  }
  if (auto s = detail::visibility_stage(r.store, r.keys ? &r.keys->visibility : nullptr, *job_,
                                        VisibilityStage(options_.map_job_options()),
                                        control(r, 0.2, 0.25), &out_of_time_, run);
      !s.ok())
    return s;
  plan.stages.push_back(std::move(run));
  return Status::Ok();
}

Status Planner::pass_by_stage(Run& r, Plan& plan) {
  const auto t0 = Clock::now();
  StageRun run{"pass_by", false, 0.0, ""};
  PassByCandidates c;
  if (r.store && r.keys && r.store->matches("pass_by", r.keys->pass_by)) {
    auto stored = r.store->read_pass_by(r.keys->pass_by);
    if (stored.ok()) {
      c.viewpoints = std::move(stored).value();
      run.reused = true;
    } else {
      run.detail = unreadable(stored.status());
    }
  }
  if (!run.reused) {
    const PassByStage stage(scenario_, options_);
    c = stage.run(*job_, *r.observer,
                  {r.stop, sink([this](const ProgressReport& p) { return report(p); }, 0.25, 0.3)});
    // The places the car cannot drive into go, as the viewpoints' do (drop_shut_in).
    const auto shut =
        shut_in_flags(*job_, c.viewpoints, options_.hybrid_astar, options_.threads, r.stop);
    std::vector<visibility::Viewpoint> kept;
    for (std::size_t k = 0; k < shut.size(); ++k)
      if (!shut[k]) kept.push_back(std::move(c.viewpoints[k]));
    c.viewpoints = std::move(kept);
    if (r.store && r.keys)
      if (auto s = r.store->write_pass_by(r.keys->pass_by, c.viewpoints); !s.ok())
        run.detail += (run.detail.empty() ? "" : "; ") + std::string("not stored: ") + s.message();
  }
  plan.pass_by_candidates = c.viewpoints.size();
  run.detail = std::to_string(c.viewpoints.size()) + " candidates" +
               (run.detail.empty() ? "" : "; " + run.detail);
  PassByStage::apply(*job_, std::move(c));
  run.seconds = seconds_since(t0);
  plan.seconds.visibility += run.seconds;
  plan.stages.push_back(std::move(run));
  return Status::Ok();
}

void Planner::arc_stage(Run& r, Plan& plan) {
  const auto t0 = Clock::now();
  arcs_ = std::make_unique<ArcTable>(*job_, scenario_, options_);
  plan.cost_kind = options_.cost;
  const std::size_t n = arcs_->num_nodes();
  plan.arcs_full_graph = n * (n - 1) / 2;
  StageRun run{"arcs", false, 0.0, ""};
  if (r.store && r.keys && r.store->matches("arcs", r.keys->arcs)) {
    auto stored = r.store->read_arcs(r.keys->arcs, n);
    if (stored.ok()) {
      run.detail = std::to_string(stored->size()) + " arcs read";
      arcs_->cache().offer(std::move(stored).value());
      run.reused = true;
    } else {
      run.detail = unreadable(stored.status());
    }
  }
  run.seconds = seconds_since(t0);
  plan.stages.push_back(std::move(run));
}

void Planner::store_arcs(Run& r, Plan& plan) {
  auto it = std::find_if(plan.stages.begin(), plan.stages.end(),
                         [](const StageRun& s) { return s.stage == "arcs"; });
  if (it != plan.stages.end()) {
    const tour::ArcCache& cache = arcs_->cache();
    it->detail += (it->detail.empty() ? "" : ", ") + std::to_string(cache.offered_used()) +
                  " of them used, " + std::to_string(cache.planned() - cache.offered_used()) +
                  " planned";
  }
  if (!r.store || !r.keys) return;
  // The table grows with every run; a failure to store it loses nothing of the plan.
  if (auto s = r.store->write_arcs(r.keys->arcs, arcs_->cache());
      !s.ok() && it != plan.stages.end())
    it->detail += "; not stored: " + s.message();
}

}  // namespace scantour::planner

namespace scantour::planner {
namespace {

std::string xy(const Vec2d& local, const Vec3d& origin) {
  char b[64];
  std::snprintf(b, sizeof b, "(%.2f, %.2f)", local.x() + origin.x(), local.y() + origin.y());
  return b;
}

/// The first cell from `from` towards `to` (steps of half a cell) that fails `blocks`.
template <class Blocks>
std::optional<Vec2d> first_on_line(const GridGeometry& g, const Vec2d& from, const Vec2d& to,
                                   Blocks blocks) {
  const double len = (to - from).norm(), step = 0.5 * g.resolution;
  for (double s = 0.0; s <= len; s += step) {
    const Vec2d p = len > 0.0 ? Vec2d(from + (to - from) * (s / len)) : from;
    const auto c = g.cell_of(p.x(), p.y());
    if (c && blocks(c->first, c->second)) return g.center(c->first, c->second);
  }
  return std::nullopt;
}

/// Why no drive reaches POI q's viewpoints: the one nearest the start (scan frame) and the cell
/// that blocks it: where the footprint fits in no heading, the nearest cell that is not free
/// ground; else the first cell on the straight line from it towards the start that the vehicle
/// cannot pass (too little clearance, an obstacle or unscanned ground).
std::string why_no_drive(const MapJob& job, const motion::HybridAStar& astar,
                         const VisibilityMatrix& m, PoiId q, int bins) {
  const auto& vps = job.viewpoints->viewpoints;
  const Vec2d start = Vec2d(job.scenario.start.x, job.scenario.start.y) - job.origin.head<2>();
  const auto col = m.column(q);
  std::size_t v = col.front().index();
  for (ViewpointId c : col)
    if ((vps[c.index()].sensor.head<2>() - start).norm() < (vps[v].sensor.head<2>() - start).norm())
      v = c.index();
  const Vec2d at = vps[v].sensor.head<2>();
  const density::NavigabilityGrid& g = *job.grid;
  const GridGeometry& geo = g.geometry();
  std::string s = "no drive from the start reaches the " + std::to_string(col.size()) +
                  " viewpoint(s) that see it; the nearest to the start, at " + xy(at, job.origin);
  bool fits = false;
  for (int k = 0; k < bins && !fits; ++k)
    fits = astar.checker().free(at.x(), at.y(), -M_PI + (k + 0.5) * 2.0 * M_PI / bins);
  if (!fits) {
    const double reach = std::hypot(job.scenario.vehicle.length, job.scenario.vehicle.width);
    std::optional<Vec2d> near;
    for (double r = 0.0; r <= reach && !near; r += 0.5 * geo.resolution)
      for (int a = 0; a < 64 && !near; ++a) {
        const Vec2d p = at + r * Vec2d(std::cos(a * M_PI / 32), std::sin(a * M_PI / 32));
        const auto c = geo.cell_of(p.x(), p.y());
        if (!c || g.state(c->first, c->second) != density::Traversability::kFree)
          near = c ? geo.center(c->first, c->second) : p;
      }
    s += ", is one where the vehicle's footprint fits in no heading (the drive's goal check)";
    if (near)
      s += "; the cell that blocks it, the nearest that is not free ground, is at " +
           xy(*near, job.origin);
    return s;
  }
  const auto blocked =
      first_on_line(geo, at, start, [&](int i, int j) { return !g.passable(i, j); });
  s += ", lies on ground the hybrid A* found no way to";
  if (blocked)
    s += "; on the straight line from it to the start, the first cell the vehicle cannot pass is "
         "at " +
         xy(*blocked, job.origin);
  else
    s += " (the straight line to the start is passable: the footprint cannot turn or pass "
         "somewhere along the way)";
  return s;
}

/// The POIs a viewpoint sees but the tour leaves unobserved: for want of a drive or of time.
void unobserved_by_tour(const Scenario& sc, const VisibilityMatrix& m, const tour::Tour& t,
                        double tour_seconds, const MapJob& job, const ArcTable& arcs, int bins,
                        Plan& plan) {
  if (!t.feasible()) {
    // No tour: every POI a viewpoint sees stays unobserved for want of a drive.
    const bool out_of_time = t.status == tour::TourStatus::kBudgetSpent;
    for (std::size_t q = 0; q < sc.pois.size(); ++q)
      if (!m.column(PoiId(q)).empty())
        plan.unobserved.push_back(
            {sc.pois[q].id, out_of_time ? UnobservedReason::kTimeLimit : UnobservedReason::kNoDrive,
             out_of_time
                 ? "the tour stage's time limit (" + seconds_text(tour_seconds) +
                       ") ran out before every leg of a tour was planned"
                 : why_no_drive(job, arcs.planner(), m, PoiId(q), bins) + " (" + t.message + ")"});
    return;
  }
  for (PoiId q : t.unobserved) {
    if (m.column(q).empty()) continue;  // already reported by the visibility stage
    plan.unobserved.push_back({sc.pois[q.index()].id, UnobservedReason::kNoDrive,
                               why_no_drive(job, arcs.planner(), m, q, bins)});
  }
}

/// The stop-and-go tour's length (every node a stop), beside a drive-by plan's.
double stop_and_go_length(ArcTable& arcs, const tour::Tour& t, double start_yaw) {
  double length = 0.0;
  int at = 0;
  double y = start_yaw;
  for (std::size_t k = 0; k <= t.nodes.size(); ++k) {
    const int to = k < t.nodes.size() ? t.nodes[k] : 0;
    const auto arc = arcs.oracle().full_arc(at, y, to);
    length += arc->length;
    y = arc->arrival.yaw;
    at = to;
  }
  return length;
}

/// The plan's time limit ended the tour stage's budget: unless a proof settled the tour
/// (optimal, or no tour exists), the limit cut it short, and the tour found so far is what
/// budget_spent says it is (a finished descent is a local optimum of a search that was not let
/// finish).
void cut_short_in_tour(tour::TourStatus status, Plan& plan) {
  if (status == tour::TourStatus::kOptimal || status == tour::TourStatus::kInfeasible) return;
  plan.time_limit_hit = "tour";
  plan.tour_status = tour::TourStatus::kBudgetSpent;
}

}  // namespace

Result<Plan> Planner::run_stages(Run& r, Plan plan) {
  const auto t_tour = Clock::now();
  // What the caller needs after plan() (the pictures), kept back from the time limit.
  if (const auto left = r.stop.remaining_seconds();
      left && options_.output_seconds_per_cell > 0 && job_->grid) {
    const double keep =
        std::min(*left / 2.0, options_.output_seconds_per_cell *
                                  static_cast<double>(job_->grid->geometry().size()));
    r.stop = StopCondition::any_of({r.stop, StopCondition::after_seconds(*left - keep)});
  }
  auto to_plan = [this](const ProgressReport& p) { return report(p); };
  // The tour stage's own limit, and at most 90% of what is left of the plan's (the rest for
  // the drive). The cancel flag reaches every search in it.
  const double tour_seconds = r.budget_seconds(options_.tour_seconds, 0.9);
  const StopCondition tour_stop = r.stage_stop(tour_seconds);
  const std::size_t candidates = job_->viewpoints->viewpoints.size() - plan.pass_by_candidates;
  const TourStage tour_stage(scenario_, options_, candidates,
                             plan.observe == ObserveMode::kDrive && r.observer);
  TourOutcome outcome = tour_stage.run(*arcs_, {tour_stop, sink(to_plan, 0.3, 0.75)});
  tour::Tour t = std::move(outcome.tour);
  plan.local_search_cost = outcome.local_search_cost;
  plan.stages.push_back({"tour", false, outcome.seconds, tour::to_string(t.status)});
  const ProofStage proof(options_);
  // The proof's budget: its own seconds when given (with the plan's stop), else a tenth of the
  // tour stage's (within what is left of it).
  const double proof_seconds = options_.prove_seconds.value_or(0.1 * tour_seconds);
  if (!r.stop.cancelled() && proof.applies(*arcs_, t) && !tour_stop.expired())
    plan.proof.skipped = proof.skip_reason(*arcs_, proof_seconds);
  if (!r.stop.cancelled() && proof.applies(*arcs_, t) && !tour_stop.expired() &&
      plan.proof.skipped.empty() && report("proof", 0.75)) {
    // Its steps and the cancel flag bound it too.
    const StopCondition proof_stop =
        (options_.prove_seconds
             ? r.stage_stop(*options_.prove_seconds)
             : StopCondition::any_of({tour_stop, StopCondition::after_seconds(proof_seconds)}))
            .with_iterations(options_.prove_steps);
    // Without a proof budget of its own, the tenth of the tour stage becomes a count of new
    // arcs (deterministic), the clock only its guard; with prove_seconds the clock decides.
    const std::size_t max_arcs =
        options_.prove_seconds ? options_.prove_arcs : proof.arc_budget(*arcs_, proof_seconds);
    ProofOutcome po =
        proof.run(*arcs_, std::move(t), {proof_stop, sink(to_plan, 0.75, 0.88)}, max_arcs);
    plan.seconds.proof = po.seconds;
    plan.proof = po.proof;
    t = std::move(po.tour);
    plan.stages.push_back({"proof", false, po.seconds, tour::to_string(po.proof.status)});
  }
  bool cancelled = r.stop.cancelled();
  if (cancelled && !t.feasible()) return cancelled_in(plan.proof.ran ? "proof" : "tour");
  plan.seconds.tour = seconds_since(t_tour) - plan.seconds.proof;
  plan.tour_status = cancelled ? tour::TourStatus::kCancelled : t.status;
  if (!cancelled && tour_seconds < options_.tour_seconds && tour_stop.expired())
    cut_short_in_tour(t.status, plan);
  // The bound and gap are the tour's, of its own cost (the stop-and-go tour's in a drive-by
  // plan, whose drive costs less where the credit dropped stops).
  plan.bound = t.feasible() ? t.bound : 0.0;
  plan.gap = t.gap();
  plan.bound_method = t.bound_method;
  plan.stop_and_go_cost = t.feasible() ? t.cost : 0.0;
  plan.arcs_planned = arcs_->cache().planned();
  unobserved_by_tour(scenario_, job_->viewpoints->matrix, t, tour_seconds, *job_, *arcs_,
                     options_.hybrid_astar.heading_bins, plan);
  if (!t.feasible()) {
    store_arcs(r, plan);
    plan.seconds.total = seconds_since(r.t0);
    return plan;
  }
  cancelled = r.stop.cancelled();

  // The drive: the cached arcs of the tour, leg by leg with the arrival headings; past the
  // plan's stop (time or cancel) the planned poses are kept unsmoothed.
  const auto t_drive = Clock::now();
  SmoothedArcs smoothed(*arcs_, options_.smoothing, r.stop);
  CreditOutcome credit;
  credit.route = t.nodes;
  credit.stop.assign(t.nodes.size(), 1);
  credit.drive_covered.assign(scenario_.pois.size(), 0);
  // Legs the time limit left unplanned: the drive takes them as straight lines, and the
  // drive-by credit (which drives every leg) is not tried.
  if (t.estimated_legs) credit.provisional = t.legs;
  if (r.observer && !cancelled && !t.estimated_legs) {
    report("drive-by credit", 0.85);
    const CreditStage stage(scenario_.pois.size());
    const StopCondition credit_stop =
        r.stage_stop(r.budget_seconds(std::max(1.0, 0.25 * options_.tour_seconds), 0.8));
    const auto t_credit = Clock::now();
    credit =
        stage.run(*arcs_, *job_, t, *r.observer, smoothed, {credit_stop, sink(to_plan, 0.85, 0.9)});
    cancelled = r.stop.cancelled();
    if (!cancelled && smoothed.skipped() && plan.time_limit_hit.empty())
      plan.time_limit_hit = "smoothing";
    if (!cancelled && r.stop.expired() && plan.time_limit_hit.empty())
      plan.time_limit_hit = "drive-by credit";
    plan.drive_credit_drops = credit.drops;
    plan.arcs_planned = arcs_->cache().planned();
    plan.stop_and_go_stops = t.nodes.size();
    plan.stop_and_go_length = stop_and_go_length(*arcs_, t, scenario_.start.yaw);
    plan.stages.push_back({"drive_credit", false, seconds_since(t_credit),
                           std::to_string(credit.drops) + " viewpoints dropped"});
  }
  DriveStage(scenario_).run(*arcs_, *job_, credit, r.observer ? &*r.observer : nullptr, smoothed,
                            plan, {r.stop, sink(to_plan, 0.9, 0.9)});
  cancelled = cancelled || r.stop.cancelled();
  if (!cancelled && smoothed.skipped() && plan.time_limit_hit.empty())
    plan.time_limit_hit = "smoothing";
  if (cancelled) plan.tour_status = tour::TourStatus::kCancelled;
  // The fleet's shifts (scenario `vehicles:`), cut from the drive.
  if (auto s = split_into_shifts(scenario_, job_->origin, plan); !s.ok()) return s;
  plan.seconds.drive = seconds_since(t_drive);
  plan.stages.push_back({"drive", false, plan.seconds.drive, ""});
  store_arcs(r, plan);
  plan.seconds.total = seconds_since(r.t0);
  report("done", 1.0);
  return plan;
}

}  // namespace scantour::planner
