#pragma once
// Internal: a small maximum flow (Dinic) on an undirected graph with real capacities, for the
// LP bound's cut separation (lp_cuts.cpp).

#include <vector>

namespace scantour::tour::detail {

class MaxFlow {
 public:
  explicit MaxFlow(int nodes);
  /// An undirected edge: capacity `cap` each way.
  void add_edge(int a, int b, double cap);
  /// The largest flow from `s` to `t`, stopping once it reaches `limit` (then the value is
  /// at least `limit`, not necessarily the maximum). Resets the flows of earlier runs first.
  double run(int s, int t, double limit);
  /// After run(): the nodes reachable from `s` in the residual graph (the source side of a
  /// minimum cut when the flow did not reach its limit).
  std::vector<char> source_side(int s) const;
  int size() const { return static_cast<int>(head_.size()); }

 private:
  struct Edge {
    int to;
    double cap, flow;
  };
  std::vector<Edge> edges_;
  std::vector<std::vector<int>> head_;
  std::vector<int> level_, next_;
  bool levels(int s, int t);
  double push(int v, int t, double f);
};

}  // namespace scantour::tour::detail
