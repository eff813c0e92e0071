// 2-opt, Or-opt and our local search over subset and order. Every move is judged by the real
// cost of the whole tour (arcs depend on the heading the vehicle arrives with).

#include <algorithm>
#include <chrono>

#include "scantour/core/random.hpp"
#include "scantour/tour/solvers.hpp"

namespace scantour::tour {
namespace {

constexpr double kEps = 1e-9;

struct Search {
  CoverageProblem& p;
  const StopCondition& stop;
  bool insert_moves = false;
  std::size_t evals = 0;
  bool stopped = false;

  /// The tour's real cost, or a pruned tour if it cannot come in under `bound`.
  Tour eval(const std::vector<int>& nodes, double bound = kNoArc) {
    ++evals;
    if (stop.should_stop(evals)) stopped = true;
    return evaluate(p, nodes, bound);
  }
  bool better(const Tour& a, const Tour& b) const { return a.cost < b.cost - kEps; }

  /// First improvement: the first candidate, in order, that beats `best` replaces it.
  bool first_better(const std::vector<std::vector<int>>& cands, Tour& best) {
    const double bound = best.cost - kEps;
    for (std::size_t i = 0; i < cands.size() && !stopped; ++i) {
      Tour t = eval(cands[i], bound);
      if (better(t, best)) {
        best = std::move(t);
        return true;
      }
    }
    return false;
  }
};

bool two_opt_pass(Search& s, Tour& best) {
  const std::size_t k = best.nodes.size();
  std::vector<std::vector<int>> cands;
  for (std::size_t i = 0; i + 1 < k; ++i)
    for (std::size_t j = i + 1; j < k; ++j) {
      std::vector<int> cand = best.nodes;
      std::reverse(cand.begin() + static_cast<std::ptrdiff_t>(i),
                   cand.begin() + static_cast<std::ptrdiff_t>(j) + 1);
      cands.push_back(std::move(cand));
    }
  return s.first_better(cands, best);
}

bool or_opt_pass(Search& s, Tour& best) {
  const std::size_t k = best.nodes.size();
  std::vector<std::vector<int>> cands;
  for (std::size_t len = 1; len <= 3 && len < k; ++len)
    for (std::size_t i = 0; i + len <= k; ++i) {
      std::vector<int> seg(best.nodes.begin() + static_cast<std::ptrdiff_t>(i),
                           best.nodes.begin() + static_cast<std::ptrdiff_t>(i + len));
      std::vector<int> rest = best.nodes;
      rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(i),
                 rest.begin() + static_cast<std::ptrdiff_t>(i + len));
      for (int dir = 0; dir < 2; ++dir) {
        if (dir) std::reverse(seg.begin(), seg.end());
        for (std::size_t j = 0; j <= rest.size(); ++j) {
          if (j == i && dir == 0) continue;
          std::vector<int> cand = rest;
          cand.insert(cand.begin() + static_cast<std::ptrdiff_t>(j), seg.begin(), seg.end());
          cands.push_back(std::move(cand));
        }
      }
    }
  return s.first_better(cands, best);
}

/// Drop a node the others make redundant.
bool drop_pass(Search& s, Tour& best) {
  std::vector<std::vector<int>> cands;
  for (std::size_t i = 0; i < best.nodes.size(); ++i) {
    std::vector<int> cand = best.nodes;
    cand.erase(cand.begin() + static_cast<std::ptrdiff_t>(i));
    if (covers(s.p, cand)) cands.push_back(std::move(cand));
  }
  return s.first_better(cands, best);
}

/// Replace a node by one outside the tour that keeps the cover, at every insertion place.
bool swap_pass(Search& s, Tour& best) {
  const int n = static_cast<int>(s.p.num_nodes());
  std::vector<std::vector<int>> cands;
  for (std::size_t i = 0; i < best.nodes.size(); ++i) {
    std::vector<int> rest = best.nodes;
    rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(i));
    for (int v = 1; v <= n; ++v) {
      if (std::find(best.nodes.begin(), best.nodes.end(), v) != best.nodes.end()) continue;
      std::vector<int> probe = rest;
      probe.push_back(v);
      if (!covers(s.p, probe)) continue;
      for (std::size_t j = 0; j <= rest.size(); ++j) {
        std::vector<int> cand = rest;
        cand.insert(cand.begin() + static_cast<std::ptrdiff_t>(j), v);
        cands.push_back(std::move(cand));
      }
    }
  }
  return s.first_better(cands, best);
}

/// Insert a node that observes nothing new when it makes the tour cheaper: a shortcut where
/// costs break the triangle inequality (heading-dependent arcs do: a stop can turn the vehicle).
bool insert_pass(Search& s, Tour& best) {
  const int n = static_cast<int>(s.p.num_nodes());
  std::vector<std::vector<int>> cands;
  for (int v = 1; v <= n; ++v) {
    if (std::find(best.nodes.begin(), best.nodes.end(), v) != best.nodes.end()) continue;
    for (std::size_t j = 0; j <= best.nodes.size(); ++j) {
      std::vector<int> cand = best.nodes;
      cand.insert(cand.begin() + static_cast<std::ptrdiff_t>(j), v);
      cands.push_back(std::move(cand));
    }
  }
  return s.first_better(cands, best);
}

void descend(Search& s, Tour& t, bool subset_moves) {
  while (!s.stopped) {
    if (subset_moves && (drop_pass(s, t) || swap_pass(s, t))) continue;
    if (two_opt_pass(s, t)) continue;
    if (or_opt_pass(s, t)) continue;
    // Last, since it is the dearest (every place for every node outside the tour).
    if (subset_moves && s.insert_moves && insert_pass(s, t)) continue;
    break;
  }
}

Tour finish(Tour t, const Tour& from, CoverageProblem& p,
            std::chrono::steady_clock::time_point t0) {
  t.unobserved.clear();
  for (std::size_t q = 0; q < p.visibility.num_pois(); ++q) {
    bool seen = false;
    for (int v : t.nodes) seen = seen || p.visibility.sees(ViewpointId(v - 1), PoiId(q));
    if (!seen) t.unobserved.push_back(PoiId(q));
  }
  t.status = !t.feasible()          ? TourStatus::kInfeasible
             : t.unobserved.empty() ? TourStatus::kImproved
                                    : TourStatus::kPartial;
  t.message = t.unobserved.empty() ? "" : from.message;
  t.arcs_planned = p.arcs->planned();
  t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return t;
}

}  // namespace

Tour two_opt(CoverageProblem& p, const Tour& start, const StopCondition& stop) {
  const auto t0 = std::chrono::steady_clock::now();
  Search s{p, stop};
  Tour best = evaluate(p, start.nodes);
  while (!s.stopped && two_opt_pass(s, best)) {
  }
  return finish(std::move(best), start, p, t0);
}

Tour or_opt(CoverageProblem& p, const Tour& start, const StopCondition& stop) {
  const auto t0 = std::chrono::steady_clock::now();
  Search s{p, stop};
  Tour best = evaluate(p, start.nodes);
  while (!s.stopped && or_opt_pass(s, best)) {
  }
  return finish(std::move(best), start, p, t0);
}

namespace {

/// Inserts nodes (most missing POIs first, at the cheapest place) until the tour covers every
/// coverable POI: the paper's tour can miss some when its weights fall to zero early.
Tour repair(Search& s, Tour t, Rng* rng = nullptr) {
  const int n = static_cast<int>(s.p.num_nodes());
  while (!covers(s.p, t.nodes) && !s.stopped) {
    std::vector<char> seen(s.p.visibility.num_pois(), 0);
    for (int v : t.nodes)
      for (PoiId q : s.p.visibility.row(ViewpointId(v - 1))) seen[q.index()] = 1;
    int best_v = -1, best_gain = 0;
    std::vector<int> useful;
    for (int v = 1; v <= n; ++v) {
      if (std::find(t.nodes.begin(), t.nodes.end(), v) != t.nodes.end()) continue;
      int gain = 0;
      for (PoiId q : s.p.visibility.row(ViewpointId(v - 1))) gain += !seen[q.index()];
      if (gain > 0) useful.push_back(v);
      if (gain > best_gain) {
        best_gain = gain;
        best_v = v;
      }
    }
    if (best_v < 0) break;
    // Randomised repair (in perturbations): half the time any node that adds something.
    if (rng && rng->uniform() < 0.5) best_v = useful[rng->below(useful.size())];
    Tour best_t;
    for (std::size_t j = 0; j <= t.nodes.size(); ++j) {
      std::vector<int> cand = t.nodes;
      cand.insert(cand.begin() + static_cast<std::ptrdiff_t>(j), best_v);
      Tour c = s.eval(cand, best_t.cost);
      if (c.cost < best_t.cost) best_t = std::move(c);
    }
    if (!best_t.feasible()) break;
    t = std::move(best_t);
  }
  return t;
}

}  // namespace

Tour improve(CoverageProblem& p, const Tour& start, const LocalSearchOptions& opt,
             const StopCondition& stop) {
  const auto t0 = std::chrono::steady_clock::now();
  Search s{p, stop, opt.insert_moves};
  Tour best = repair(s, evaluate(p, start.nodes));
  if (!best.feasible()) return finish(std::move(best), start, p, t0);
  descend(s, best, true);
  Rng rng(opt.seed);
  // Ruin and recreate: drop one to three random nodes, reverse a random stretch, repair the
  // cover (randomised), descend; keep the result if it beats the best.
  for (int r = 0; r < opt.restarts && !s.stopped; ++r) {
    Tour cand = best;
    const std::size_t drop = std::min<std::size_t>(cand.nodes.size(), 1 + rng.below(3));
    for (std::size_t d = 0; d < drop; ++d)
      cand.nodes.erase(cand.nodes.begin() +
                       static_cast<std::ptrdiff_t>(rng.below(cand.nodes.size())));
    if (cand.nodes.size() >= 2) {
      const auto i = rng.below(cand.nodes.size()), j = rng.below(cand.nodes.size());
      std::reverse(cand.nodes.begin() + static_cast<std::ptrdiff_t>(std::min(i, j)),
                   cand.nodes.begin() + static_cast<std::ptrdiff_t>(std::max(i, j)) + 1);
    }
    Tour t = repair(s, s.eval(cand.nodes), &rng);
    if (!t.feasible() || !covers(p, t.nodes)) continue;
    descend(s, t, true);
    if (s.better(t, best)) best = std::move(t);
  }
  return finish(std::move(best), start, p, t0);
}

}  // namespace scantour::tour
