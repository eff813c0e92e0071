#pragma once
// Solvers of the explorational TSP: the paper's method (Algorithm 1 with Algorithm 2), 2-opt and
// Or-opt on real arcs, our local search over subset and order, exhaustive search with branch
// and bound, and an exact dynamic programme for small matrix instances.

#include <cstdint>
#include <functional>
#include <limits>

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

/// 2-opt: reverse a stretch of the tour when that lowers the real cost (every touched arc is
/// re-planned, since a reversal changes headings). Never raises the cost.
Tour two_opt(CoverageProblem& p, const Tour& t, const StopCondition& stop);
/// Or-opt: move a run of 1 to 3 nodes elsewhere (either direction) when that lowers the cost.
Tour or_opt(CoverageProblem& p, const Tour& t, const StopCondition& stop);

struct LocalSearchOptions {
  std::uint64_t seed = 1;
  int restarts = 64;  ///< ruin-and-recreate rounds after the first descent (the stop condition may
                      ///< end them sooner)
  /// Also insert nodes that observe nothing new where that makes the tour cheaper (via points:
  /// shortcuts where costs break the triangle inequality). Off by default: the paper's tours,
  /// and the exhaustive search's, stop only where something new is observed.
  bool insert_moves = false;
};

/// Ours: descent over subset and order, keeping every coverable POI covered: drop a redundant
/// node; replace a node by another that covers what it alone covered, inserted at its cheapest
/// place; 2-opt and Or-opt; then ruin and recreate (drop one to three random nodes, reverse a
/// stretch, repair the cover, descend again) under the seed. Starts from `start` (first repairing
/// its cover, should the paper's weights have stopped it early) and never returns a costlier
/// tour than the repaired start.
Tour improve(CoverageProblem& p, const Tour& start, const LocalSearchOptions& options,
             const StopCondition& stop);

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
};

/// Every valid tour: an order of nodes in which each node observes some POI not observed before
/// it, ending when all coverable POIs are observed, from the start and back; real arcs.
/// With branch and bound on `lower_bound` of the remaining return arc, the optimum is proved
/// sooner. The result is kOptimal unless the stop condition ended the search (kImproved).
/// `tours_checked` counts complete tours evaluated.
Tour exhaustive(CoverageProblem& p, const ExhaustiveOptions& options, const StopCondition& stop);

/// Exact optimum for matrix instances (heading-independent arcs) by dynamic programming over
/// subsets of nodes (Held-Karp extended to coverage): any subset whose nodes observe every
/// coverable POI, in any order. Up to 20 nodes; fails (kInfeasible with a message) beyond.
Tour exact_dp(CoverageProblem& p);

}  // namespace scantour::tour
