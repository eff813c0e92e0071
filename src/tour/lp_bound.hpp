#pragma once
// Internal: the covering tour's LP relaxation bound (docs/algorithms.md, "The LP bound"),
// solved with COIN-OR CLP behind this interface (no CLP header outside lp_bound.cpp).

#include <functional>
#include <vector>

#include "scantour/core/stop_condition.hpp"
#include "scantour/core/visibility_matrix.hpp"
#include "scantour/tour/search.hpp"

namespace scantour::tour::detail {

struct LpBoundOptions {
  /// Above this many LP nodes (the depot and the eligible nodes that see a needed POI) there
  /// is no LP bound: pricing every edge is O(nodes^2) a round and the costs take 4 nodes^2 bytes.
  std::size_t max_nodes = 2500;
  int neighbours = 10;  ///< the first support: each node's edges to its K cheapest
  /// Rounds that add priced edges to the support (-1: no limit; 0: the first support only,
  /// the bound then rests on the reduced costs of the edges left out).
  int pricing_rounds = -1;
  std::size_t max_cuts = 400;  ///< cuts added a round
  /// At most this many rounds (separation, pricing, a CLP solve each): a count of work, so that
  /// the same input gives the same bound on a quiet machine (plans are compared byte for byte);
  /// -1: no limit. The LP tails off slowly (on the 100-POI district 25 rounds give 2,292, 135
  /// rounds 2,508).
  int max_rounds = 25;
  /// And at most this long (and within the stop condition): the clock only guards the count.
  double seconds = 3.0;
};

/// The LP bound over the same inputs as covering_bound() (bound.hpp; `w` bounds every chain of
/// arcs, `starts` the other nodes a walk may start at). Valid whenever it stops (within
/// `stop`; `upper` ends it once reached): method "LP", or "none" with a note when it does not
/// apply (too many nodes, a start that also observes).
LowerBound lp_bound(const VisibilityMatrix& vis, const std::vector<char>& eligible,
                    const std::vector<char>& need, const std::vector<int>& starts, std::size_t n,
                    const std::function<double(int, int)>& w, double upper,
                    const StopCondition& stop, const LpBoundOptions& options = {});

/// The bound the search reports: the larger of covering_bound() (first, within `stop`) and
/// lp_bound() (in what is left of it); method names the winner, the other's value in
/// parentheses.
LowerBound strongest_bound(const VisibilityMatrix& vis, const std::vector<char>& eligible,
                           const std::vector<char>& need, const std::vector<int>& starts,
                           std::size_t n, const std::function<double(int, int)>& w, double upper,
                           const StopCondition& stop);

}  // namespace scantour::tour::detail
