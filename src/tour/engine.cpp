// The engine's state (engine.hpp): candidate lists, the tour and its coverage counts, insertion,
// the don't-look-bit queue, descent and ruin and recreate. The moves are in engine_moves.cpp.

#include "engine.hpp"

#include <numeric>

namespace scantour::tour::detail {

Engine::Engine(const WorkingCost& d, const VisibilityMatrix& vis, std::vector<char> eligible,
               std::vector<char> need, bool symmetric, const EngineOptions& options)
    : d_(d),
      vis_(&vis),
      eligible_(std::move(eligible)),
      need_(std::move(need)),
      sym_(symmetric),
      opt_(options),
      rng_(options.seed),
      n_(static_cast<int>(d.size())) {
  pos_.assign(static_cast<std::size_t>(n_), -1);
  queued_.assign(static_cast<std::size_t>(n_), 0);
  cnt_.assign(vis.num_pois(), 0);
  seq_ = {0};
  pos_[0] = 0;
  turns_ = opt_.turn_weight > 0.0 && opt_.positions.size() == static_cast<std::size_t>(n_);
  build_lists();
}

double Engine::turn(int prev, int v, int next) const {
  if (!turns_ || next < 0) return 0.0;
  const auto& xy = opt_.positions;
  const Vec2d here = xy[static_cast<std::size_t>(v)];
  const Vec2d out = xy[static_cast<std::size_t>(next)] - here;
  const double lo = out.norm();
  if (lo < 1e-9) return 0.0;
  Vec2d in;
  if (v == 0) {
    in = Vec2d(std::cos(opt_.start_yaw), std::sin(opt_.start_yaw));
  } else {
    if (prev < 0) return 0.0;
    in = here - xy[static_cast<std::size_t>(prev)];
    if (in.norm() < 1e-9) return 0.0;
  }
  const double c = in.dot(out) / (in.norm() * lo);
  return c < 0.0 ? -c * opt_.turn_weight : 0.0;
}

int Engine::rewire_entry(Rewire& r, int v) const {
  for (int k = 0; k < r.n; ++k)
    if (r.node[k] == v) return k;
  const int k = r.n++;
  r.node[k] = v;
  r.gone[k] = false;
  const int i = pos_[static_cast<std::size_t>(v)];
  r.prev[k] = i >= 0 ? seq_[static_cast<std::size_t>(pred_pos(i))] : -1;
  r.next[k] = i >= 0 ? node_at(i + 1) : -1;
  return k;
}

void Engine::set_new(Rewire& r, int v, int u, int w) const {
  const int k = rewire_entry(r, v);
  r.prev[k] = u;
  r.next[k] = w;
}

double Engine::turn_change(const Rewire& r) const {
  if (!turns_) return 0.0;
  double delta = 0.0;
  for (int k = 0; k < r.n; ++k) {
    const int v = r.node[k];
    const int i = pos_[static_cast<std::size_t>(v)];
    const double before = i >= 0 ? turn_here(i) : 0.0;
    const double after = r.gone[k] ? 0.0 : turn(r.prev[k], v, r.next[k]);
    delta += after - before;
  }
  return delta;
}

void Engine::build_lists() {
  // Nodes the lists may hold: the start and the eligible candidates.
  std::vector<int> pool = {0};
  for (int v = 1; v < n_; ++v)
    if (eligible_[static_cast<std::size_t>(v)]) pool.push_back(v);
  // Where a POI has several seers, only some of them end up in the tour: longer lists, so
  // that K of them are usually in the tour.
  bool one_seer = true;
  for (std::size_t q = 0; q < vis_->num_pois() && one_seer; ++q)
    one_seer = vis_->column(PoiId(q)).size() <= 1;
  const std::size_t K = static_cast<std::size_t>(std::max(2, opt_.neighbours));
  L_ = std::min(pool.size() - 1, K * (one_seer ? 1 : 3));
  L_ = std::max<std::size_t>(L_, 1);
  nb_out_.assign(static_cast<std::size_t>(n_) * L_, -1);
  nb_in_.assign(static_cast<std::size_t>(n_) * L_, -1);
  std::vector<std::pair<double, int>> cand;
  const std::vector<int>* near = opt_.near;
  const std::size_t W = opt_.near_width;
  for (int v : pool) {
    for (int dir = 0; dir < (sym_ ? 1 : 2); ++dir) {
      cand.clear();
      if (near) {
        // Sparse mode: from the given nearest only (O(n W log W) for all lists).
        for (std::size_t t = 0; t < W; ++t) {
          const int u = (*near)[static_cast<std::size_t>(v) * W + t];
          if (u < 0) break;
          if (u != v && (u == 0 || eligible_[static_cast<std::size_t>(u)]))
            cand.emplace_back(dir == 0 ? d(v, u) : d(u, v), u);
        }
      } else {
        for (int u : pool)
          if (u != v) cand.emplace_back(dir == 0 ? d(v, u) : d(u, v), u);
      }
      const std::size_t take = std::min(L_, cand.size());
      std::partial_sort(cand.begin(), cand.begin() + static_cast<std::ptrdiff_t>(take), cand.end());
      int* out = &(dir == 0 ? nb_out_ : nb_in_)[static_cast<std::size_t>(v) * L_];
      for (std::size_t t = 0; t < take; ++t) out[t] = cand[t].second;
    }
  }
  if (sym_) nb_in_ = nb_out_;
}

void Engine::restrict_moves(bool two_opt, bool or_opt, bool subset) {
  use_two_opt_ = two_opt;
  use_or_opt_ = or_opt;
  use_subset_ = subset;
}

double Engine::recompute_cost() {
  double c = 0.0;
  for (int i = 0; i < k1(); ++i)
    c += d(seq_[static_cast<std::size_t>(i)], node_at(i + 1)) + turn_here(i);
  cost_ = c;
  return c;
}

bool Engine::covers_all() const {
  for (std::size_t q = 0; q < cnt_.size(); ++q)
    if (need_[q] && cnt_[q] == 0) return false;
  return true;
}

void Engine::restore(const std::vector<int>& seq) {
  for (int v : seq_) pos_[static_cast<std::size_t>(v)] = -1;
  seq_ = seq;
  for (std::size_t i = 0; i < seq_.size(); ++i)
    pos_[static_cast<std::size_t>(seq_[i])] = static_cast<int>(i);
  std::fill(cnt_.begin(), cnt_.end(), 0);
  for (std::size_t i = 1; i < seq_.size(); ++i)
    for (PoiId q : row(seq_[i])) ++cnt_[q.index()];
  prefix_ok_ = false;
  recompute_cost();
}

std::vector<PoiId> Engine::exclude(int v) {
  std::vector<PoiId> lost;
  if (v <= 0 || v >= n_) return lost;
  if (pos_[static_cast<std::size_t>(v)] > 0) {
    const int i = pos_[static_cast<std::size_t>(v)];
    remove_at(i);
  }
  eligible_[static_cast<std::size_t>(v)] = 0;
  for (PoiId q : row(v)) {
    if (!need_[q.index()]) continue;
    bool other = false;
    for (ViewpointId u : vis_->column(q)) other = other || eligible_[u.index() + 1];
    if (!other) {
      need_[q.index()] = 0;
      lost.push_back(q);
    }
  }
  // Lists keep v; the moves skip it since it is never in the tour again.
  std::vector<PoiId> missing;
  for (PoiId q : row(v))
    if (need_[q.index()] && cnt_[q.index()] == 0) missing.push_back(q);
  recreate(std::move(missing), true);
  recompute_cost();
  return lost;
}

void Engine::set_tour(const std::vector<int>& nodes, bool repair) {
  std::vector<int> seq = {0};
  std::vector<char> seen(static_cast<std::size_t>(n_), 0);
  for (int v : nodes)
    if (v > 0 && v < n_ && eligible_[static_cast<std::size_t>(v)] &&
        !seen[static_cast<std::size_t>(v)]) {
      seen[static_cast<std::size_t>(v)] = 1;
      seq.push_back(v);
    }
  restore(seq);
  if (!repair) return;
  std::vector<PoiId> missing;
  for (std::size_t q = 0; q < cnt_.size(); ++q)
    if (need_[q] && cnt_[q] == 0) missing.push_back(PoiId(q));
  // Fewest seers first: the POIs with no choice fix the skeleton of the tour.
  std::stable_sort(missing.begin(), missing.end(), [&](PoiId a, PoiId b) {
    return vis_->column(a).size() < vis_->column(b).size();
  });
  recreate(std::move(missing), true);
  recompute_cost();
}

void Engine::rebuild_prefix() {
  const std::size_t k = seq_.size();
  F_.assign(k + 1, 0.0);
  B_.assign(k + 1, 0.0);
  for (std::size_t s = 0; s < k; ++s) {
    const int a = seq_[s], b = node_at(static_cast<int>(s) + 1);
    F_[s + 1] = F_[s] + d(a, b);
    B_[s + 1] = B_[s] + d(b, a);
  }
  prefix_ok_ = true;
}

void Engine::push(int v) {
  if (v < 0 || pos_[static_cast<std::size_t>(v)] < 0 || queued_[static_cast<std::size_t>(v)])
    return;
  queued_[static_cast<std::size_t>(v)] = 1;
  queue_.push_back(v);
}

void Engine::push_around(int v) {
  const int i = pos_[static_cast<std::size_t>(v)];
  if (i < 0) return;
  push(v);
  push(seq_[static_cast<std::size_t>(pred_pos(i))]);
  push(node_at(i + 1));
}

void Engine::push_sharing(int v) {
  if (v <= 0) return;
  for (PoiId q : row(v))
    for (ViewpointId u : vis_->column(q)) push(static_cast<int>(u.index()) + 1);
}

bool Engine::removable(int v) const {
  for (PoiId q : row(v))
    if (need_[q.index()] && cnt_[q.index()] < 2) return false;
  return true;
}

void Engine::insert_after(int q, int w) {
  seq_.insert(seq_.begin() + q + 1, w);
  for (std::size_t i = static_cast<std::size_t>(q) + 1; i < seq_.size(); ++i)
    pos_[static_cast<std::size_t>(seq_[i])] = static_cast<int>(i);
  for (PoiId r : row(w)) ++cnt_[r.index()];
  prefix_ok_ = false;
}

void Engine::remove_at(int i) {
  const int v = seq_[static_cast<std::size_t>(i)];
  seq_.erase(seq_.begin() + i);
  pos_[static_cast<std::size_t>(v)] = -1;
  for (std::size_t t = static_cast<std::size_t>(i); t < seq_.size(); ++t)
    pos_[static_cast<std::size_t>(seq_[t])] = static_cast<int>(t);
  for (PoiId r : row(v)) --cnt_[r.index()];
  prefix_ok_ = false;
}

double Engine::best_insertion(int w, int& q, int skip) {
  double best = kBig * 4;
  q = -1;
  auto consider = [&](int i) {
    const int a = seq_[static_cast<std::size_t>(i)], b = node_at(i + 1);
    if (a == skip || b == skip) return;
    double c = d(a, w) + d(w, b) - d(a, b);
    if (turns_) {
      Rewire r;
      set_next(r, a, w);
      set_new(r, w, a, b);
      set_prev(r, b, w);
      c += turn_change(r);
    }
    if (c < best) {
      best = c;
      q = i;
    }
  };
  const std::size_t K = static_cast<std::size_t>(std::max(2, opt_.neighbours));
  std::size_t found = 0;
  if (k1() > static_cast<int>(2 * K)) {
    for (int dir = 0; dir < (sym_ ? 1 : 2); ++dir) {
      const int* list = dir == 0 ? out_list(w) : in_list(w);
      std::size_t here = 0;
      for (std::size_t t = 0; t < L_ && here < K; ++t) {
        const int y = list[t];
        if (y < 0) break;
        const int py = pos_[static_cast<std::size_t>(y)];
        if (py < 0 || y == skip) continue;
        ++here;
        consider(py);
        consider(pred_pos(py));
      }
      found += here;
    }
  }
  if (found == 0)
    for (int i = 0; i < k1(); ++i) consider(i);
  return best;
}

void Engine::recreate(std::vector<PoiId> uncovered, bool by_gain) {
  for (PoiId q : uncovered) {
    if (!need_[q.index()] || cnt_[q.index()] > 0) continue;
    double best_score = INFINITY, best_cost = 0.0;
    int best_w = -1, best_q = -1;
    for (ViewpointId vid : vis_->column(q)) {
      const int w = static_cast<int>(vid.index()) + 1;
      if (!eligible_[static_cast<std::size_t>(w)] || pos_[static_cast<std::size_t>(w)] >= 0)
        continue;
      int qq = -1;
      const double ins = best_insertion(w, qq);
      double score = ins;
      if (by_gain) {
        int gain = 0;
        for (PoiId r : row(w)) gain += need_[r.index()] && cnt_[r.index()] == 0;
        score = std::max(ins, 0.0) / std::max(gain, 1);
      }
      if (score < best_score) {
        best_score = score;
        best_cost = ins;
        best_w = w;
        best_q = qq;
      }
    }
    if (best_w < 0) continue;
    insert_after(best_q, best_w);
    cost_ += best_cost;
    push_around(best_w);
  }
}

bool Engine::run_queue(const StopCondition& stop) {
  while (!queue_.empty()) {
    if (stop.should_stop(++steps_)) return false;
    const int a = queue_.front();
    queue_.pop_front();
    queued_[static_cast<std::size_t>(a)] = 0;
    if (pos_[static_cast<std::size_t>(a)] < 0) continue;
    if (improve_node(a)) {
      push(a);
      if (checking_) {
        const double tracked = cost_;
        max_drift_ = std::max(max_drift_, std::abs(tracked - recompute_cost()));
        cost_ = tracked;
      }
    }
  }
  return true;
}

bool Engine::descend_all(const StopCondition& stop) {
  for (int v : seq_) push(v);
  const bool done = run_queue(stop);
  if (!done) {
    for (int v : queue_) queued_[static_cast<std::size_t>(v)] = 0;
    queue_.clear();
  }
  recompute_cost();
  return done;
}

bool Engine::ruin_and_recreate(const StopCondition& stop) {
  const int k = static_cast<int>(stops());
  std::vector<PoiId> freed;
  if (k > 0) {
    // A third of the stops, at least three (small tours need to change a good part at once).
    const int rmax = std::max(1, std::min(opt_.max_removed, std::max(std::min(k, 3), k / 3)));
    const int r = 1 + static_cast<int>(rng_.below(static_cast<std::uint64_t>(rmax)));
    std::vector<int> victims;
    std::vector<char> taken(static_cast<std::size_t>(n_), 0);
    auto take = [&](int v) {
      if (v <= 0 || pos_[static_cast<std::size_t>(v)] < 0 || taken[static_cast<std::size_t>(v)] ||
          static_cast<int>(victims.size()) >= r)
        return;
      taken[static_cast<std::size_t>(v)] = 1;
      victims.push_back(v);
    };
    const double kind = rng_.uniform();
    const int seed = seq_[1 + rng_.below(static_cast<std::uint64_t>(k))];
    if (kind < 0.7) {
      // Near a seed: breadth first over the candidate lists; with strings (runs of the tour
      // around each node reached) two times in three, else single nodes.
      const bool strings = kind < 0.45;
      std::vector<int> frontier = {seed};
      std::vector<char> seen(static_cast<std::size_t>(n_), 0);
      seen[static_cast<std::size_t>(seed)] = 1;
      for (std::size_t f = 0; f < frontier.size() && static_cast<int>(victims.size()) < r; ++f) {
        const int c = frontier[f];
        if (pos_[static_cast<std::size_t>(c)] > 0) {
          if (strings) {
            const int len = 1 + static_cast<int>(rng_.below(static_cast<std::uint64_t>(
                                    std::min(10, r - static_cast<int>(victims.size())))));
            const int off = static_cast<int>(rng_.below(static_cast<std::uint64_t>(len)));
            const int first = std::max(1, pos_[static_cast<std::size_t>(c)] - off);
            for (int t = first; t < std::min(k1(), first + len); ++t)
              take(seq_[static_cast<std::size_t>(t)]);
          } else {
            take(c);
          }
        }
        const int* list = out_list(c);
        for (std::size_t t = 0; t < L_; ++t) {
          const int u = list[t];
          if (u < 0) break;
          if (!seen[static_cast<std::size_t>(u)]) {
            seen[static_cast<std::size_t>(u)] = 1;
            frontier.push_back(u);
          }
        }
      }
    } else if (kind < 0.9) {
      const int first = pos_[static_cast<std::size_t>(seed)];
      for (int t = first; t < std::min(k1(), first + r); ++t)
        take(seq_[static_cast<std::size_t>(t)]);
    } else {
      for (int t = 0; t < 4 * r && static_cast<int>(victims.size()) < r; ++t)
        take(seq_[1 + rng_.below(static_cast<std::uint64_t>(k))]);
    }
    for (int v : victims) {
      const int i = pos_[static_cast<std::size_t>(v)];
      const int p = seq_[static_cast<std::size_t>(i) - 1], x = node_at(i + 1);
      cost_ += d(p, x) - d(p, v) - d(v, x);
      if (turns_) {
        Rewire rw;
        set_next(rw, p, x);
        set_prev(rw, x, p);
        set_gone(rw, v);
        cost_ += turn_change(rw);
      }
      remove_at(i);
      for (PoiId q : row(v))
        if (need_[q.index()] && cnt_[q.index()] == 0) freed.push_back(q);
      push(p);
      push(x);
    }
  } else {
    for (std::size_t q = 0; q < cnt_.size(); ++q)
      if (need_[q] && cnt_[q] == 0) freed.push_back(PoiId(q));
  }
  // Recreate in random order, or the POIs with the fewest seers first.
  for (std::size_t i = freed.size(); i > 1; --i) std::swap(freed[i - 1], freed[rng_.below(i)]);
  if (rng_.uniform() < 0.3)
    std::stable_sort(freed.begin(), freed.end(), [&](PoiId a, PoiId b) {
      return vis_->column(a).size() < vis_->column(b).size();
    });
  recreate(std::move(freed), rng_.uniform() < 0.5);
  const bool done = run_queue(stop);
  if (!done) {
    for (int v : queue_) queued_[static_cast<std::size_t>(v)] = 0;
    queue_.clear();
  }
  recompute_cost();
  return done;
}

}  // namespace scantour::tour::detail
