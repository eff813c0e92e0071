// The tour search at scale (tour/search.hpp): set-up, the ruin-and-recreate loop, the refinement
// with real heading-dependent arcs, the bound and the status.

#include "scantour/tour/search.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "bound.hpp"
#include "engine.hpp"
#include "lp_bound.hpp"
#include "refine.hpp"
#include "scantour/core/timing.hpp"
#include "scantour/tour/solvers.hpp"
#include "sparse_cost.hpp"
#include "tsp_search.hpp"

namespace scantour::tour {

Status SearchOptions::validate() const {
  if (threads < 1 || threads > 256) return Status::Invalid("search: threads must be 1 to 256");
  if (neighbours < 2 || neighbours > 1000)
    return Status::Invalid("search: neighbours must be 2 to 1000");
  if (max_removed < 1) return Status::Invalid("search: max_removed must be >= 1");
  if (!(turn_weight >= 0.0) || !std::isfinite(turn_weight))
    return Status::Invalid("search: turn_weight must be >= 0");
  if (!(bound_share >= 0.0 && bound_share <= 1.0))
    return Status::Invalid("search: bound_share must be within [0, 1]");
  if (!(refine_share > 0.0 && refine_share <= 1.0))
    return Status::Invalid("search: refine_share must be within (0, 1]");
  return Status::Ok();
}

namespace {

using detail::kBig;
using detail::tell;

/// Seconds a hybrid A* arc takes, about (the 1 km^2 district's on a busy 2-core machine): the
/// first guess of the search's decision to skip its rounds when short of time.
constexpr double kArcSeconds = 0.03;

/// What the search works on: which nodes may be visited, which POIs must be observed, and the
/// heading-independent working cost (exact for matrices, the oracle's bound otherwise).
struct Setup {
  std::size_t n = 0;
  std::vector<char> eligible, need;
  std::vector<float> lb;  ///< the dense working cost when the oracle has none of its own
  detail::WorkingCost cost;
  bool exact = false;  ///< the working cost is the real cost (heading-independent oracle)
  bool symmetric = true;
  bool integral = true;            ///< every finite cost is a whole number (bounds round up)
  bool one_seer = true;            ///< TSP-like: every POI has one seer and every seer sees one POI
  std::vector<PoiId> unreachable;  ///< seen by candidates, none of which can be reached
  /// Sparse mode (sparse_cost.hpp): the working cost's lists and bounds; `cost` reads them.
  std::shared_ptr<const detail::SparseCost> sparse;
  /// Nodes taken out after set-up (their arcs could not be planned): `eligible` and `need` say
  /// so, and the bound computed before is recomputed on them.
  std::size_t excluded = 0;
};

/// `via`: nodes that observe nothing may be visited too (as via points). Once `stop` has
/// expired the rows of the oracle's bound not yet asked for take its cheap bound instead.
Setup prepare(CoverageProblem& p, bool via = false,
              const StopCondition& stop = StopCondition::never()) {
  Setup s;
  ArcOracle& o = *p.arcs;
  s.n = o.size();
  const std::size_t n = s.n;
  s.exact = o.heading_independent();
  const double* dense = s.exact ? o.dense_costs() : nullptr;
  if (!dense) {
    // The working cost is the oracle's bound (or its cost, if heading-independent without a
    // dense array), kept as floats: n^2 of them.
    s.lb.resize(n * n);
    for (std::size_t a = 0; a < n; ++a) {
      const bool cut = !s.exact && stop.expired();
      for (std::size_t b = 0; b < n; ++b) {
        const int ia = static_cast<int>(a), ib = static_cast<int>(b);
        const double c = a == b    ? 0.0
                         : s.exact ? o.cost(ia, ib)
                         : cut     ? o.cheap_lower_bound(ia, ib)
                                   : o.lower_bound(ia, ib);
        s.lb[a * n + b] = detail::narrow_down(c);  // a bound stays a bound
      }
    }
    s.cost = detail::WorkingCost::dense(s.lb.data(), n);
  } else {
    s.cost = detail::WorkingCost::dense(dense, n);
  }
  bool missing = false;
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) {
      const double x = s.cost(static_cast<int>(a), static_cast<int>(b));
      const double y = s.cost(static_cast<int>(b), static_cast<int>(a));
      missing = missing || x >= kBig || y >= kBig;
      if (std::abs(x - y) > 1e-9 * std::max(1.0, std::abs(x))) s.symmetric = false;
      if ((x < kBig && x != std::floor(x)) || (y < kBig && y != std::floor(y))) s.integral = false;
    }
  if (!s.exact) s.integral = false;
  // Reachable: a chain of arcs leads there from the start and back (the oracle's chain bound
  // is finite both ways).
  s.eligible.assign(n, 0);
  for (std::size_t v = 1; v < n; ++v) {
    if (p.visibility.row(ViewpointId(v - 1)).empty() && !via) continue;
    if (missing || !s.exact) {
      // The working cost is the bound itself when the oracle is heading-dependent.
      const int iv = static_cast<int>(v);
      const double out = s.exact ? o.lower_bound(0, iv) : s.cost(0, iv),
                   back = s.exact ? o.lower_bound(iv, 0) : s.cost(iv, 0);
      if (!(out < kBig) || !(back < kBig)) continue;
    }
    s.eligible[v] = 1;
  }
  detail::mark_needs(p.visibility, s.eligible, s.need, s.unreachable, s.one_seer);
  return s;
}

/// prepare(), or its sparse form (no n x n table) where detail::use_sparse() says so.
Setup prepare_for(CoverageProblem& p, const SearchOptions& opt, const StopCondition& stop) {
  if (!detail::use_sparse(p, opt)) return prepare(p, opt.insert_moves, stop);
  const std::size_t width = 3 * static_cast<std::size_t>(opt.neighbours) + 2;
  detail::SparseSetup z = detail::prepare_sparse(p, opt.insert_moves, width, stop);
  Setup s;
  s.n = z.n;
  s.eligible = std::move(z.eligible);
  s.need = std::move(z.need);
  s.exact = z.exact;
  s.symmetric = z.symmetric;
  s.integral = z.integral;
  s.one_seer = z.one_seer;
  s.unreachable = std::move(z.unreachable);
  s.sparse = std::move(z.cost);
  s.cost = s.sparse->working();
  return s;
}

/// The POIs a tour over `nodes` leaves unobserved.
std::vector<PoiId> unobserved_by(const CoverageProblem& p, const std::vector<int>& nodes) {
  std::vector<char> seen(p.visibility.num_pois(), 0);
  for (int v : nodes)
    for (PoiId q : p.visibility.row(ViewpointId(static_cast<std::size_t>(v - 1))))
      seen[q.index()] = 1;
  std::vector<PoiId> out;
  for (std::size_t q = 0; q < seen.size(); ++q)
    if (!seen[q]) out.push_back(PoiId(q));
  return out;
}

/// Each leg a -> b of the tour replaced by its cheapest chain of arcs (`chain` the closure of
/// `cost`), where the chain's nodes are not in the tour already.
std::vector<int> expand_chains(const std::vector<int>& nodes, const detail::WorkingCost& cost,
                               const detail::WorkingCost& chain) {
  const int n = static_cast<int>(cost.size());
  std::vector<char> used(static_cast<std::size_t>(n), 0);
  used[0] = 1;
  for (int v : nodes) used[static_cast<std::size_t>(v)] = 1;
  std::vector<int> seq = {0};
  seq.insert(seq.end(), nodes.begin(), nodes.end());
  std::vector<int> out;
  for (std::size_t i = 0; i < seq.size(); ++i) {
    const int a = seq[i], b = i + 1 < seq.size() ? seq[i + 1] : 0;
    if (i > 0) out.push_back(a);
    std::vector<int> via;
    int cur = a;
    for (int step = 0; step < n && cur != b; ++step) {
      const double target = chain(cur, b), tol = 1e-9 * std::max(1.0, target);
      if (cost(cur, b) <= target + tol) break;
      int next = -1;
      for (int w = 0; w < n && next < 0; ++w)
        if (!used[static_cast<std::size_t>(w)] && w != cur &&
            cost(cur, w) + chain(w, b) <= target + tol)
          next = w;
      if (next < 0) break;
      via.push_back(next);
      used[static_cast<std::size_t>(next)] = 1;
      cur = next;
    }
    out.insert(out.end(), via.begin(), via.end());
  }
  return out;
}

std::string name_pois(const std::vector<PoiId>& pois) {
  std::string s;
  for (std::size_t i = 0; i < pois.size() && i < 20; ++i)
    s += (i ? ", " : "") + std::to_string(pois[i].index());
  if (pois.size() > 20) s += ", ... (" + std::to_string(pois.size()) + " in all)";
  return s;
}

Tour finish(Tour t, CoverageProblem& p, const Setup& s, std::chrono::steady_clock::time_point t0) {
  t.unobserved = unobserved_by(p, t.nodes);
  t.arcs_planned = p.arcs->planned();
  t.seconds = seconds_since(t0);
  if (!s.unreachable.empty() && t.message.empty())
    t.message =
        std::to_string(s.unreachable.size()) +
        " POIs are seen only from nodes that cannot be reached: " + name_pois(s.unreachable);
  return t;
}

/// The tour when no POI needs observing: the empty tour, optimal when there are no POIs at all,
/// else infeasible (every POI is seen only from nodes that cannot be reached).
Tour nothing_to_observe(CoverageProblem& p, const Setup& s) {
  Tour t = evaluate(p, {});
  if (p.visibility.num_pois() == 0) {
    t.status = TourStatus::kOptimal;
    t.bound = t.cost;
    t.bound_method = "exact";
  } else {
    t.status = TourStatus::kInfeasible;
    t.message = "no node that observes a POI can be reached and left; POIs " +
                name_pois(s.unreachable) + " cannot be observed";
    t.cost = t.length = kNoArc;
  }
  return t;
}

detail::EngineOptions engine_options(const CoverageProblem& p, const Setup& s,
                                     const SearchOptions& opt) {
  detail::EngineOptions eo;
  eo.seed = opt.seed;
  eo.neighbours = opt.neighbours;
  eo.max_removed = opt.max_removed;
  if (s.sparse) {
    eo.near = &s.sparse->near();
    eo.near_width = s.sparse->width();
    eo.insert_moves = opt.insert_moves && s.exact;  // via points without the closure table
  }
  if (!s.exact && opt.turn_weight > 0.0) {
    eo.turn_weight = opt.turn_weight;
    eo.start_yaw = p.arcs->start_yaw();
    for (std::size_t v = 0; v < s.n; ++v)
      eo.positions.push_back(p.arcs->position(static_cast<int>(v)));
  }
  return eo;
}

/// True when the bound proves `cost` optimal (exact costs only).
bool proves(const Setup& s, const LowerBound& lb, double cost) {
  if (!(lb.value > 0.0) && cost > 0.0) return false;
  const double tol = s.integral ? 1.0 - 1e-6 : 1e-9 * std::max(1.0, cost);
  return s.exact && lb.value > cost - tol;
}

/// The bound, early (it runs before the rounds): when it meets the tour's cost the search ends
/// with a proof. `upper`: the first tour's cost.
LowerBound early_bound(CoverageProblem& p, const Setup& s, const SearchOptions& opt, double upper,
                       const StopCondition& stop) {
  LowerBound lb;
  if (!opt.bound || stop.cancelled()) return lb;
  if (s.sparse) return detail::sparse_bound(p, s.eligible, s.need, stop);
  // Where every node is the one seer of its POIs and no via points are allowed, every stop
  // of every tour is needed, so the direct costs bound it; else chains of arcs do.
  const bool direct = s.exact && s.one_seer && !opt.insert_moves;
  auto bound_weight = [&](int a, int b) {
    if (direct) return s.cost(a, b);
    return s.exact ? p.arcs->lower_bound(a, b) : s.cost(a, b);
  };
  const auto left = stop.remaining_seconds();
  const double share = left ? opt.bound_share * *left : 5.0;
  return detail::strongest_bound(p.visibility, s.eligible, s.need, p.start_alternatives, s.n,
                                 bound_weight, upper, stop.sub(share));
}

/// The best tour found so far (the engine's sequence) and whether its descent ended.
struct Best {
  std::vector<int> seq;
  double cost = 0.0;
  bool local = true;
};

/// Ruin and recreate with record-to-record (annealing) acceptance from the engine's tour, until
/// the rounds, the stall limit or the stop condition end it or the bound proves `best`.
/// Returns the rounds run.
std::size_t run_rounds(detail::Engine& e, const Setup& s, const SearchOptions& opt,
                       const LowerBound& lb, const StopCondition& stop, Best& best) {
  const std::size_t default_rounds = 20 * s.n;
  const std::size_t rounds =
      opt.iterations ? opt.iterations : (stop.remaining_seconds() ? 0 : default_rounds);
  // On real arcs the rounds leave at least half the time left to the refinement, whose first
  // step (planning every leg of the tour) must end for there to be a drive at all.
  const StopCondition lns_stop =
      s.exact ? stop : stop.sub(0.5 * stop.remaining_seconds().value_or(1e9));
  const auto lns0 = std::chrono::steady_clock::now();
  const double lns_seconds = lns_stop.remaining_seconds().value_or(0.0);
  double current = best.cost;
  // Annealing: the temperature falls from twice the mean leg to a hundredth of it over the
  // rounds (or over the time left, whichever runs out first).
  const double avg = best.cost / static_cast<double>(e.stops() + 1);
  const double t_hi = 2.0 * avg, t_lo = 0.01 * avg;
  std::size_t it = 0, stall = 0;
  std::vector<int> cur_seq = best.seq;
  while (!proves(s, lb, best.cost)) {
    if (rounds && it >= rounds) break;
    if (opt.stall_iterations && stall >= opt.stall_iterations) break;
    if (lns_stop.expired()) break;
    double f = rounds ? static_cast<double>(it) / static_cast<double>(rounds) : 0.0;
    if (lns_seconds > 0) f = std::max(f, std::min(1.0, seconds_since(lns0) / lns_seconds));
    const double temp = t_hi * std::pow(t_lo / t_hi, f);
    const bool done = e.ruin_and_recreate(lns_stop);
    ++it;
    const double c = e.cost();
    if (c < best.cost - 1e-9 * std::max(1.0, best.cost)) {
      best.cost = c;
      e.snapshot(best.seq);
      best.local = done;
      stall = 0;
    } else {
      ++stall;
    }
    if (c <= current || (temp > 0 && e.rng().uniform() < std::exp(-(c - current) / temp))) {
      current = c;
      e.snapshot(cur_seq);
    } else {
      e.restore(cur_seq);
    }
    tell(opt, "rounds",
         std::max(rounds ? static_cast<double>(it) / static_cast<double>(rounds) : 0.0,
                  lns_seconds > 0 ? seconds_since(lns0) / lns_seconds : 0.0),
         it, best.cost);
    if (!done) break;
  }
  return it;
}

/// Heading-dependent arcs: the tour over `nodes` refined with real arcs; a node whose arcs
/// cannot be driven is taken out of the engine (its POIs no other node sees join
/// s.unreachable) and the refinement runs again. `finished`: the last refinement ended at a
/// local optimum.
Tour refine_on_real_arcs(CoverageProblem& p, detail::Engine& e, Setup& s, const SearchOptions& opt,
                         std::vector<int> nodes, const StopCondition& stop, bool& finished) {
  const std::size_t budget =
      opt.refine_arcs ? opt.refine_arcs
                      : static_cast<std::size_t>(std::ceil(
                            opt.refine_share * static_cast<double>(8 * (nodes.size() + 1) + 200)));
  detail::Refiner r(p, e, s.cost, Moves::kAll, true, opt.insert_moves, opt.neighbours, opt.threads);
  r.set_progress(&opt.progress);
  Tour t;
  for (int round = 0; round < 50; ++round) {
    t = r.run(nodes, budget, stop, finished);
    if (t.feasible() || stop.expired()) break;
    // The first leg with no arc: its end node goes (or its start when it ends at the start).
    std::size_t bad = 0;
    while (bad < t.legs.size() && t.legs[bad].exists()) ++bad;
    std::vector<int> seq = {0};
    seq.insert(seq.end(), t.nodes.begin(), t.nodes.end());
    const int to = bad + 1 < seq.size() ? seq[bad + 1] : 0;
    const int blame = to != 0 ? to : seq[bad];
    if (blame == 0) break;
    // The bound is then recomputed on the nodes left (search()): the POIs only `blame` saw are
    // no longer terminals.
    s.eligible[static_cast<std::size_t>(blame)] = 0;
    ++s.excluded;
    for (PoiId q : e.exclude(blame)) {
      s.unreachable.push_back(q);
      s.need[q.index()] = 0;
    }
    e.descend_all(stop);
    nodes = e.nodes();
  }
  return t;
}

/// Whether a tour over `nodes` observes every POI the search must observe (Setup::need).
bool covers_needs(const CoverageProblem& p, const Setup& s, const std::vector<int>& nodes) {
  std::vector<char> seen(p.visibility.num_pois(), 0);
  for (int v : nodes)
    for (PoiId q : p.visibility.row(ViewpointId(static_cast<std::size_t>(v - 1))))
      seen[q.index()] = 1;
  for (std::size_t q = 0; q < seen.size(); ++q)
    if (s.need[q] && !seen[q]) return false;
  return true;
}

/// The tour over `nodes` when the stage's time ran out before every leg of it was planned (the
/// anytime promise, docs/algorithms.md "Out of time"): each leg the clock cut short (Arc::cut)
/// takes the working cost as its estimated cost (a lower bound of the arc's), the straight line
/// as its length and the line's heading as its arrival, and is marked estimated; the legs
/// planned already are taken as they are. A leg known to have no arc from a heading the vehicle
/// drove leaves it infeasible; after an estimated leg, whose heading is made up, it is estimated.
Tour evaluate_provisional(CoverageProblem& p, const Setup& s, const std::vector<int>& nodes) {
  Tour t;
  t.nodes = nodes;
  t.cost = t.length = 0.0;
  ArcOracle& o = *p.arcs;
  int at = 0;
  double yaw = o.start_yaw();
  bool guessed = false;  // `yaw` is an estimated leg's, not a heading the vehicle drove
  for (std::size_t k = 0; k <= nodes.size(); ++k) {
    const int to = k < nodes.size() ? nodes[k] : 0;
    Arc a = o.arc(at, yaw, to);
    // After an estimated leg, a leg from its made-up heading that has no arc (the vehicle may
    // not fit there in that heading) is estimated too: its real start heading is unknown.
    if (!a.exists() && (a.cut || guessed)) {
      const Vec2d d = o.position(to) - o.position(at);
      const double w = s.cost(at, to);
      a.cost = std::max(w < kBig ? w : 0.0, o.cheap_lower_bound(at, to));
      a.length = d.norm();
      a.arrival_yaw = d.norm() > 0 ? std::atan2(d.y(), d.x()) : yaw;
      a.estimated = true;
      ++t.estimated_legs;
    }
    guessed = a.estimated;
    t.legs.push_back(a);
    if (!a.exists()) {
      t.cost = t.length = kNoArc;
      return t;
    }
    t.cost += a.cost;
    t.length += a.length;
    yaw = a.arrival_yaw;
    at = to;
  }
  t.status = TourStatus::kBudgetSpent;
  t.message = std::to_string(t.estimated_legs) + " of the tour's " + std::to_string(t.legs.size()) +
              " legs were not planned before the time limit: their cost is estimated by a "
              "lower bound and their drive is a straight line";
  return t;
}

/// Whether the time left is under twice what planning every leg of the tour over `nodes`
/// takes: at kArcSeconds an arc first; when that says so, the first legs (up to 16 arcs or a
/// twentieth of the time left) are planned and timed, and their rate decides.
bool short_of_time(CoverageProblem& p, const std::vector<int>& nodes, const StopCondition& stop) {
  const auto left = stop.remaining_seconds();
  const double legs = static_cast<double>(nodes.size() + 1);
  if (!left || *left >= 2.0 * kArcSeconds * legs) return false;
  const StopCondition probe = stop.sub(0.05 * *left);
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t a0 = p.arcs->planned();
  int at = 0;
  double yaw = p.arcs->start_yaw();
  for (std::size_t k = 0; k < nodes.size() && k < 16 && !probe.expired(); ++k) {
    const Arc a = p.arcs->arc(at, yaw, nodes[k]);
    if (!a.exists()) break;
    yaw = a.arrival_yaw;
    at = nodes[k];
  }
  const std::size_t planned = p.arcs->planned() - a0;
  if (planned == 0) return true;
  const double per_arc = seconds_since(t0) / static_cast<double>(planned);
  return stop.remaining_seconds().value_or(0.0) < 2.0 * per_arc * legs;
}

/// The search's status and bound for its tour: `local` tells whether its descents ended.
void set_status(Tour& t, const Setup& s, const LowerBound& lb, const StopCondition& stop,
                bool local) {
  if (!t.feasible()) {
    t.status = stop.cancelled() ? TourStatus::kCancelled : TourStatus::kBudgetSpent;
    if (t.message.empty()) t.message = "no tour whose every arc can be driven was found";
    return;
  }
  // Whole-number costs: the optimum is a whole number too, so the bound rounds up. Never cut
  // to the cost: a bound above it is a bug that bound_status() reports.
  t.bound = s.integral && lb.value > 0 ? std::ceil(lb.value - 1e-6) : lb.value;
  t.bound_method = lb.method;
  if (!lb.note.empty() && t.message.empty()) t.message = "no bound: " + lb.note;
  if (proves(s, lb, t.cost)) {
    t.status = TourStatus::kOptimal;
  } else if (stop.cancelled()) {
    t.status = TourStatus::kCancelled;
  } else {
    t.status = local ? TourStatus::kLocalOptimum : TourStatus::kBudgetSpent;
  }
}

}  // namespace

bool uses_lin_kernighan(const CoverageProblem& p, const SearchOptions& options) {
  return detail::plain_tsp(p, options);
}

Tour search(CoverageProblem& p, const SearchOptions& opt, const StopCondition& stop,
            const Tour* start) {
  const auto t0 = std::chrono::steady_clock::now();
  Tour fail;
  if (auto st = opt.validate(); !st.ok()) {
    fail.message = st.message();
    return fail;
  }
  if (detail::plain_tsp(p, opt)) return detail::tsp_search(p, opt, stop, start);
  // The bound rows of the working cost take at most 30% of the time: once it has passed, the
  // rows not yet filled take the cheap bound, and the rest of the time goes to the first tour's
  // arcs and the search.
  Setup s = prepare_for(p, opt, stop.sub(0.3 * stop.remaining_seconds().value_or(1e18)));
  const bool any_need = std::any_of(s.need.begin(), s.need.end(), [](char c) { return c != 0; });
  if (!any_need) return finish(nothing_to_observe(p, s), p, s, t0);
  // Via points on a matrix: the search runs on the cheapest chains (the closure) between nodes,
  // and each leg of its tour is then expanded into its chain; a descent with via moves on the
  // real costs finishes the tour.
  const bool via = opt.insert_moves && s.exact && !s.sparse;
  std::vector<double> chains;
  detail::WorkingCost work = s.cost;
  if (via) {
    chains.resize(s.n * s.n);
    for (std::size_t a = 0; a < s.n; ++a)
      for (std::size_t b = 0; b < s.n; ++b)
        chains[a * s.n + b] = p.arcs->lower_bound(static_cast<int>(a), static_cast<int>(b));
    work = detail::WorkingCost::dense(chains.data(), s.n);
  }
  const detail::EngineOptions eo = engine_options(p, s, opt);
  detail::Engine e(work, p.visibility, s.eligible, s.need, s.symmetric, eo);
  tell(opt, "descent", 0.0, 0, 0.0);
  e.set_tour(start ? start->nodes : std::vector<int>{});
  Best best;
  best.local = e.descend_all(stop);
  e.snapshot(best.seq);
  best.cost = e.cost();
  LowerBound lb = early_bound(p, s, opt, best.cost, stop);
  // Short of time for real arcs (under twice what planning every leg of the first tour takes):
  // no rounds, the first tour's arcs at once and the refinement from
  // it in the time left.
  const bool hurry = !s.exact && short_of_time(p, e.nodes(), stop);
  const std::size_t it = hurry ? 0 : run_rounds(e, s, opt, lb, stop, best);
  e.restore(best.seq);
  std::vector<int> nodes = e.nodes();
  if (via) {
    nodes = expand_chains(nodes, s.cost, work);
    detail::EngineOptions vo = eo;
    vo.insert_moves = true;
    detail::Engine v(s.cost, p.visibility, s.eligible, s.need, s.symmetric, vo);
    v.set_tour(nodes);
    best.local = v.descend_all(stop) && best.local;
    nodes = v.nodes();
  }

  Tour t;
  bool refined_local = true;
  if (s.exact) {
    t = evaluate(p, nodes);
  } else {
    // Real arcs: refine, and take out nodes whose arcs cannot be driven.
    const std::size_t excluded = s.excluded;
    t = refine_on_real_arcs(p, e, s, opt, nodes, stop, refined_local);
    // Nodes taken out: the bound of the problem they were in may exceed the optimum of the one
    // left (its POIs seen only from them are no longer terminals), so it is computed anew.
    if (s.excluded > excluded && t.feasible()) lb = early_bound(p, s, opt, t.cost, stop);
  }
  // Never worse than a covering start tour (the expansion of chains can cost more than the
  // chains themselves where their nodes were taken).
  if (start && s.exact && covers(p, start->nodes)) {
    Tour st = evaluate(p, start->nodes);
    if (st.feasible() && (!t.feasible() || st.cost < t.cost - 1e-9)) t = std::move(st);
  }
  // Out of time before every leg of the tour was planned: the tour still, with the legs not
  // planned estimated (never for a cancel, nor for a tour that has a leg with no arc).
  if (!t.feasible() && !s.exact && stop.expired() && !stop.cancelled()) {
    Tour pt;
    if (!t.nodes.empty() && covers_needs(p, s, t.nodes)) pt = evaluate_provisional(p, s, t.nodes);
    if (!pt.feasible() && covers_needs(p, s, nodes)) pt = evaluate_provisional(p, s, nodes);
    if (pt.feasible()) t = std::move(pt);
  }
  t.iterations = it;
  set_status(t, s, lb, stop, best.local && refined_local);
  if (t.estimated_legs) t.status = TourStatus::kBudgetSpent;
  return finish(std::move(t), p, s, t0);
}

Tour descend(CoverageProblem& p, const Tour& start, Moves moves, const StopCondition& stop) {
  const auto t0 = std::chrono::steady_clock::now();
  Setup s = prepare(p);
  // Every pair, up to 100 candidates a node.
  const int K = static_cast<int>(std::clamp<std::size_t>(s.n, 2, 100));
  detail::EngineOptions eo;
  eo.neighbours = K;
  eo.max_removed = 1;
  // The start's nodes stay (even those observing nothing): this is a pure reordering.
  std::vector<char> eligible(s.n, 0);
  for (int v : start.nodes) eligible[static_cast<std::size_t>(v)] = 1;
  detail::Engine e(s.cost, p.visibility, eligible, s.need, s.symmetric, eo);
  e.restrict_moves(moves != Moves::kOrOpt, moves != Moves::kTwoOpt, false);
  e.set_tour(start.nodes, false);
  Tour t;
  bool local = true;
  if (s.exact) {
    local = e.descend_all(stop);
    t = evaluate(p, e.nodes());
    const Tour before = evaluate(p, start.nodes);
    if (before.feasible() && (!t.feasible() || before.cost < t.cost)) t = before;
  } else {
    detail::Refiner r(p, e, s.cost, moves, false, true, K);
    t = r.run(start.nodes, std::numeric_limits<std::size_t>::max(), stop, local);
  }
  t.status = !t.feasible() ? TourStatus::kInfeasible
             : local       ? TourStatus::kLocalOptimum
                           : TourStatus::kBudgetSpent;
  t.message = start.message;
  return finish(std::move(t), p, s, t0);
}

LowerBound lower_bound(CoverageProblem& p, double upper, const StopCondition& stop) {
  Setup s = prepare(p);
  auto w = [&](int a, int b) {
    if (s.exact && s.one_seer) return s.cost(a, b);
    return s.exact ? p.arcs->lower_bound(a, b) : s.cost(a, b);
  };
  LowerBound lb = detail::strongest_bound(p.visibility, s.eligible, s.need, p.start_alternatives,
                                          s.n, w, upper, stop);
  if (s.integral && lb.value > 0) lb.value = std::ceil(lb.value - 1e-6);
  return lb;
}

}  // namespace scantour::tour
