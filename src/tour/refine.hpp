#pragma once
// Internal: the tour search's refinement with real, heading-dependent arcs (tour/search.hpp),
// run after the search on the heading-free working cost. Not a public header.

#include <algorithm>
#include <cstddef>
#include <functional>
#include <span>
#include <vector>

#include "engine.hpp"
#include "scantour/core/stop_condition.hpp"
#include "scantour/tour/problem.hpp"
#include "scantour/tour/search.hpp"

namespace scantour::tour::detail {
/// One candidate move of the refinement: the tour it gives and the bound-screened gain.
struct Candidate {
  double screen = 0.0;
  std::vector<int> nodes;
};

/// Descent with real arcs from a tour of the working-cost search: a move is screened by the
/// bounds of its new legs against the real costs of the legs it removes, and kept only after
/// the changed tour was evaluated with real arcs (docs/algorithms.md).
class Refiner {
 public:
  static constexpr std::size_t kMaxTries = 64;  ///< screened candidates planned per node
  static constexpr std::size_t kBatch = 4;      ///< candidates evaluated together
  /// Longer tours drop redundant stops by screening only (evaluating every removal's whole tour
  /// is O(k^2) arcs a step: minutes at 3 x 10^4 stops).
  static constexpr std::size_t kEvaluateEachStops = 2000;
  /// `subset`: drop and swap moves too; `via`: via points allowed (else redundant stops go).
  Refiner(CoverageProblem& p, const Engine& e, const WorkingCost& lb, Moves moves, bool subset,
          bool via, int neighbours, int threads = 1)
      : threads_(p.arcs->thread_safe() ? std::max(1, threads) : 1),
        p_(p),
        e_(e),
        lb_(lb),
        moves_(moves),
        subset_(subset),
        via_(via),
        K_(static_cast<std::size_t>(neighbours)) {}

  /// Told the share of the arc budget spent before each batch of real arcs (may be empty).
  void set_progress(const std::function<void(const SearchProgress&)>* progress) {
    progress_ = progress;
  }

  /// Descends from `nodes` with real arcs until no screened move improves, the arc budget is
  /// spent or `stop`. `finished` tells whether it ended at a local optimum.
  Tour run(const std::vector<int>& nodes, std::size_t arc_budget, const StopCondition& stop,
           bool& finished);

 private:
  /// The refinement's result: without via points, redundant stops dropped (each judged by a
  /// full evaluation while the budget lasts, by its bound after).
  Tour done(Tour best, bool in_budget);
  /// Without via points every stop observes something no other stop observes: redundant stops
  /// go, the cheapest to lose first.
  Tour drop_redundant(Tour best, bool evaluate_each);
  /// The tour whose legs the moves are screened against (its positions and coverage counts).
  void set_tour(const Tour& t);
  std::span<const PoiId> row(int v) const {
    return p_.visibility.row(ViewpointId(static_cast<std::size_t>(v - 1)));
  }
  int at(int i) const {
    return i >= static_cast<int>(seq_.size()) ? 0 : seq_[static_cast<std::size_t>(i)];
  }
  /// Real cost of leg i (seq[i] -> seq[i + 1]) above its bound.
  double excess(int i) const { return real_[static_cast<std::size_t>(i)] - lb_(at(i), at(i + 1)); }
  double real(int i) const { return real_[static_cast<std::size_t>(i)]; }

  /// Clears the marks of the nodes whose neighbours in the tour changed (and of the nodes next
  /// to those that left it).
  static void mark_changed(const std::vector<int>& before, const std::vector<int>& after,
                           std::vector<char>& looked);

  /// In-tour candidates near v (by the working cost), at most K.
  std::vector<int> near(int v) const;
  /// The screened moves around the node at position i (Or-opt, 2-opt, and with `subset` drop
  /// and swap), those whose screen promises a gain.
  std::vector<Candidate> candidates(int i);

  int threads_;
  CoverageProblem& p_;
  const Engine& e_;
  const WorkingCost& lb_;
  Moves moves_;
  bool subset_, via_;
  std::size_t K_;
  const std::function<void(const SearchProgress&)>* progress_ = nullptr;
  std::vector<int> seq_, pos_, cnt_;
  std::vector<double> real_;
};

}  // namespace scantour::tour::detail
