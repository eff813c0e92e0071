#pragma once
// Internal: the combinatorial core of the tour search (tour/search.hpp). A tour over a
// heading-independent working cost d(a, b), with coverage counts, K-nearest candidate lists, moves
// judged by cost deltas, a don't-look-bit queue and ruin and recreate. Not a public header.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <initializer_list>
#include <span>
#include <vector>

#include "scantour/core/geometry.hpp"
#include "scantour/core/random.hpp"
#include "scantour/core/stop_condition.hpp"
#include "scantour/core/visibility_matrix.hpp"

namespace scantour::tour::detail {

/// Costs at or above this are "no arc": kept finite so that deltas stay defined.
inline constexpr double kBig = 1e12;

/// A lower bound narrowed to float, rounded down (toward -infinity), never to nearest: the float
/// is at most `x`, so a bound kept as float stays a bound (rounding to nearest could raise it by
/// up to 6e-8 relative). Infinity and kBig or more: infinity.
inline float narrow_down(double x) {
  if (!(x < kBig)) return INFINITY;
  float f = static_cast<float>(x);
  if (static_cast<double>(f) > x) f = std::nextafter(f, -INFINITY);
  return f;
}

/// The working cost: a dense row-major array (doubles or floats), or a callback (the sparse
/// mode's, tour/sparse_cost.hpp: n nodes without an n x n table).
class WorkingCost {
 public:
  WorkingCost() = default;
  static WorkingCost dense(const double* c, std::size_t n) {
    WorkingCost w;
    w.d_ = c;
    w.n_ = n;
    return w;
  }
  static WorkingCost dense(const float* c, std::size_t n) {
    WorkingCost w;
    w.f_ = c;
    w.n_ = n;
    return w;
  }
  /// fn(context, a, b) for every pair (the context must outlive the copies).
  using Callback = double (*)(const void* context, int a, int b);
  static WorkingCost callback(Callback fn, const void* context, std::size_t n) {
    WorkingCost w;
    w.fn_ = fn;
    w.ctx_ = context;
    w.n_ = n;
    return w;
  }
  double operator()(int a, int b) const {
    const std::size_t k = static_cast<std::size_t>(a) * n_ + static_cast<std::size_t>(b);
    const double c = d_ ? d_[k] : f_ ? static_cast<double>(f_[k]) : fn_(ctx_, a, b);
    return c < kBig ? c : kBig;
  }
  bool is_dense() const { return d_ || f_; }
  std::size_t size() const { return n_; }

 private:
  const double* d_ = nullptr;
  const float* f_ = nullptr;
  Callback fn_ = nullptr;
  const void* ctx_ = nullptr;
  std::size_t n_ = 0;
};

struct EngineOptions {
  std::uint64_t seed = 1;
  int neighbours = 10;
  int max_removed = 30;
  bool insert_moves = false;
  /// Turns (heading-dependent arcs): a stop at which the tour turns back costs up to
  /// `turn_weight` on top of the working cost, w * max(0, -cos(theta)) for the angle theta
  /// between the straight lines in and out (0 up to a right angle, w for a U-turn); at the
  /// start, between `start_yaw` and the line out. 0 turns it off. Needs `positions`.
  double turn_weight = 0.0;
  double start_yaw = 0.0;
  std::vector<Vec2d> positions;
  /// Sparse mode: the nodes each node's candidate lists are chosen from (row v of a
  /// n x near_width row-major array, -1 padded; e.g. its nearest by position), instead of a scan
  /// over every node (O(n^2)). Not owned; must outlive the engine's construction.
  const std::vector<int>* near = nullptr;
  std::size_t near_width = 0;
};

/// The search state and its moves. Node 0 (the start) is always at position 0 of `seq`; the tour
/// is seq[0] -> seq[1] -> ... -> seq[k-1] -> seq[0].
class Engine {
 public:
  /// `eligible[v]`: node v may be in the tour (v >= 1). `need[q]`: POI q must be observed.
  Engine(const WorkingCost& d, const VisibilityMatrix& vis, std::vector<char> eligible,
         std::vector<char> need, bool symmetric, const EngineOptions& options);

  /// Replaces the tour by `nodes` (start not listed; ineligible nodes dropped), then inserts
  /// cheapest nodes until every needed POI is covered.
  void set_tour(const std::vector<int>& nodes, bool repair = true);
  /// Takes node v out of the tour for good (its arcs cannot be driven); POIs only it could
  /// observe are no longer needed. Returns them.
  std::vector<PoiId> exclude(int v);
  /// Descent from every node (don't-look bits all off), until no move improves or `stop`.
  /// Returns false if the stop condition ended it.
  bool descend_all(const StopCondition& stop);
  /// One ruin-and-recreate round with descent; returns false if `stop` ended it mid-descent.
  bool ruin_and_recreate(const StopCondition& stop);

  /// Only the move kinds given (the classic 2-opt and Or-opt drivers).
  void restrict_moves(bool two_opt, bool or_opt, bool subset);

  double cost() const { return cost_; }
  double recompute_cost();
  std::vector<int> nodes() const { return {seq_.begin() + 1, seq_.end()}; }
  const std::vector<int>& sequence() const { return seq_; }
  bool covers_all() const;
  std::size_t stops() const { return seq_.size() - 1; }
  std::size_t moves_applied() const { return moves_; }
  std::size_t steps() const { return steps_; }
  /// The candidate lists (list_length() entries each, -1 past the end; `in` = nearest into v).
  const int* out_list(int v) const { return &nb_out_[static_cast<std::size_t>(v) * L_]; }
  const int* in_list(int v) const { return &nb_in_[static_cast<std::size_t>(v) * L_]; }
  std::size_t list_length() const { return L_; }
  bool eligible(int v) const { return eligible_[static_cast<std::size_t>(v)] != 0; }
  bool needed(PoiId q) const { return need_[q.index()] != 0; }
  Rng& rng() { return rng_; }

  /// Check mode (tests): after every move the tracked cost is compared with the sum over the
  /// tour; max_drift() is the largest difference seen.
  void set_checking(bool on) { checking_ = on; }
  double max_drift() const { return max_drift_; }

  /// Saves / restores the tour (and its coverage counts).
  void snapshot(std::vector<int>& out) const { out = seq_; }
  void restore(const std::vector<int>& seq);

 private:
  double d(int a, int b) const { return d_(a, b); }
  /// The turn cost at v between its neighbours (0 when turns are off).
  double turn(int prev, int v, int next) const;
  double turn_here(int i) const {
    return turns_ ? turn(seq_[static_cast<std::size_t>(pred_pos(i))],
                         seq_[static_cast<std::size_t>(i)], node_at(i + 1))
                  : 0.0;
  }
  /// A move's new neighbours for the few nodes whose links change (and nodes that leave or
  /// join the tour), to price the change of their turns.
  struct Rewire {
    int node[10], prev[10], next[10];
    bool gone[10];
    int n = 0;
  };
  int rewire_entry(Rewire& r, int v) const;
  void set_next(Rewire& r, int v, int nx) const { r.next[rewire_entry(r, v)] = nx; }
  void set_prev(Rewire& r, int v, int pv) const { r.prev[rewire_entry(r, v)] = pv; }
  void set_gone(Rewire& r, int v) const { r.gone[rewire_entry(r, v)] = true; }
  /// A node joining the tour between u and w.
  void set_new(Rewire& r, int v, int u, int w) const;
  double turn_change(const Rewire& r) const;
  int k1() const { return static_cast<int>(seq_.size()); }
  int node_at(int i) const { return i >= k1() ? seq_[0] : seq_[static_cast<std::size_t>(i)]; }
  int succ_pos(int i) const { return i + 1 >= k1() ? 0 : i + 1; }
  int pred_pos(int i) const { return i == 0 ? k1() - 1 : i - 1; }
  std::span<const PoiId> row(int v) const {
    return vis_->row(ViewpointId(static_cast<std::size_t>(v - 1)));
  }
  void build_lists();
  void rebuild_prefix();
  double fwd(int i, int j) const {
    return F_[static_cast<std::size_t>(j)] - F_[static_cast<std::size_t>(i)];
  }
  double bwd(int i, int j) const {
    return B_[static_cast<std::size_t>(j)] - B_[static_cast<std::size_t>(i)];
  }

  void push(int v);
  void push_around(int v);
  void push_sharing(int v);
  bool improve_node(int a);
  bool try_two_opt(int a);
  bool try_or_opt(int a);
  bool try_drop(int a);
  bool try_swap(int a);
  bool try_insert_via(int a);
  double two_opt_delta(int i, int j);
  /// Reverses seq[i+1..j] (its cost change `delta`); returns applied().
  bool apply_two_opt(int i, int j, double delta);
  double or_opt_delta(int s, int e, int q, bool rev);
  /// Moves the run seq[s..e] after position q (reversed if `rev`); returns applied().
  bool apply_or_opt(int s, int e, int q, bool rev, double delta);
  /// The ending of every move once the tour is changed: books its cost change `delta`, queues
  /// again the nodes whose links changed (`touched`, in this order), then each node of
  /// `placed` (put at a new place) with its new neighbours (and, with `sharing`, every node
  /// that sees one of its POIs), and counts the move. Returns true: the move was made.
  bool applied(double delta, std::initializer_list<int> touched,
               std::initializer_list<int> placed = {}, bool sharing = false);
  /// Cheapest place for w (not in the tour): returns the added cost and sets `q` (insert after
  /// position q). Edges touching node `skip` are left out.
  double best_insertion(int w, int& q, int skip = -1);
  void insert_after(int q, int w);
  void remove_at(int i);
  bool removable(int v) const;
  void recreate(std::vector<PoiId> uncovered, bool by_gain);
  bool run_queue(const StopCondition& stop);

  WorkingCost d_;
  const VisibilityMatrix* vis_;
  std::vector<char> eligible_, need_;
  bool sym_;
  EngineOptions opt_;
  Rng rng_;
  int n_ = 0;
  std::size_t L_ =
      0;  ///< candidate list length (K, or more where lists skip nodes not in the tour)
  std::vector<int> nb_out_, nb_in_;
  std::vector<int> seq_, pos_;
  std::vector<int> cnt_;
  std::vector<double> F_, B_;
  bool prefix_ok_ = false;
  double cost_ = 0.0;
  std::deque<int> queue_;
  std::vector<char> queued_;
  bool use_two_opt_ = true, use_or_opt_ = true, use_subset_ = true;
  bool turns_ = false;
  bool checking_ = false;
  double max_drift_ = 0.0;
  std::size_t moves_ = 0, steps_ = 0;
};

}  // namespace scantour::tour::detail
