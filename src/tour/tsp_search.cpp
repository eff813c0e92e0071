// tour::search on plain symmetric TSPs (tsp_search.hpp): chained Lin-Kernighan and the bound.

#include "tsp_search.hpp"

#include <chrono>
#include <cmath>

#include "bound.hpp"
#include "scantour/core/timing.hpp"
#include "scantour/tour/coordinate_oracle.hpp"

namespace scantour::tour::detail {

bool plain_tsp(const CoverageProblem& p, const SearchOptions& opt) {
  if (!opt.lin_kernighan || opt.insert_moves || p.arcs == nullptr) return false;
  const ArcOracle& o = *p.arcs;
  const std::size_t n = o.size();
  if (n < 8 || !o.heading_independent()) return false;
  if (dynamic_cast<const CoordinateOracle*>(&o) == nullptr && o.dense_costs() == nullptr)
    return false;
  for (int a : p.start_alternatives)
    if (a != 0) return false;
  const VisibilityMatrix& vis = p.visibility;
  if (vis.num_viewpoints() != n - 1 || vis.num_pois() != n - 1) return false;
  for (std::size_t v = 0; v + 1 < n; ++v)
    if (vis.row(ViewpointId(v)).size() != 1) return false;
  for (std::size_t q = 0; q + 1 < n; ++q)
    if (vis.column(PoiId(q)).size() != 1) return false;
  const CostShape s = o.cost_shape();
  return s.known && s.symmetric && s.complete;
}

namespace {

bool proves(const LowerBound& lb, double cost, bool integral) {
  if (!(lb.value > 0.0) && cost > 0.0) return false;
  const double tol = integral ? 1.0 - 1e-6 : 1e-9 * std::max(1.0, cost);
  return lb.value > cost - tol;
}

/// The start's tour, when it visits every node once: 0 first.
std::vector<int> start_order(const Tour* start, int n) {
  if (start == nullptr || static_cast<int>(start->nodes.size()) != n - 1) return {};
  std::vector<char> seen(static_cast<std::size_t>(n), 0);
  std::vector<int> order = {0};
  seen[0] = 1;
  for (int v : start->nodes) {
    if (v <= 0 || v >= n || seen[static_cast<std::size_t>(v)]) return {};
    seen[static_cast<std::size_t>(v)] = 1;
    order.push_back(v);
  }
  return order;
}

template <class D>
LowerBound tsp_bound(CoverageProblem& p, const D& d, const CandidateLists& lists, double upper,
                     const StopCondition& stop, const StopCondition& hard) {
  const int n = lists.n;
  if (n > kDenseBoundNodes) return tsp_one_tree_bound(d, lists, upper, stop, hard);
  // Small: the covering bound's dense Held-Karp on the direct costs (every node is the one
  // seer of its POI, so consecutive terminals are consecutive stops).
  const std::vector<char> eligible(static_cast<std::size_t>(n), 1),
      need(p.visibility.num_pois(), 1);
  return covering_bound(
      p.visibility, eligible, need, p.start_alternatives, static_cast<std::size_t>(n),
      [&](int a, int b) { return d(a, b); }, upper, stop);
}

template <class D>
Tour run(CoverageProblem& p, const D& d, const CandidateLists& lists, const SearchOptions& opt,
         const StopCondition& stop, const Tour* start, std::chrono::steady_clock::time_point t0) {
  const int n = lists.n;
  const bool integral = p.arcs->cost_shape().integral;
  LkOptions lo;
  lo.seed = opt.seed;
  lo.integral = integral;
  LinKernighan<D> lk(d, lists, lo);
  std::vector<int> order = start_order(start, n);
  if (order.empty()) order = greedy_tour(d, lists);
  lk.set_tour(order);
  tell(opt, "descent", 0.0, 0, lk.length());
  const bool local = lk.descend(stop);
  LowerBound lb;
  if (opt.bound && !stop.cancelled()) {
    const auto left = stop.remaining_seconds();
    lb = tsp_bound(p, d, lists, lk.length(), stop.sub(left ? opt.bound_share * *left : 5.0), stop);
  }
  // Kicks: the rounds given, else as many as the stop condition allows (20 a node without one).
  const std::size_t rounds = opt.iterations             ? opt.iterations
                             : stop.remaining_seconds() ? 0
                                                        : 20 * static_cast<std::size_t>(n);
  const auto r0 = std::chrono::steady_clock::now();
  const double seconds = stop.remaining_seconds().value_or(0.0);
  std::size_t it = 0, stall = 0;
  double best = lk.length();
  while (local && !proves(lb, lk.length(), integral)) {
    if (rounds && it >= rounds) break;
    if (opt.stall_iterations && stall >= opt.stall_iterations) break;
    if (stop.expired()) break;
    const bool done = lk.kick(stop);
    ++it;
    if (lk.length() < best - 1e-9 * std::max(1.0, best)) {
      best = lk.length();
      stall = 0;
    } else {
      ++stall;
    }
    if (opt.progress && (it & 255) == 0)
      tell(opt, "rounds",
           std::max(rounds ? static_cast<double>(it) / static_cast<double>(rounds) : 0.0,
                    seconds > 0 ? seconds_since(r0) / seconds : 0.0),
           it, best);
    if (!done) break;
  }
  // The tour from the start.
  const std::vector<int>& t = lk.order();
  std::size_t at = 0;
  while (t[at] != 0) ++at;
  std::vector<int> nodes;
  nodes.reserve(t.size() - 1);
  for (std::size_t k = 1; k < t.size(); ++k) nodes.push_back(t[(at + k) % t.size()]);
  Tour out = evaluate(p, nodes);
  out.iterations = it;
  if (out.feasible()) {
    // Never cut to the cost: a bound above it is a bug that bound_status() reports.
    out.bound = integral && lb.value > 0 ? std::ceil(lb.value - 1e-6) : lb.value;
    out.bound_method = lb.method;
    out.status = proves(lb, out.cost, integral) ? TourStatus::kOptimal
                 : stop.cancelled()             ? TourStatus::kCancelled
                 : local                        ? TourStatus::kLocalOptimum
                                                : TourStatus::kBudgetSpent;
  } else {
    out.status = stop.cancelled() ? TourStatus::kCancelled : TourStatus::kBudgetSpent;
    out.message = "no tour whose every arc can be driven was found";
  }
  out.arcs_planned = p.arcs->planned();
  out.seconds = seconds_since(t0);
  return out;
}

}  // namespace

Tour tsp_search(CoverageProblem& p, const SearchOptions& opt, const StopCondition& stop,
                const Tour* start) {
  const auto t0 = std::chrono::steady_clock::now();
  const int n = static_cast<int>(p.arcs->size());
  const int k = std::max(2, opt.neighbours);
  if (const auto* co = dynamic_cast<const CoordinateOracle*>(p.arcs)) {
    const PointCost d{co->points().data(), co->metric()};
    const CandidateLists lists = planar_euclidean(co->metric())
                                     ? grid_candidates(co->points(), co->metric(), k, 2)
                                     : scan_candidates(d, n, k + 4);
    if (co->metric() == PointMetric::kEuc2d)
      return run(p, Euc2dCost{co->points().data()}, lists, opt, stop, start, t0);
    return run(p, d, lists, opt, stop, start, t0);
  }
  const DenseCost d{p.arcs->dense_costs(), static_cast<std::size_t>(n)};
  return run(p, d, scan_candidates(d, n, k + 4), opt, stop, start, t0);
}

}  // namespace scantour::tour::detail
