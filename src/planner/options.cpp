// PlannerOptions: its checks, and the options of the stages it makes (one place, so that what
// validate() checks is what the stages run with).

#include <algorithm>
#include <cmath>
#include <numbers>

#include "scantour/core/duration.hpp"
#include "scantour/planner/planner.hpp"

namespace scantour::planner {

MapJobOptions PlannerOptions::map_job_options() const {
  MapJobOptions mo;
  mo.resolution = resolution;
  mo.threads = threads;
  mo.clean = clean;
  mo.reachable_from_start = reachable_from_start;
  mo.cluster_block = cluster_block;
  mo.observe = observe;
  mo.hybrid_astar = hybrid_astar;
  return mo;
}

tour::SearchOptions PlannerOptions::search_options(const Scenario& scenario, std::size_t candidates,
                                                   bool drive) const {
  tour::SearchOptions so;
  so.seed = seed;
  so.iterations =
      search_iterations ? search_iterations : std::clamp<std::size_t>(4 * candidates, 500, 20000);
  so.refine_arcs = refine_arcs;
  // Drive-by plans: the drive-by credit re-plans legs after the search, and a tour with
  // pass-by candidates has more near-equal choices; half the real arcs keep the stage's cost
  // near the stop model's (measured in bench_plan).
  if (drive) so.refine_share = 0.5;
  so.threads = threads;
  // Turning back at a stop costs about a half circle of the turning radius (or a three-point
  // turn, which the penalties of reversing make no cheaper).
  so.turn_weight =
      turn_weight >= 0.0 ? turn_weight : std::numbers::pi * scenario.vehicle.min_turning_radius;
  // Time as the cost: the turn's metres at the speed the search's arcs are driven at.
  if (cost == CostKind::kTime)
    so.turn_weight /= DurationModel::from(scenario).speed(observe.value_or(scenario.observe) ==
                                                          ObserveMode::kDrive);
  return so;
}

tour::ExhaustiveOptions PlannerOptions::proof_options() const {
  tour::ExhaustiveOptions eo;
  eo.max_new_arcs = prove_arcs;
  return eo;
}

Status PlannerOptions::validate() const {
  if (threads < 1 || threads > 256) return Status::Invalid("planner: threads must be 1 to 256");
  if (arc_expansions < 1) return Status::Invalid("planner: arc_expansions must be >= 1");
  if (!(arc_seconds > 0.0) || !std::isfinite(arc_seconds))
    return Status::Invalid("planner: arc_seconds must be > 0");
  if (!std::isfinite(turn_weight)) return Status::Invalid("planner: turn_weight must be finite");
  if (!(tour_seconds > 0.0) || !std::isfinite(tour_seconds))
    return Status::Invalid("planner: tour_seconds must be > 0");
  if (prove_max_nodes < 0) return Status::Invalid("planner: prove_max_nodes must be >= 0");
  if (prove_seconds && (!(*prove_seconds > 0.0) || !std::isfinite(*prove_seconds)))
    return Status::Invalid("planner: prove_seconds must be > 0 and finite");
  if (time_limit && (!(*time_limit > 0.0) || !std::isfinite(*time_limit)))
    return Status::Invalid("planner: time_limit must be > 0 and finite");
  if (resolution && (!(*resolution > 0.0) || !std::isfinite(*resolution)))
    return Status::Invalid("planner: resolution must be > 0");
  if (!(pass_by_spacing >= 0.0) || !std::isfinite(pass_by_spacing))
    return Status::Invalid("planner: pass_by_spacing must be >= 0 (0: a third of the range)");
  if (auto st = smoothing.validate(); !st.ok()) return st.with_context("planner");
  if (auto s = clean.validate(); !s.ok()) return s.with_context("planner: clean");
  if (auto s = hybrid_astar.validate(); !s.ok()) return s.with_context("planner");
  if (auto s = map_job_options().validate(); !s.ok()) return s.with_context("planner");
  // The search's and the proof's options as the stages make them (any scenario: the turn
  // weight it would take from the vehicle is >= 0 by the vehicle's own checks).
  if (auto s = search_options(Scenario{}, 0, false).validate(); !s.ok())
    return s.with_context("planner");
  if (auto s = proof_options().validate(); !s.ok()) return s.with_context("planner: proof");
  return Status::Ok();
}

}  // namespace scantour::planner
