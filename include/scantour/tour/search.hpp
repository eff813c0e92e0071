#pragma once
// The tour search at survey scale: a large-neighbourhood search over subset and order whose moves
// are judged by cost deltas over K-nearest candidate lists, and a lower bound for every tour.
//
// Sizes: n candidate nodes, m POIs, k stops in the tour, K neighbours per node.
//   memory  O(n K + m + nnz) for the search (nnz: the visibility matrix's entries) in sparse
//           mode (SearchOptions::cost_table; automatic above 4,096 nodes), plus the oracle's own
//           (a matrix instance holds its n x n costs; the planner's arc cache its arcs and bound
//           rows, sparse too above 4,096 nodes); the dense mode adds an n x n float table of the
//           working cost and an m x m table for the bound;
//   time    O(n K log n) for the candidate lists; one descent step O(K) per node looked at
//           (2-opt and Or-opt deltas O(1) on symmetric costs, O(1) after an O(k) prefix sum on
//           asymmetric ones; applying a move O(k)); one ruin-and-recreate round
//           O(r (s K + k0)) for r nodes removed, s seers per POI and k0 the rare full scans.
//
// Heading-dependent arcs (the hybrid A*): the search first runs on a heading-independent
// surrogate (the oracle's lower bound, the grid geodesic), then refines the tour with real arcs:
// a move is screened by the bounds of its new legs against the real costs of the legs it
// removes, estimated with real arcs at the headings the tour has now, and kept only after the
// whole changed stretch was planned again with the headings it really gets (docs/algorithms.md).

#include <cstdint>
#include <functional>
#include <string>

#include "scantour/core/status.hpp"
#include "scantour/tour/problem.hpp"

namespace scantour::tour {

/// How far a search has come (SearchOptions::progress).
struct SearchProgress {
  /// "descent" (the first tour and its descent), "rounds" (ruin and recreate) or "refine" (the
  /// tour planned again with real, heading-dependent arcs).
  const char* phase = "descent";
  /// The phase's share done, in [0, 1]: rounds of the rounds to run or time of its share of the
  /// stop condition (whichever is further); real arcs planned of the refinement's arc budget.
  double fraction = 0.0;
  std::size_t round = 0;   ///< ruin-and-recreate rounds done
  double best_cost = 0.0;  ///< the best tour's cost so far (working cost before "refine")
};

struct SearchOptions {
  std::uint64_t seed = 1;
  /// K: candidates per node for the moves (nearest by the working cost), at least 2.
  int neighbours = 10;
  /// Ruin-and-recreate rounds after the first descent; 0: as many as the stop condition allows.
  /// The result depends only on the seed and the rounds as long as the stop condition does not
  /// bind.
  std::size_t iterations = 0;
  /// Ends the search early after this many rounds in a row without a better tour (0: never).
  std::size_t stall_iterations = 0;
  /// The most nodes one ruin removes (the least is 1).
  int max_removed = 30;
  /// Also insert nodes that observe nothing new where that makes the tour cheaper (via points:
  /// shortcuts where costs break the triangle inequality). Off by default: the paper's tours
  /// stop only where something new is observed.
  bool insert_moves = false;
  /// Heading-dependent oracles: what turning back at a stop costs the vehicle (e.g. pi times its
  /// turning radius), added to the heading-free working cost as w * max(0, -cos(theta)) for
  /// the angle theta between the straight lines into and out of each stop, so that the first
  /// search already avoids U-turns the real arcs would charge for. 0: off.
  double turn_weight = 0.0;
  /// Heading-dependent oracles: the most real arcs the refinement may ask for (a deterministic
  /// budget on top of the stop condition); 0: 8 per stop of the tour, and 200.
  std::size_t refine_arcs = 0;
  /// The default budget of real arcs (refine_arcs 0) scaled by this (0, 1].
  double refine_share = 1.0;
  /// Threads that evaluate candidate moves on real arcs at once (a thread-safe oracle only);
  /// the result does not depend on it.
  int threads = 1;
  /// Plain symmetric TSPs (every node but the start the one seer of one POI; complete,
  /// symmetric, heading-independent costs over points or a dense matrix; no via points): search
  /// them with chained Lin-Kernighan instead (Lin-Kernighan and Or-opt moves over candidate
  /// lists of the K nearest and the nearest per quadrant, double-bridge kicks; a round is one
  /// kick) and bound them without an n x n table, so that 10^4 to 10^6 cities fit in O(n K)
  /// memory. Other problems are searched as without it. Off by default: `scantour solve` sets it,
  /// the planner does not (its coverage problems never qualify either).
  bool lin_kernighan = false;
  /// The covering search's cost table. kAuto: dense (an n x n float table of the working cost,
  /// candidate lists by a scan of every node) up to 4,096 nodes, sparse above (no n x n table
  /// anywhere: the working cost on demand, candidate lists by a grid on the nodes' positions,
  /// O(n K) memory), unless the oracle holds a dense cost array or no positions
  /// (docs/algorithms.md, "Sparse mode"). kDense / kSparse force one.
  enum class CostTable { kAuto, kDense, kSparse };
  CostTable cost_table = CostTable::kAuto;
  /// Compute a lower bound of the optimum (Tour::bound) after the search.
  bool bound = true;
  /// The share of the stop condition's time the bound may take (it runs first, so that a bound
  /// equal to the cost ends the search with a proof).
  double bound_share = 0.15;
  /// Told how far the search has come: at the start of each phase, after every round and before
  /// every batch of real arcs, on the calling thread. Keep it cheap; it must not call back into
  /// the search (to stop it, cancel the stop condition). Not called when empty.
  std::function<void(const SearchProgress&)> progress;

  Status validate() const;
};

/// Ours: builds a tour (greedy cheapest insertion over the POIs, or `start` when given and
/// repaired to cover every coverable POI), descends with 2-opt, Or-opt (runs of 1 to 3, both
/// ways), drop and swap (replace a stop by a node that observes what only it observed), then
/// ruins and recreates (remove 1 to max_removed stops: a run, the stops nearest a seed, or
/// random ones; insert cheapest nodes until every POI is covered again; descend) with
/// record-to-record acceptance, keeping the best tour. Every tour it returns observes every POI
/// some reachable node observes. Status: kOptimal when the bound (or an exact method on small
/// problems) proves it, kLocalOptimum when its last descent ended, kBudgetSpent when the stop
/// condition ended a descent, kCancelled, or kInfeasible with the POIs named.
Tour search(CoverageProblem& p, const SearchOptions& options, const StopCondition& stop,
            const Tour* start = nullptr);

/// True when search() would take the chained Lin-Kernighan for `p` (options.lin_kernighan set
/// and `p` a plain symmetric TSP). Its rounds (kicks) cost more than the other search's: a
/// caller that sizes `iterations` by the nodes may want fewer of them.
bool uses_lin_kernighan(const CoverageProblem& p, const SearchOptions& options);

/// Descent only, with the chosen moves over every pair (no candidate lists): 2-opt, or Or-opt.
/// Never raises the cost; real arcs on heading-dependent oracles (each kept move re-evaluated).
enum class Moves { kTwoOpt, kOrOpt, kAll };
Tour descend(CoverageProblem& p, const Tour& start, Moves moves, const StopCondition& stop);

struct LowerBound {
  double value = 0.0;  ///< never above the optimum over the coverable POIs
  std::string method;  ///< "1-tree", "assignment", "exact", "separation" (sparse) or "none"
  std::string note;    ///< why there is none (method "none"), when known
  int iterations = 0;
  double seconds = 0.0;
};

/// A lower bound of the cheapest closed walk from the start that passes a node observing each
/// coverable POI (docs/algorithms.md proves it): Held-Karp's 1-tree with subgradient steps over
/// the graph whose vertices are the start and the POIs, an edge weighing the cheapest bound
/// between a node that sees one end and a node that sees the other (0 when one node sees both),
/// symmetrised by the cheaper direction; on asymmetric costs also the assignment bound over the
/// directed weights; the larger wins. `upper` (a known tour's cost, or infinity) steers the
/// subgradient steps. O(m^2) per 1-tree step, O(m^3) for the assignment; within `stop`.
LowerBound lower_bound(CoverageProblem& p, double upper, const StopCondition& stop);

}  // namespace scantour::tour
