#pragma once
// Solvers of the explorational TSP: the paper's method (Algorithm 1 with Algorithm 2), 2-opt and
// Or-opt on real arcs, our local search over subset and order, exhaustive search with branch
// and bound, and an exact dynamic programme for small matrix instances.

#include <cstdint>
#include <functional>
#include <limits>

#include "scantour/core/status.hpp"
#include "scantour/tour/coverage_state.hpp"
#include "scantour/tour/problem.hpp"

namespace scantour::tour {

struct PaperOptions {
  /// The weights update: the paper's Algorithm 2 as printed, or the exact one.
  CoverageState::Update update = CoverageState::Update::kPaper;
};

/// Gehrung et al., Algorithm 1: from the tour's last node, queue every node by
/// weight / Euclidean distance; pop the best; if its real arc is unknown, plan it, rescore with
/// the real cost and push it back; if known, append it and update the weights (Algorithm 2);
/// repeat until the weights sum to zero; close the tour to the start. Nodes that cannot be
/// reached are skipped; POIs left unobserved are listed in the result.
Tour solve_paper(CoverageProblem& p, const PaperOptions& options = {});

/// 2-opt: reverse a stretch of the tour when that lowers the real cost (on heading-dependent
/// arcs the changed tour is planned again, since a reversal changes headings). Keeps the nodes;
/// never raises the cost. Up to 100 candidates per node (every pair below 100 nodes).
Tour two_opt(CoverageProblem& p, const Tour& t, const StopCondition& stop);
/// Or-opt: move a run of 1 to 3 nodes elsewhere (either direction) when that lowers the cost.
Tour or_opt(CoverageProblem& p, const Tour& t, const StopCondition& stop);

// Ours (the search over subset and order at any size) is tour::search() in tour/search.hpp.

struct ExhaustiveOptions {
  bool branch_and_bound = true;
  /// A known tour (e.g. from the local search) as the first bound: prunes from the start.
  std::vector<int> incumbent;
  /// Called with the cost of every complete valid tour (all of them when branch_and_bound is
  /// off): for a histogram of tour lengths.
  std::function<void(double cost, const std::vector<int>& nodes)> on_tour;
  /// Stop (as the stop condition would) once this many arcs have been planned by the search:
  /// a deterministic bound on its work where arcs are dear.
  std::size_t max_new_arcs = std::numeric_limits<std::size_t>::max();
  /// Told the search steps taken and the complete tours checked so far, every 1,024 steps and after
  /// each new arc, on the calling thread (keep it cheap). Not called when empty.
  std::function<void(std::size_t steps, std::size_t tours)> progress;

  /// The message names the option: the incumbent's nodes must be candidate nodes (>= 1, no
  /// repeats; nodes beyond the problem are the caller's to rule out; an incumbent that does not
  /// cover the POIs is ignored by exhaustive()).
  Status validate() const;
};

/// Every valid tour: an order of nodes in which each node observes some POI not observed before
/// it, ending when all coverable POIs are observed, from the start and back; real arcs.
/// With branch and bound on `lower_bound` of the remaining return arc, the optimum is proved
/// sooner. Status: kOptimal when the search space was exhausted with a tour, kInfeasible when
/// it was exhausted without one, kBudgetSpent when the stop condition (or max_new_arcs) ended
/// it first (also before any tour was found), kCancelled when its cancel flag did.
/// `tours_checked` counts complete tours evaluated.
Tour exhaustive(CoverageProblem& p, const ExhaustiveOptions& options, const StopCondition& stop);

/// Exact optimum for matrix instances (heading-independent arcs) by dynamic programming over
/// subsets of nodes (Held-Karp extended to coverage): any subset whose nodes observe every
/// coverable POI, in any order. Up to 20 nodes; fails (kInfeasible with a message) beyond.
Tour exact_dp(CoverageProblem& p);

}  // namespace scantour::tour
