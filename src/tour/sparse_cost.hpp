#pragma once
// Internal to tour/: the covering search's sparse mode (docs/algorithms.md, "Sparse mode"): the
// working cost as a callback over per-node candidate lists found with a grid on the nodes'
// positions, the set-up of the search without an n x n table, and a lower bound in O(n K).

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "engine.hpp"
#include "scantour/tour/problem.hpp"
#include "scantour/tour/search.hpp"

namespace scantour::tour::detail {

/// Above this many nodes (a dense float table of n^2 * 4 bytes over 64 MiB) the search runs in
/// sparse mode on its own, unless the oracle holds a dense array of its costs already or its
/// positions are all the same point (then the candidate lists could not be found by position).
inline constexpr std::size_t kSparseNodes = 4096;

/// True when search() runs `p` in sparse mode under `options` (SearchOptions::cost_table).
bool use_sparse(const CoverageProblem& p, const SearchOptions& options);

/// The working cost without an n x n table. Heading-independent oracles: cost() itself, O(1)
/// per pair. Others: the oracle's lower_bound() kept for each node and its `width` nearest
/// candidates by position (both directions), looked up by binary search, and the oracle's
/// cheap_lower_bound() for every other pair. Memory O(n width).
class SparseCost {
 public:
  /// `pool`: the nodes the lists range over (the start and the eligible candidates). Once
  /// `stop` has expired, pairs not asked for yet take the cheap bound.
  SparseCost(ArcOracle& oracle, bool exact, const std::vector<int>& pool, std::size_t width,
             const StopCondition& stop);
  double operator()(int a, int b) const;
  WorkingCost working() const;
  /// Row v: the `width()` nearest pool nodes of pool node v by position, by index (-1 padded).
  const std::vector<int>& near() const { return near_; }
  std::size_t width() const { return w_; }
  /// Every pair (v, u) of the lists has cost(v, u) == cost(u, v) (whole numbers: `integral`).
  bool sampled_symmetric() const { return symmetric_; }
  bool sampled_integral() const { return integral_; }

 private:
  ArcOracle* o_;
  bool exact_;
  std::size_t n_, w_;
  std::vector<int> near_;
  std::vector<float> out_, in_;  ///< lower_bound(v, u) and lower_bound(u, v) per list entry
  bool symmetric_ = true, integral_ = true;
  /// The entry of u in row v, or -1.
  long find(int v, int u) const;
};

/// What search.cpp's Setup holds, computed without n^2 work or memory: eligibility from the
/// oracle's cost shape or its per-pair chain bounds from and to the start, symmetry and whole
/// numbers from the cost shape or sampled over the candidate lists.
struct SparseSetup {
  std::size_t n = 0;
  std::vector<char> eligible, need;
  std::shared_ptr<const SparseCost> cost;
  bool exact = false, symmetric = true, integral = true, one_seer = true;
  std::vector<PoiId> unreachable;
};
SparseSetup prepare_sparse(CoverageProblem& p, bool via, std::size_t width,
                           const StopCondition& stop);

/// Both set-ups' last step: the POIs to observe (`need[q]`: an eligible node sees q), those seen
/// only by nodes that are not eligible (`unreachable`), and whether every POI has one seer and
/// every seer sees one POI (`one_seer`: a plain TSP). Node v is viewpoint v - 1. O(rows).
void mark_needs(const VisibilityMatrix& vis, const std::vector<char>& eligible,
                std::vector<char>& need, std::vector<PoiId>& unreachable, bool& one_seer);

/// The sparse mode's lower bound (docs/algorithms.md proves it): with the start (and its
/// alternatives) and the needed POIs' eligible seers merged into components wherever they share
/// a node, every component must be entered and left by the walk, so it costs at least the sum
/// over components of the straight line from the component to its nearest other component
/// (found over 8 nearest neighbours by position, or the 8th neighbour's distance where none of
/// them lies in another component). Valid only where the straight line bounds every chain of
/// arcs (ArcOracle::straight_line_bound); else method "none" with the reason in `note`.
LowerBound sparse_bound(const CoverageProblem& p, const std::vector<char>& eligible,
                        const std::vector<char>& need, const StopCondition& stop);

}  // namespace scantour::tour::detail
