// The tour and proof stages (planner/stages.hpp).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "scantour/core/timing.hpp"
#include "scantour/planner/stages.hpp"
#include "scantour/tour/search.hpp"

namespace scantour::planner {
namespace {

using Clock = std::chrono::steady_clock;

/// Hybrid A* expansions a second, a conservative rate (a busy 2-core machine), for the
/// proof's estimate.
constexpr double kExpansionsPerSecond = 35e3;
/// Headings a proof plans the arc of a pair in, about.
constexpr std::size_t kHeadingsPerPair = 3;

/// Maps the search's progress onto the tour stage, at most ten reports a second: descent, the
/// rounds to 55%, the refinement with real arcs to 100%. Each phase's share done is the larger
/// of its own measure (rounds, real arcs of the budget) and its time of the time it may still
/// take; the seconds left are the phase's time so far scaled by its share left, capped by the
/// stage's time limit.
class SearchReporter {
 public:
  SearchReporter(const StageControl& control, std::size_t iterations)
      : control_(&control), iterations_(iterations) {}

  void operator()(const tour::SearchProgress& sp) {
    const auto now = Clock::now();
    const std::string phase = sp.phase;
    if (phase != phase_) {
      phase_ = phase;
      phase_t0_ = now;
    } else if (now - last_ < std::chrono::milliseconds(100)) {
      return;
    }
    last_ = now;
    const double in_phase = seconds_since(phase_t0_);
    const double budget_left = control_->stop.remaining_seconds().value_or(INFINITY);
    double pf = sp.fraction;
    if (phase == "refine" && std::isfinite(budget_left) && in_phase + budget_left > 0)
      pf = std::max(pf, in_phase / (in_phase + budget_left));
    ProgressReport r;
    r.stage = "tour";
    r.stage_fraction = phase == "descent"  ? 0.0
                       : phase == "rounds" ? 0.05 + 0.5 * pf
                                           : 0.55 + 0.45 * pf;
    // The rounds leave the refinement at least half the time that is left.
    const double phase_left = phase == "rounds" ? 0.5 * budget_left : budget_left;
    // An estimate only once the phase has run long enough to make one (none as it starts).
    if (phase != "descent" && pf > 0.02 && in_phase > 0.2)
      r.seconds_left = std::min(phase_left, in_phase * (1.0 - pf) / pf);
    std::ostringstream d;
    d << std::fixed << std::setprecision(1);
    // No tour yet: no "best 0.0".
    const bool has_best = std::isfinite(sp.best_cost) && sp.best_cost > 0.0;
    if (phase == "rounds") {
      d << "round " << sp.round;
      if (iterations_) d << "/" << iterations_;
      if (has_best) d << ", best " << sp.best_cost;
    } else if (phase == "refine") {
      d << "real arcs";
      if (has_best) d << ", best " << sp.best_cost;
    } else {
      d << "first tour";
    }
    r.detail = d.str();
    control_->report(r);
  }

 private:
  const StageControl* control_;
  std::size_t iterations_;
  std::string phase_;
  Clock::time_point phase_t0_ = Clock::now();
  Clock::time_point last_ = Clock::now() - std::chrono::seconds(1);
};

/// The proof's progress: the share done is the largest of steps, new arcs and time, each of
/// its budget; at most ten reports a second.
class ProofReporter {
 public:
  ProofReporter(const StageControl& control, const PlannerOptions& options,
                const tour::ArcCache& cache)
      : control_(&control), options_(&options), cache_(&cache), arcs0_(cache.planned()) {}

  void operator()(std::size_t steps, std::size_t tours) {
    const auto now = Clock::now();
    if (now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    const double elapsed = seconds_since(t0_);
    const double left = control_->stop.remaining_seconds().value_or(INFINITY);
    auto share = [](double used, double budget) {
      return budget > 0 ? std::min(1.0, used / budget) : 0.0;
    };
    double f = share(static_cast<double>(steps), static_cast<double>(options_->prove_steps));
    f = std::max(f, share(static_cast<double>(cache_->planned() - arcs0_),
                          static_cast<double>(options_->prove_arcs)));
    if (std::isfinite(left)) f = std::max(f, share(elapsed, elapsed + left));
    ProgressReport r;
    r.stage = "proof";
    r.stage_fraction = f;
    if (f > 0.02 && elapsed > 0.2) r.seconds_left = std::min(left, elapsed * (1.0 - f) / f);
    r.detail = std::to_string(steps) + " steps, " + std::to_string(tours) + " tours";
    control_->report(r);
  }

 private:
  const StageControl* control_;
  const PlannerOptions* options_;
  const tour::ArcCache* cache_;
  std::size_t arcs0_;
  Clock::time_point t0_ = Clock::now();
  Clock::time_point last_ = Clock::now() - std::chrono::seconds(1);
};

}  // namespace

TourStage::TourStage(const Scenario& scenario, const PlannerOptions& options,
                     std::size_t candidates, bool drive)
    : options_(options), search_(options.search_options(scenario, candidates, drive)) {}

tour::Tour TourStage::run_ours(ArcTable& arcs, const StageControl& control) const {
  tour::SearchOptions so = search_;
  SearchReporter reporter(control, so.iterations);
  so.progress = [&reporter](const tour::SearchProgress& sp) { reporter(sp); };
  return tour::search(arcs.problem(), so, control.stop);
}

TourOutcome TourStage::run(ArcTable& arcs, const StageControl& control) const {
  const auto t0 = Clock::now();
  TourOutcome out;
  tour::Tour& t = out.tour;
  arcs.oracle().set_stop(control.stop);
  if (arcs.num_nodes() <= 1) {
    t.status = tour::TourStatus::kInfeasible;
    t.message = "no viewpoint sees any POI";
  } else if (options_.method == Method::kPaper) {
    t = tour::solve_paper(arcs.problem(), {tour::CoverageState::Update::kPaper});
    if (t.feasible()) t = tour::two_opt(arcs.problem(), t, control.stop);
    if (t.feasible()) {
      tour::CoverageProblem seen = tour::observed_only(arcs.problem(), t.nodes);
      const auto lb = tour::lower_bound(seen, t.cost, control.stop);
      t.bound = lb.value;  // never cut to the cost: check_consistency() reports one above it
      t.bound_method = lb.method;
    }
  } else {
    t = run_ours(arcs, control);
    if (t.feasible()) out.local_search_cost = t.cost;
  }
  arcs.oracle().clear_stop();
  out.seconds = seconds_since(t0);
  return out;
}

ProofStage::ProofStage(const PlannerOptions& options) : options_(options) {}

bool ProofStage::applies(ArcTable& arcs, const tour::Tour& t) const {
  const std::size_t viewpoints = arcs.num_nodes() - 1;
  return options_.method == Method::kOurs && t.feasible() &&
         t.status != tour::TourStatus::kOptimal && tour::covers(arcs.problem(), t.nodes) &&
         options_.prove_steps > 0 && static_cast<int>(viewpoints) <= options_.prove_max_nodes;
}

ProofStage::Estimate ProofStage::estimate(ArcTable& arcs) const {
  // The proof's nodes: the start and every candidate that sees a POI (the others never add
  // coverage, so no tour of the proof visits them).
  const auto& vis = arcs.problem().visibility;
  const std::size_t n = arcs.num_nodes();
  std::vector<char> in(n, 0);
  in[0] = 1;
  std::size_t m = 1;
  for (std::size_t v = 1; v < n; ++v)
    if (!vis.row(ViewpointId(v - 1)).empty()) {
      in[v] = 1;
      ++m;
    }
  // The ordered pairs of them planned already in some heading.
  std::vector<char> done(n * n, 0);
  std::size_t planned_pairs = 0, planned = 0;
  double expansions = 0.0;
  // Only the arcs asked for so far: arcs offered from a store, and not asked for yet, would
  // make a run from stored stages decide otherwise than the run that stored them.
  for (const auto& [key, arc] : arcs.cache().planned_arcs(/*with_offered=*/false)) {
    expansions += static_cast<double>(arc->expansions);
    ++planned;
    if (key >> 63) continue;  // from a start pose, not a node
    int from = 0, bin = 0, to = 0;
    tour::ArcCache::key_parts(key, from, bin, to);
    if (from < 0 || to < 0 || static_cast<std::size_t>(from) >= n ||
        static_cast<std::size_t>(to) >= n || !in[static_cast<std::size_t>(from)] ||
        !in[static_cast<std::size_t>(to)])
      continue;
    char& d = done[static_cast<std::size_t>(from) * n + static_cast<std::size_t>(to)];
    planned_pairs += d == 0;
    d = 1;
  }
  const std::size_t pairs = m * (m - 1);
  // Each pair in about kHeadingsPerPair headings (the proofs on FR-079 plan some 230 arcs for
  // 72 pairs).
  const std::size_t new_arcs =
      std::min(options_.prove_arcs, kHeadingsPerPair * (pairs - std::min(pairs, planned_pairs)));
  Estimate e;
  e.nodes = m;
  e.pairs_left = pairs - std::min(pairs, planned_pairs);
  e.new_arcs = new_arcs;
  // Seconds an arc: the mean search expansions of the arcs planned so far at a conservative
  // rate (a count, not a clock: the same plan on every machine).
  e.expansions_per_arc = expansions / static_cast<double>(std::max<std::size_t>(1, planned));
  e.arc_seconds = e.expansions_per_arc / kExpansionsPerSecond;
  return e;
}

std::string ProofStage::skip_reason(ArcTable& arcs, double budget_seconds) const {
  const Estimate e = estimate(arcs);
  const double seconds = static_cast<double>(e.new_arcs) * e.arc_seconds;
  if (seconds <= budget_seconds) return "";
  std::ostringstream s;
  s << std::setprecision(3) << "estimated " << seconds << " s (" << e.new_arcs
    << " new arcs of the " << e.pairs_left << " pairs of its " << e.nodes
    << " nodes not planned yet, in about " << kHeadingsPerPair
    << " headings each, at most prove_arcs " << options_.prove_arcs << ", at " << e.arc_seconds
    << " s an arc: the arcs so far took " << e.expansions_per_arc
    << " expansions each, at 35,000 a second) is over its budget of " << budget_seconds << " s";
  return s.str();
}

std::size_t ProofStage::arc_budget(ArcTable& arcs, double budget_seconds) const {
  const Estimate e = estimate(arcs);
  if (!(e.arc_seconds > 0.0)) return options_.prove_arcs;
  const double affordable = std::floor(budget_seconds / e.arc_seconds);
  if (affordable >= static_cast<double>(options_.prove_arcs)) return options_.prove_arcs;
  return static_cast<std::size_t>(std::max(0.0, affordable));
}

ProofOutcome ProofStage::run(ArcTable& arcs, tour::Tour t, const StageControl& control,
                             std::size_t max_new_arcs) const {
  const auto t0 = Clock::now();
  ProofOutcome out;
  tour::ExhaustiveOptions eo = options_.proof_options();
  eo.max_new_arcs = std::min(eo.max_new_arcs, max_new_arcs);
  ProofReporter reporter(control, options_, arcs.cache());
  eo.progress = [&reporter](std::size_t steps, std::size_t tours) { reporter(steps, tours); };
  eo.incumbent = t.nodes;
  const std::size_t arcs_before = arcs.cache().planned();
  arcs.oracle().set_stop(control.stop);
  const tour::Tour proof = tour::exhaustive(arcs.problem(), eo, control.stop);
  arcs.oracle().clear_stop();
  out.seconds = seconds_since(t0);
  out.proof.ran = true;
  out.proof.status = proof.status;
  out.proof.tours_checked = proof.tours_checked;
  out.proof.arcs = arcs.cache().planned() - arcs_before;
  const double bound = t.bound;
  const std::string method = t.bound_method;
  if (proof.feasible() && proof.cost < t.cost - 1e-9) {
    const auto status = t.status;
    t = proof;
    t.status = status;
    // The bound holds for every tour, the proof's too: one above its cost is a bug, which
    // check_consistency() reports before anything is written.
    t.bound = bound;
    t.bound_method = method;
  }
  if (out.proof.proved()) {
    t.status = tour::TourStatus::kOptimal;
    t.bound = t.cost;
    t.bound_method = "exhaustive";
  }
  out.tour = std::move(t);
  return out;
}

}  // namespace scantour::planner
