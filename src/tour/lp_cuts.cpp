// The LP bound's cut separation (lp_cuts.hpp): components, then minimum cuts by maximum flow.

#include "lp_cuts.hpp"

#include <algorithm>
#include <numeric>

#include "max_flow.hpp"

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

/// The subtour cut of U for its node of largest y (the strongest of its subtour cuts).
LpCut subtour_cut(std::vector<int> set, const std::vector<double>& y) {
  LpCut c;
  std::sort(set.begin(), set.end());
  c.node = set.front();
  for (int v : set)
    if (y[static_cast<std::size_t>(v)] > y[static_cast<std::size_t>(c.node)]) c.node = v;
  c.set = std::move(set);
  return c;
}

/// Cuts of the components without the depot: x(delta(C)) = 0 there.
std::vector<LpCut> component_cuts(int n, const std::vector<LpEdgeValue>& edges,
                                  const std::vector<double>& y,
                                  const std::vector<std::vector<int>>& seers, double tol) {
  std::vector<int> parent(static_cast<std::size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  for (const LpEdgeValue& e : edges) {
    const int a = root(parent, e.a), b = root(parent, e.b);
    if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }
  std::vector<std::vector<int>> members(static_cast<std::size_t>(n));
  for (int v = 1; v < n; ++v) members[static_cast<std::size_t>(root(parent, v))].push_back(v);
  std::vector<LpCut> out;
  for (int r = 1; r < n; ++r) {
    const auto& m = members[static_cast<std::size_t>(r)];
    if (m.empty() || root(parent, r) == 0) continue;
    double top = 0.0;
    for (int v : m) top = std::max(top, y[static_cast<std::size_t>(v)]);
    if (2.0 * top > tol) out.push_back(subtour_cut(m, y));
  }
  // A POI none of whose seers is in the depot's component: U = the union of their components.
  for (const auto& s : seers) {
    std::vector<int> roots;
    bool at_depot = false;
    for (int v : s) {
      const int r = root(parent, v);
      at_depot = at_depot || r == 0;
      roots.push_back(r);
    }
    if (at_depot) continue;
    std::sort(roots.begin(), roots.end());
    roots.erase(std::unique(roots.begin(), roots.end()), roots.end());
    LpCut c;
    for (int r : roots) {
      const auto& m = members[static_cast<std::size_t>(r)];
      c.set.insert(c.set.end(), m.begin(), m.end());
    }
    std::sort(c.set.begin(), c.set.end());
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace

std::vector<LpCut> separate_cuts(int n, const std::vector<LpEdgeValue>& edges,
                                 const std::vector<double>& y,
                                 const std::vector<std::vector<int>>& seers, std::size_t max_cuts,
                                 double tol, const StopCondition& stop) {
  std::vector<LpCut> out = component_cuts(n, edges, y, seers, tol);
  if (out.size() >= max_cuts) {
    out.resize(max_cuts);
    return out;
  }
  // One graph with a spare node n (the seers' common source for the covering cuts).
  MaxFlow base(n + 1);
  for (const LpEdgeValue& e : edges) base.add_edge(e.a, e.b, e.x);
  std::vector<int> order;
  for (int v = 1; v < n; ++v)
    if (y[static_cast<std::size_t>(v)] > tol) order.push_back(v);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return y[static_cast<std::size_t>(a)] > y[static_cast<std::size_t>(b)];
  });
  // passed[v]: the flow from v to the depot reached 2 y_v.
  std::vector<char> passed(static_cast<std::size_t>(n), 0), in_cut(static_cast<std::size_t>(n), 0);
  for (const LpCut& c : out)
    for (int u : c.set) in_cut[static_cast<std::size_t>(u)] = 1;
  MaxFlow f = base;
  for (int v : order) {
    if (out.size() >= max_cuts || stop.expired()) return out;
    if (in_cut[static_cast<std::size_t>(v)]) continue;  // a cut of this round holds it already
    const double need = 2.0 * y[static_cast<std::size_t>(v)];
    if (f.run(v, 0, need) >= need - tol) {
      passed[static_cast<std::size_t>(v)] = 1;
      continue;
    }
    const std::vector<char> side = f.source_side(v);
    std::vector<int> set;
    for (int u = 1; u < n; ++u)
      if (side[static_cast<std::size_t>(u)]) {
        set.push_back(u);
        in_cut[static_cast<std::size_t>(u)] = 1;
      }
    out.push_back(subtour_cut(std::move(set), y));
  }
  for (const auto& s : seers) {
    if (out.size() >= max_cuts || stop.expired()) return out;
    bool covered = true;  // a component cut holds every seer already
    for (int v : s) covered = covered && in_cut[static_cast<std::size_t>(v)];
    for (int v : s)
      covered = covered || (passed[static_cast<std::size_t>(v)] &&
                            2.0 * y[static_cast<std::size_t>(v)] >= 2.0 - tol);
    if (covered) continue;
    MaxFlow g = base;
    for (int v : s) g.add_edge(n, v, 1e9);
    if (g.run(n, 0, 2.0) >= 2.0 - tol) continue;
    const std::vector<char> side = g.source_side(n);
    LpCut c;
    for (int u = 1; u < n; ++u)
      if (side[static_cast<std::size_t>(u)]) c.set.push_back(u);
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace scantour::tour::detail
