#pragma once
// Internal: the LP bound's cut separation (lp_bound.cpp) on the support graph of a fractional
// solution: subtour cuts x(delta(U)) >= 2 y_v and covering cuts x(delta(U)) >= 2 for sets U
// that leave out the depot (LP node 0).

#include <vector>

#include "scantour/core/stop_condition.hpp"

namespace scantour::tour::detail {

struct LpCut {
  std::vector<int> set;  ///< U, sorted LP nodes, never 0
  int node = -1;         ///< subtour cut: x(delta(U)) >= 2 y_node; -1: covering cut (>= 2)
};

struct LpEdgeValue {
  int a, b;
  double x;
};

/// Violated cuts (by more than `tol`) of the solution `edges` (x > 0 only) and `y` (y[0] = 1,
/// the depot) over `n` LP nodes; `seers[q]`: the LP nodes that see POI q. First the cuts of
/// the connected components without the depot (cheap); then minimum cuts by
/// maximum flow to the depot from each node with y > 0 and from each POI's seers at once.
/// At most `max_cuts`; stops early when `stop` has expired.
std::vector<LpCut> separate_cuts(int n, const std::vector<LpEdgeValue>& edges,
                                 const std::vector<double>& y,
                                 const std::vector<std::vector<int>>& seers, std::size_t max_cuts,
                                 double tol, const StopCondition& stop);

}  // namespace scantour::tour::detail
