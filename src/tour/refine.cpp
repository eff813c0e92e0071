// The tour search's refinement with real arcs (refine.hpp): screened moves, evaluated in
// fixed batches on parallel_for, so that neither the arcs asked for nor the result depend on
// the thread count.

#include "refine.hpp"

#include <cmath>

#include "scantour/core/parallel.hpp"

namespace scantour::tour::detail {

Tour Refiner::run(const std::vector<int>& nodes, std::size_t arc_budget, const StopCondition& stop,
                  bool& finished) {
  const std::size_t arcs0 = p_.arcs->planned();
  if (progress_ && *progress_) {  // planning every leg of the tour first may take a while
    SearchProgress sp;
    sp.phase = "refine";
    (*progress_)(sp);
  }
  Tour best = evaluate(p_, nodes);
  finished = false;
  std::vector<char> looked(p_.arcs->size(), 0);
  while (true) {
    if (stop.expired() || p_.arcs->planned() - arcs0 >= arc_budget)
      return done(std::move(best), false);
    set_tour(best);
    // Positions by the excess of their legs over the bounds, largest first.
    const int k = static_cast<int>(seq_.size()) - 1;
    std::vector<std::pair<double, int>> order;
    for (int i = 1; i <= k; ++i) {
      if (looked[static_cast<std::size_t>(seq_[static_cast<std::size_t>(i)])]) continue;
      order.emplace_back(-(excess(i - 1) + excess(i)), i);
    }
    std::sort(order.begin(), order.end());
    bool improved = false;
    for (const auto& [neg, i] : order) {
      (void)neg;
      if (stop.expired() || p_.arcs->planned() - arcs0 >= arc_budget)
        return done(std::move(best), false);
      const int a = seq_[static_cast<std::size_t>(i)];
      std::vector<Candidate> cands = candidates(i);
      std::sort(cands.begin(), cands.end(), [](const Candidate& x, const Candidate& y) {
        return x.screen < y.screen || (x.screen == y.screen && x.nodes < y.nodes);
      });
      cands.erase(
          std::unique(cands.begin(), cands.end(),
                      [](const Candidate& x, const Candidate& y) { return x.nodes == y.nodes; }),
          cands.end());
      const double eps = 1e-9 * std::max(1.0, best.cost < kNoArc ? best.cost : 1.0);
      // Best screened first, until one improves (each costs its new arcs; the budget binds).
      // In batches of kBatch, evaluated on up to `threads_` threads; the first that
      // improves, in order, wins. The batches do not depend on the thread count, so neither
      // do the arcs asked for nor the result.
      const std::size_t tries_here = std::min(cands.size(), kMaxTries);
      for (std::size_t c0 = 0; c0 < tries_here && !improved; c0 += kBatch) {
        if (stop.expired() || p_.arcs->planned() - arcs0 >= arc_budget)
          return done(std::move(best), false);
        if (progress_ && *progress_) {
          SearchProgress sp;
          sp.phase = "refine";
          sp.fraction =
              std::min(1.0, static_cast<double>(p_.arcs->planned() - arcs0) /
                                static_cast<double>(std::max<std::size_t>(1, arc_budget)));
          sp.best_cost = best.cost;
          (*progress_)(sp);
        }
        const std::size_t c1 = std::min(tries_here, c0 + kBatch);
        const double bound = best.cost < kNoArc ? best.cost - eps : kNoArc;
        std::vector<Tour> got(c1 - c0);
        parallel_for(c1 - c0, threads_,
                     [&](std::size_t c) { got[c] = evaluate(p_, cands[c0 + c].nodes, bound); });
        for (Tour& t : got) {
          if (t.feasible() && (!best.feasible() || t.cost < best.cost - eps)) {
            // Nodes whose neighbours changed are looked at again.
            mark_changed(best.nodes, t.nodes, looked);
            best = std::move(t);
            improved = true;
            break;
          }
        }
      }
      if (improved) break;
      looked[static_cast<std::size_t>(a)] = 1;
    }
    if (!improved) {
      finished = true;
      return done(std::move(best), true);
    }
  }
}

Tour Refiner::done(Tour best, bool in_budget) {
  return subset_ && !via_ ? drop_redundant(std::move(best), in_budget) : best;
}

Tour Refiner::drop_redundant(Tour best, bool evaluate_each) {
  evaluate_each = evaluate_each && best.nodes.size() <= kEvaluateEachStops;
  auto without = [&](std::size_t i) {
    std::vector<int> ns(seq_.begin() + 1, seq_.end());
    ns.erase(ns.begin() + static_cast<std::ptrdiff_t>(i) - 1);
    return ns;
  };
  while (true) {
    set_tour(best);
    Tour pick;
    double pick_screen = INFINITY;
    std::size_t pick_at = 0;
    for (std::size_t i = 1; i < seq_.size(); ++i) {
      bool removable = true;
      for (PoiId q : row(seq_[i])) removable = removable && (!e_.needed(q) || cnt_[q.index()] >= 2);
      if (!removable) continue;
      if (evaluate_each) {
        Tour t = evaluate(p_, without(i));
        if (t.feasible() && (!pick.feasible() || t.cost < pick.cost)) pick = std::move(t);
      } else {
        // Out of budget (or a long tour): judged by the bound of the leg that replaces its two.
        const int ii = static_cast<int>(i);
        const double screen = lb_(at(ii - 1), at(ii + 1)) - real(ii - 1) - real(ii);
        if (screen < pick_screen) {
          pick_screen = screen;
          pick_at = i;
        }
      }
    }
    if (!evaluate_each && pick_at > 0) pick = evaluate(p_, without(pick_at));
    if (!pick.feasible()) return best;
    best = std::move(pick);
  }
}

void Refiner::set_tour(const Tour& t) {
  seq_ = {0};
  seq_.insert(seq_.end(), t.nodes.begin(), t.nodes.end());
  pos_.assign(p_.arcs->size(), -1);
  for (std::size_t i = 0; i < seq_.size(); ++i)
    pos_[static_cast<std::size_t>(seq_[i])] = static_cast<int>(i);
  real_.assign(seq_.size(), kBig);
  for (std::size_t i = 0; i < t.legs.size() && i < seq_.size(); ++i)
    real_[i] = t.legs[i].exists() ? t.legs[i].cost : kBig;
  cnt_.assign(p_.visibility.num_pois(), 0);
  for (int v : t.nodes)
    for (PoiId q : row(v)) ++cnt_[q.index()];
}

void Refiner::mark_changed(const std::vector<int>& before, const std::vector<int>& after,
                           std::vector<char>& looked) {
  const std::size_t n = looked.size();
  std::vector<int> pred(n, -1), succ(n, -1);
  auto links = [](const std::vector<int>& t, std::size_t i) {
    const int p = i == 0 ? 0 : t[i - 1], s = i + 1 == t.size() ? 0 : t[i + 1];
    return std::pair<int, int>(p, s);
  };
  for (std::size_t i = 0; i < before.size(); ++i) {
    const auto [p, s] = links(before, i);
    pred[static_cast<std::size_t>(before[i])] = p;
    succ[static_cast<std::size_t>(before[i])] = s;
  }
  std::vector<char> in_after(n, 0);
  for (std::size_t i = 0; i < after.size(); ++i) {
    const int v = after[i];
    in_after[static_cast<std::size_t>(v)] = 1;
    const auto [p, s] = links(after, i);
    if (pred[static_cast<std::size_t>(v)] != p || succ[static_cast<std::size_t>(v)] != s) {
      looked[static_cast<std::size_t>(v)] = 0;
      looked[static_cast<std::size_t>(p)] = 0;
      looked[static_cast<std::size_t>(s)] = 0;
    }
  }
  for (int v : before)
    if (!in_after[static_cast<std::size_t>(v)]) {
      looked[static_cast<std::size_t>(pred[static_cast<std::size_t>(v)])] = 0;
      looked[static_cast<std::size_t>(succ[static_cast<std::size_t>(v)])] = 0;
    }
  looked[0] = 0;
}

std::vector<int> Refiner::near(int v) const {
  std::vector<int> out;
  const int* list = e_.out_list(v);
  for (std::size_t t = 0; t < e_.list_length() && out.size() < K_; ++t) {
    const int c = list[t];
    if (c < 0) break;
    if (pos_[static_cast<std::size_t>(c)] >= 0) out.push_back(c);
  }
  return out;
}

std::vector<Candidate> Refiner::candidates(int i) {
  std::vector<Candidate> out;
  const int k1 = static_cast<int>(seq_.size());
  const int a = seq_[static_cast<std::size_t>(i)];
  auto tour_of = [&](std::vector<int> s) {
    s.erase(s.begin());
    return s;
  };
  auto add = [&](double screen, std::vector<int> s) {
    const double eps = 1e-9 * std::max(1.0, std::abs(screen));
    if (screen < -eps) out.push_back({screen, tour_of(std::move(s))});
  };
  // Or-opt: a run of 1 to 3 with `a` at one end, moved next to a candidate of its ends.
  if (moves_ != Moves::kTwoOpt)
    for (int L = 1; L <= 3; ++L)
      for (int which = 0; which < (L == 1 ? 1 : 2); ++which) {
        const int s = which == 0 ? i : i - L + 1, e = s + L - 1;
        if (s < 1 || e > k1 - 1) continue;
        const int pv = at(s - 1), x = at(e + 1), s1 = at(s), sl = at(e);
        const double removed = real(s - 1) + real(e);
        for (int end = 0; end < (L == 1 ? 1 : 2); ++end)
          for (int c : near(end == 0 ? s1 : sl)) {
            const int pc = pos_[static_cast<std::size_t>(c)];
            if (pc >= s && pc <= e) continue;
            for (int q : {pc, pc == 0 ? k1 - 1 : pc - 1}) {
              if (q >= s - 1 && q <= e) continue;
              const int ua = at(q), ub = at(q + 1);
              for (int rev = 0; rev < 2; ++rev) {
                const double added =
                    lb_(pv, x) + (rev ? lb_(ua, sl) + lb_(s1, ub) : lb_(ua, s1) + lb_(sl, ub));
                const double screen = added - removed - real(q);
                std::vector<int> seg(seq_.begin() + s, seq_.begin() + e + 1);
                if (rev) std::reverse(seg.begin(), seg.end());
                std::vector<int> ns;
                ns.reserve(seq_.size());
                for (int t = 0; t < k1; ++t) {
                  if (t >= s && t <= e) continue;
                  ns.push_back(seq_[static_cast<std::size_t>(t)]);
                  if (t == q) ns.insert(ns.end(), seg.begin(), seg.end());
                }
                add(screen, std::move(ns));
              }
            }
          }
      }
  // 2-opt: a new leg between `a` and a candidate (the stretch between them reversed; its
  // own legs are taken as costing what they cost now, the screen being a guess there).
  if (moves_ != Moves::kOrOpt)
    for (int c : near(a)) {
      int px = i, py = pos_[static_cast<std::size_t>(c)];
      if (px > py) std::swap(px, py);
      for (int shift = 0; shift < 2; ++shift) {
        const int u = px - shift, w = py - shift;
        if (u < 0 || w < u + 2 || w > k1 - 1) continue;
        const double screen = lb_(at(u), at(w)) + lb_(at(u + 1), at(w + 1)) - real(u) - real(w);
        std::vector<int> ns = seq_;
        std::reverse(ns.begin() + u + 1, ns.begin() + w + 1);
        add(screen, std::move(ns));
      }
    }
  if (subset_ && moves_ == Moves::kAll) {
    const int pv = at(i - 1), x = at(i + 1);
    bool removable = true;
    std::vector<PoiId> crit;
    for (PoiId q : row(a))
      if (e_.needed(q) && cnt_[q.index()] < 2) {
        removable = false;
        crit.push_back(q);
      }
    const double removed = real(i - 1) + real(i);
    if (removable) {
      std::vector<int> ns = seq_;
      ns.erase(ns.begin() + i);
      add(lb_(pv, x) - removed, std::move(ns));
    } else {
      // Swap: a node that observes what only `a` observes, in a's place or next to one of
      // its candidates.
      PoiId rare = crit.front();
      for (PoiId q : crit)
        if (p_.visibility.column(q).size() < p_.visibility.column(rare).size()) rare = q;
      for (ViewpointId vid : p_.visibility.column(rare)) {
        const int w = static_cast<int>(vid.index()) + 1;
        if (w == a || !e_.eligible(w) || pos_[static_cast<std::size_t>(w)] >= 0) continue;
        bool ok = true;
        for (PoiId q : crit) ok = ok && p_.visibility.sees(vid, q);
        if (!ok) continue;
        std::vector<int> ns = seq_;
        ns[static_cast<std::size_t>(i)] = w;
        add(lb_(pv, w) + lb_(w, x) - removed, ns);
        for (int c : near(w)) {
          const int pc = pos_[static_cast<std::size_t>(c)];
          if (pc == i) continue;
          for (int q : {pc, pc == 0 ? k1 - 1 : pc - 1}) {
            if (q == i || q == i - 1) continue;
            const int ua = at(q), ub = at(q + 1);
            const double screen = lb_(pv, x) + lb_(ua, w) + lb_(w, ub) - removed - real(q);
            std::vector<int> ms;
            for (int t = 0; t < k1; ++t) {
              if (t != i) ms.push_back(seq_[static_cast<std::size_t>(t)]);
              if (t == q) ms.push_back(w);
            }
            add(screen, std::move(ms));
          }
        }
      }
    }
  }
  return out;
}

}  // namespace scantour::tour::detail
