// The sparse mode's lower bound (sparse_cost.hpp): components that must each be entered and
// left, each costing at least the straight line to its nearest other component.

#include <chrono>
#include <cmath>
#include <numeric>

#include "nearest.hpp"
#include "scantour/core/timing.hpp"
#include "sparse_cost.hpp"

namespace scantour::tour::detail {

namespace {

int root(std::vector<int>& parent, int v) {
  while (parent[static_cast<std::size_t>(v)] != v) {
    parent[static_cast<std::size_t>(v)] =
        parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(v)])];
    v = parent[static_cast<std::size_t>(v)];
  }
  return v;
}

void join(std::vector<int>& parent, int a, int b) {
  a = root(parent, a);
  b = root(parent, b);
  if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
}

/// sum over the components (of `parent`, over the relevant nodes) of the straight line to the
/// nearest node of another component (0 with fewer than two components).
double separation(const std::vector<Vec2d>& xy, const std::vector<char>& relevant,
                  std::vector<int>& parent) {
  const std::size_t n = xy.size();
  std::vector<int> pool;
  for (std::size_t v = 0; v < n; ++v)
    if (relevant[v]) pool.push_back(static_cast<int>(v));
  constexpr std::size_t k = 8;
  std::vector<double> radius;
  const std::vector<int> near = nearest_points(xy, pool, k, &radius);
  // s(C): the least, over the nodes of component C, straight line to a node of another one.
  std::vector<double> sep(n, INFINITY);
  std::size_t components = 0;
  for (int v : pool) {
    const int c = root(parent, v);
    components += c == v;
    double d = radius[static_cast<std::size_t>(v)];
    for (std::size_t t = 0; t < k; ++t) {
      const int u = near[static_cast<std::size_t>(v) * k + t];
      if (u < 0) break;
      if (root(parent, u) != c) {
        d = std::min(d, (xy[static_cast<std::size_t>(u)] - xy[static_cast<std::size_t>(v)]).norm());
        break;  // nearest first
      }
    }
    sep[static_cast<std::size_t>(c)] = std::min(sep[static_cast<std::size_t>(c)], d);
  }
  double sum = 0.0;
  if (components >= 2)
    for (int v : pool)
      if (root(parent, v) == v && std::isfinite(sep[static_cast<std::size_t>(v)]))
        sum += sep[static_cast<std::size_t>(v)];
  return sum;
}

}  // namespace

LowerBound sparse_bound(const CoverageProblem& p, const std::vector<char>& eligible,
                        const std::vector<char>& need, const StopCondition& stop) {
  const auto t0 = std::chrono::steady_clock::now();
  LowerBound lb;
  lb.method = "none";
  const ArcOracle& o = *p.arcs;
  if (!o.straight_line_bound()) {
    lb.note =
        "sparse mode: the oracle does not say that the straight line bounds its chains of arcs, "
        "and no other bound fits in O(n K) memory";
    return lb;
  }
  const std::size_t n = o.size();
  std::vector<Vec2d> xy(n);
  for (std::size_t v = 0; v < n; ++v) xy[v] = o.position(static_cast<int>(v));
  // Two choices of the POIs to bound (any subset of the needed POIs gives a valid bound): all of
  // them, merged where they share seers; and a greedy set of POIs with pairwise disjoint seers
  // (more, smaller components where seers overlap a lot). The larger wins.
  double best = 0.0;
  for (int pass = 0; pass < 2 && !stop.cancelled(); ++pass) {
    std::vector<int> parent(n);
    std::iota(parent.begin(), parent.end(), 0);
    std::vector<char> relevant(n, 0);
    relevant[0] = 1;
    for (int a : p.start_alternatives)
      if (a >= 0 && static_cast<std::size_t>(a) < n) {
        relevant[static_cast<std::size_t>(a)] = 1;
        join(parent, 0, a);
      }
    for (std::size_t q = 0; q < p.visibility.num_pois(); ++q) {
      if (!need[q]) continue;
      bool clash = false;
      for (ViewpointId v : p.visibility.column(PoiId(q))) {
        const std::size_t u = v.index() + 1;
        clash = clash || (eligible[u] && relevant[u]);
      }
      if (pass == 1 && clash) continue;  // disjoint seers only
      int first = -1;
      for (ViewpointId v : p.visibility.column(PoiId(q))) {
        const int u = static_cast<int>(v.index()) + 1;
        if (!eligible[static_cast<std::size_t>(u)]) continue;
        relevant[static_cast<std::size_t>(u)] = 1;
        if (first < 0) first = u;
        join(parent, first, u);
      }
    }
    best = std::max(best, separation(xy, relevant, parent));
  }
  lb.method = "separation";
  lb.value = best;
  lb.seconds = seconds_since(t0);
  return lb;
}

}  // namespace scantour::tour::detail
