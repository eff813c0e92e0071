// The covering tour's LP relaxation bound (lp_bound.hpp; docs/algorithms.md, "The LP bound"):
// node variables y, edge variables x on a sparse support grown by pricing, degree, covering and
// separated cut rows, solved with COIN-OR CLP; the bound is Lagrangian (dual objective plus the
// negative reduced costs of every edge), so it holds whenever the loop stops.

#include "lp_bound.hpp"

#include <ClpSimplex.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <set>
#include <string>

#include "bound.hpp"
#include "lp_cuts.hpp"
#include "scantour/core/text.hpp"
#include "scantour/core/timing.hpp"

namespace scantour::tour::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Slack cuts are taken out once there are more than this many per LP node.
constexpr std::size_t kPurgeFactor = 4;

std::size_t at(int a, int b, int n) {
  return static_cast<std::size_t>(a) * static_cast<std::size_t>(n) + static_cast<std::size_t>(b);
}

/// The LP's graph: LP node 0 is the depot (node 0 and the other starts merged), then the
/// eligible nodes that see a needed POI. Nodes that see none need not be LP nodes: `w` bounds
/// chains of arcs, so a walk through them costs at least w between the LP nodes around them.
struct LpGraph {
  int n = 0;
  std::vector<int> node;                ///< LP node -> the problem's node
  std::vector<float> c;                 ///< n x n, min(w(a, b), w(b, a)) rounded down; inf: none
  std::vector<std::vector<int>> seers;  ///< each needed POI with an eligible seer: its LP nodes
  std::vector<std::vector<int>> pois;   ///< each LP node: the entries of `seers` it is in
  double cost(int a, int b) const { return c[at(a, b, n)]; }
};

float round_down(double v) {
  if (!(v < 1e30)) return INFINITY;
  float f = static_cast<float>(v);
  if (static_cast<double>(f) > v) f = std::nextafter(f, -INFINITY);
  return f;
}

bool build_graph(const VisibilityMatrix& vis, const std::vector<char>& eligible,
                 const std::vector<char>& need, const std::vector<int>& starts, std::size_t n,
                 const std::function<double(int, int)>& w, std::size_t max_nodes,
                 const StopCondition& stop, LpGraph& g, std::string& note) {
  std::vector<int> lp_of(n, -1);
  g.node = {0};
  for (std::size_t q = 0; q < vis.num_pois(); ++q) {
    if (!need[q]) continue;
    std::vector<int> s;
    for (ViewpointId v : vis.column(PoiId(q))) {
      const std::size_t u = v.index() + 1;
      if (u >= n || !eligible[u]) continue;
      if (lp_of[u] < 0) {
        lp_of[u] = static_cast<int>(g.node.size());
        g.node.push_back(static_cast<int>(u));
      }
      s.push_back(lp_of[u]);
    }
    if (!s.empty()) g.seers.push_back(std::move(s));
  }
  std::vector<int> depot = {0};
  for (int a : starts)
    if (a > 0 && static_cast<std::size_t>(a) < n) {
      if (lp_of[static_cast<std::size_t>(a)] >= 0) {
        note = "LP bound: start node " + std::to_string(a) + " also observes POIs";
        return false;
      }
      depot.push_back(a);
    }
  if (g.node.size() > max_nodes) {
    note = "LP bound: " + std::to_string(g.node.size()) + " nodes, above its limit of " +
           std::to_string(max_nodes);
    return false;
  }
  g.n = static_cast<int>(g.node.size());
  g.pois.assign(g.node.size(), {});
  for (std::size_t q = 0; q < g.seers.size(); ++q)
    for (int v : g.seers[q]) g.pois[static_cast<std::size_t>(v)].push_back(static_cast<int>(q));
  g.c.assign(g.node.size() * g.node.size(), INFINITY);
  for (int i = 0; i < g.n; ++i) {
    if (stop.expired()) {
      note = "LP bound: out of time while reading the costs";
      return false;
    }
    for (int j = i + 1; j < g.n; ++j) {
      const int b = g.node[static_cast<std::size_t>(j)];
      double c = kInf;
      if (i == 0) {
        for (int d : depot) c = std::min({c, w(d, b), w(b, d)});
      } else {
        const int a = g.node[static_cast<std::size_t>(i)];
        c = std::min(w(a, b), w(b, a));
      }
      g.c[at(i, j, g.n)] = g.c[at(j, i, g.n)] = round_down(c);
    }
  }
  return true;
}

/// A covering tour by greedy set cover and nearest neighbour (its edges in the first support
/// keep the LP feasible): the LP node sequence from the depot, empty when none was found.
std::vector<int> greedy_tour(const LpGraph& g) {
  std::vector<char> covered(g.seers.size(), 0), chosen(static_cast<std::size_t>(g.n), 0);
  std::vector<int> set;
  for (std::size_t left = g.seers.size(); left > 0;) {
    int best = -1;
    std::size_t gain = 0;
    for (int v = 1; v < g.n; ++v) {
      if (chosen[static_cast<std::size_t>(v)] || !std::isfinite(g.cost(0, v))) continue;
      std::size_t k = 0;
      for (int q : g.pois[static_cast<std::size_t>(v)]) k += !covered[static_cast<std::size_t>(q)];
      if (k > gain || (k == gain && k > 0 && g.cost(0, v) < g.cost(0, best))) {
        gain = k;
        best = v;
      }
    }
    if (best < 0) return {};
    chosen[static_cast<std::size_t>(best)] = 1;
    set.push_back(best);
    for (int q : g.pois[static_cast<std::size_t>(best)]) {
      left -= !covered[static_cast<std::size_t>(q)];
      covered[static_cast<std::size_t>(q)] = 1;
    }
  }
  std::vector<int> seq = {0};
  std::vector<char> done(static_cast<std::size_t>(g.n), 0);
  for (std::size_t k = 0; k < set.size(); ++k) {
    int next = -1;
    for (int v : set)
      if (!done[static_cast<std::size_t>(v)] && std::isfinite(g.cost(seq.back(), v)) &&
          (next < 0 || g.cost(seq.back(), v) < g.cost(seq.back(), next)))
        next = v;
    if (next < 0) return {};
    done[static_cast<std::size_t>(next)] = 1;
    seq.push_back(next);
  }
  if (!std::isfinite(g.cost(seq.back(), 0))) return {};
  return seq;
}

struct Negative {
  double d;
  int a, b;
};

/// The LP and its bookkeeping. Columns: y_1..y_{n-1}, then the support's edges; rows: the n
/// degree rows (row 0 the depot's, = 2), the covering rows, the cuts.
class Model {
 public:
  explicit Model(const LpGraph& g) : g_(g), in_support_(g.c.size(), 0), cuts_of_(g.node.size()) {
    lp_.setLogLevel(0);
    lp_.scaling(0);  // costs and coefficients are well scaled already; measured faster
  }
  void load(const std::vector<std::pair<int, int>>& support);
  void add_edges(const std::vector<std::pair<int, int>>& edges);
  /// Adds the cuts not added before; how many were new.
  std::size_t add_cuts(std::vector<LpCut> cuts);
  /// Takes out the cuts that are slack with no dual value (they may come back when violated).
  void purge();
  /// The Lagrangian bound of the current duals; the edges out of the support with negative
  /// reduced costs go to `negatives`.
  double bound(std::vector<Negative>& negatives) const;
  std::vector<LpEdgeValue> edge_values() const;
  std::vector<double> y_values() const;
  ClpSimplex& lp() { return lp_; }
  bool in_support(int a, int b) const { return in_support_[at(a, b, g_.n)] != 0; }
  std::size_t cuts() const { return cuts_.size(); }
  std::size_t edges() const { return edges_.size(); }

 private:
  const LpGraph& g_;
  ClpSimplex lp_;
  std::vector<std::pair<int, int>> edges_;
  std::vector<char> in_support_;
  std::vector<LpCut> cuts_;
  std::vector<std::vector<int>> cuts_of_;  ///< each node: the cuts whose set holds it, ascending
  std::set<std::vector<int>> keys_;
  int ny() const { return g_.n - 1; }
  int cut_row(std::size_t k) const {
    return g_.n + static_cast<int>(g_.seers.size()) + static_cast<int>(k);
  }
  /// The column of edge (a, b): its degree rows and the cuts it crosses.
  void edge_column(int a, int b, std::vector<int>& rows) const;
};

void Model::edge_column(int a, int b, std::vector<int>& rows) const {
  rows = {a, b};
  const auto& ca = cuts_of_[static_cast<std::size_t>(a)];
  const auto& cb = cuts_of_[static_cast<std::size_t>(b)];
  std::vector<int> diff;
  std::set_symmetric_difference(ca.begin(), ca.end(), cb.begin(), cb.end(),
                                std::back_inserter(diff));
  for (int k : diff) rows.push_back(cut_row(static_cast<std::size_t>(k)));
}

void Model::load(const std::vector<std::pair<int, int>>& support) {
  const int m = static_cast<int>(g_.seers.size());
  std::vector<double> row_lo(static_cast<std::size_t>(g_.n + m), 0.0),
      row_up(static_cast<std::size_t>(g_.n + m), 0.0);
  row_lo[0] = row_up[0] = 2.0;
  for (int q = 0; q < m; ++q) {
    row_lo[static_cast<std::size_t>(g_.n + q)] = 1.0;
    row_up[static_cast<std::size_t>(g_.n + q)] = COIN_DBL_MAX;
  }
  std::vector<CoinBigIndex> start = {0};
  std::vector<int> index;
  std::vector<double> value, lo, up, obj;
  for (int v = 1; v < g_.n; ++v) {
    index.push_back(v);
    value.push_back(-2.0);
    for (int q : g_.pois[static_cast<std::size_t>(v)]) {
      index.push_back(g_.n + q);
      value.push_back(1.0);
    }
    start.push_back(static_cast<CoinBigIndex>(index.size()));
    lo.push_back(0.0);
    up.push_back(1.0);
    obj.push_back(0.0);
  }
  lp_.loadProblem(ny(), g_.n + m, start.data(), index.data(), value.data(), lo.data(), up.data(),
                  obj.data(), row_lo.data(), row_up.data());
  add_edges(support);
}

void Model::add_edges(const std::vector<std::pair<int, int>>& edges) {
  std::vector<CoinBigIndex> start = {0};
  std::vector<int> index, rows;
  std::vector<double> value, lo, up, obj;
  for (auto [a, b] : edges) {
    if (a > b) std::swap(a, b);
    if (a == b || in_support(a, b) || !std::isfinite(g_.cost(a, b))) continue;
    in_support_[at(a, b, g_.n)] = in_support_[at(b, a, g_.n)] = 1;
    edges_.emplace_back(a, b);
    edge_column(a, b, rows);
    for (int r : rows) {
      index.push_back(r);
      value.push_back(1.0);
    }
    start.push_back(static_cast<CoinBigIndex>(index.size()));
    lo.push_back(0.0);
    up.push_back(a == 0 ? 2.0 : 1.0);  // the tour 0 -> v -> 0 uses its edge twice
    obj.push_back(g_.cost(a, b));
  }
  if (lo.empty()) return;
  lp_.addColumns(static_cast<int>(lo.size()), lo.data(), up.data(), obj.data(), start.data(),
                 index.data(), value.data());
}

std::size_t Model::add_cuts(std::vector<LpCut> cuts) {
  std::vector<CoinBigIndex> start = {0};
  std::vector<int> index;
  std::vector<double> value, lo, up;
  std::vector<char> in(static_cast<std::size_t>(g_.n), 0);
  for (LpCut& c : cuts) {
    std::vector<int> key = c.set;
    key.push_back(c.node);
    if (c.set.empty() || !keys_.insert(std::move(key)).second) continue;
    for (int v : c.set) in[static_cast<std::size_t>(v)] = 1;
    for (std::size_t e = 0; e < edges_.size(); ++e)
      if (in[static_cast<std::size_t>(edges_[e].first)] !=
          in[static_cast<std::size_t>(edges_[e].second)]) {
        index.push_back(ny() + static_cast<int>(e));
        value.push_back(1.0);
      }
    if (c.node > 0) {
      index.push_back(c.node - 1);
      value.push_back(-2.0);
    }
    for (int v : c.set) {
      in[static_cast<std::size_t>(v)] = 0;
      cuts_of_[static_cast<std::size_t>(v)].push_back(static_cast<int>(cuts_.size()));
    }
    start.push_back(static_cast<CoinBigIndex>(index.size()));
    lo.push_back(c.node > 0 ? 0.0 : 2.0);
    up.push_back(COIN_DBL_MAX);
    cuts_.push_back(std::move(c));
  }
  if (lo.empty()) return 0;
  lp_.addRows(static_cast<int>(lo.size()), lo.data(), up.data(), start.data(), index.data(),
              value.data());
  return lo.size();
}

void Model::purge() {
  const double* dual = lp_.dualRowSolution();
  const double* act = lp_.primalRowSolution();
  const double* lo = lp_.rowLower();
  std::vector<int> drop;
  std::vector<LpCut> keep;
  for (std::size_t k = 0; k < cuts_.size(); ++k) {
    const int r = cut_row(k);
    if (std::abs(dual[r]) < 1e-12 && act[r] > lo[r] + 1e-6) {
      drop.push_back(r);
      std::vector<int> key = cuts_[k].set;
      key.push_back(cuts_[k].node);
      keys_.erase(key);
    } else {
      keep.push_back(std::move(cuts_[k]));
    }
  }
  if (drop.empty()) {
    return;
  }
  lp_.deleteRows(static_cast<int>(drop.size()), drop.data());
  cuts_ = std::move(keep);
  for (auto& l : cuts_of_) l.clear();
  for (std::size_t k = 0; k < cuts_.size(); ++k)
    for (int v : cuts_[k].set) cuts_of_[static_cast<std::size_t>(v)].push_back(static_cast<int>(k));
}

double Model::bound(std::vector<Negative>& negatives) const {
  const double* dual = lp_.dualRowSolution();
  const int n = g_.n, m = static_cast<int>(g_.seers.size());
  auto pi = [&](int v) { return dual[v]; };
  auto rho = [&](int q) { return std::max(0.0, dual[n + q]); };
  auto mu = [&](std::size_t k) { return std::max(0.0, dual[cut_row(k)]); };
  // The dual objective: 2 pi_0 + sum rho + 2 sum over the covering cuts of mu.
  double value = 2.0 * pi(0);
  for (int q = 0; q < m; ++q) value += rho(q);
  std::vector<double> dy(static_cast<std::size_t>(n), 0.0), held(static_cast<std::size_t>(n), 0.0);
  for (int v = 1; v < n; ++v) {
    dy[static_cast<std::size_t>(v)] = 2.0 * pi(v);
    for (int q : g_.pois[static_cast<std::size_t>(v)]) dy[static_cast<std::size_t>(v)] -= rho(q);
  }
  for (std::size_t k = 0; k < cuts_.size(); ++k) {
    const double u = mu(k);
    if (cuts_[k].node > 0)
      dy[static_cast<std::size_t>(cuts_[k].node)] += 2.0 * u;
    else
      value += 2.0 * u;
    for (int v : cuts_[k].set) held[static_cast<std::size_t>(v)] += u;
  }
  // y in [0, 1]: each adds min(0, its reduced cost).
  for (int v = 1; v < n; ++v) value += std::min(0.0, dy[static_cast<std::size_t>(v)]);
  // Every edge, in the support or not, x in [0, u_e]: min(0, d_e) u_e, with d_e = c_e - pi_a -
  // pi_b - (the mu of the cuts it crosses) = c_e - pi_a - pi_b - held_a - held_b + 2 (the mu of
  // the cuts holding both). The first four terms bound d_e from below; the rest only if < 0.
  negatives.clear();
  for (int a = 0; a < n; ++a) {
    const double base_a = pi(a) + held[static_cast<std::size_t>(a)];
    const float* row = &g_.c[at(a, 0, n)];
    for (int b = a + 1; b < n; ++b) {
      const double c = row[b];
      const double lo = c - base_a - pi(b) - held[static_cast<std::size_t>(b)];
      if (!(lo < 0.0) || !std::isfinite(c)) continue;
      const auto& ca = cuts_of_[static_cast<std::size_t>(a)];
      const auto& cb = cuts_of_[static_cast<std::size_t>(b)];
      double both = 0.0;
      for (std::size_t i = 0, j = 0; i < ca.size() && j < cb.size();) {
        if (ca[i] < cb[j]) {
          ++i;
        } else if (cb[j] < ca[i]) {
          ++j;
        } else {
          both += mu(static_cast<std::size_t>(ca[i]));
          ++i;
          ++j;
        }
      }
      const double d = lo + 2.0 * both;
      if (d >= 0.0) continue;
      value += d * (a == 0 ? 2.0 : 1.0);
      if (!in_support(a, b)) negatives.push_back({d, a, b});
    }
  }
  return value;
}

std::vector<LpEdgeValue> Model::edge_values() const {
  const double* x = lp_.primalColumnSolution();
  std::vector<LpEdgeValue> out;
  for (std::size_t e = 0; e < edges_.size(); ++e) {
    const double v = x[static_cast<std::size_t>(ny()) + e];
    if (v > 1e-9) out.push_back({edges_[e].first, edges_[e].second, v});
  }
  return out;
}

std::vector<double> Model::y_values() const {
  const double* x = lp_.primalColumnSolution();
  std::vector<double> y(static_cast<std::size_t>(g_.n), 1.0);
  for (int v = 1; v < g_.n; ++v) y[static_cast<std::size_t>(v)] = x[v - 1];
  return y;
}

/// The first support: each node's `k` cheapest edges, every depot edge, the greedy tour's.
std::vector<std::pair<int, int>> first_support(const LpGraph& g, int k) {
  std::vector<std::pair<int, int>> out;
  std::vector<int> order;
  for (int a = 0; a < g.n; ++a) {
    order.clear();
    for (int b = 0; b < g.n; ++b)
      if (b != a && std::isfinite(g.cost(a, b))) order.push_back(b);
    const std::size_t take = std::min(order.size(), static_cast<std::size_t>(std::max(k, 1)));
    std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(take), order.end(),
                      [&](int x, int y) { return g.cost(a, x) < g.cost(a, y); });
    for (std::size_t i = 0; i < take; ++i) out.emplace_back(a, order[i]);
    if (a > 0) out.emplace_back(0, a);
  }
  const std::vector<int> seq = greedy_tour(g);
  for (std::size_t i = 0; i < seq.size(); ++i) out.emplace_back(seq[i], seq[(i + 1) % seq.size()]);
  return out;
}

/// Runs `solve` on the LP within what is left of `stop`; true when it ended optimal.
bool resolve(ClpSimplex& lp, const StopCondition& stop, bool dual) {
  const auto left = stop.remaining_seconds();
  lp.setMaximumSeconds(left ? std::max(0.01, *left) : -1.0);
  if (dual)
    lp.dual();
  else
    lp.primal();
  return lp.status() == 0;
}

}  // namespace

LowerBound lp_bound(const VisibilityMatrix& vis, const std::vector<char>& eligible,
                    const std::vector<char>& need, const std::vector<int>& starts, std::size_t n,
                    const std::function<double(int, int)>& w, double upper,
                    const StopCondition& outer, const LpBoundOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  const StopCondition stop = outer.sub(opt.seconds);
  LowerBound out;
  out.method = "none";
  LpGraph g;
  if (!build_graph(vis, eligible, need, starts, n, w, opt.max_nodes, stop, g, out.note)) {
    out.seconds = seconds_since(t0);
    return out;
  }
  if (g.seers.empty()) {  // nothing to observe: the depot alone
    out.method = "LP";
    return out;
  }
  Model model(g);
  model.load(first_support(g, opt.neighbours));
  bool ok = resolve(model.lp(), stop, false);
  double best = -kInf;
  const double tol = 1e-6;
  std::vector<Negative> negatives;
  for (int pricing = 0; !stop.cancelled(); ++out.iterations) {
    // CLP's answer when it ran to the end; a stopped run's duals bound as well.
    const double lp_value = model.lp().objectiveValue();
    if (ok || model.lp().status() == 3) best = std::max(best, model.bound(negatives));
    if (!ok || best >= upper - 1e-9 * std::max(1.0, std::abs(upper)) || stop.expired()) break;
    if (opt.max_rounds >= 0 && out.iterations >= opt.max_rounds) break;
    const bool may_price =
        !negatives.empty() && (opt.pricing_rounds < 0 || pricing < opt.pricing_rounds);
    // Each round both: the violated cuts, and the edges whose reduced costs are negative while
    // they cost the bound more than a little.
    if (ok && model.cuts() > kPurgeFactor * static_cast<std::size_t>(g.n)) model.purge();
    const std::size_t cuts = model.add_cuts(separate_cuts(
        g.n, model.edge_values(), model.y_values(), g.seers, opt.max_cuts, tol, stop));
    const bool price =
        may_price && (cuts == 0 || best < lp_value - 1e-4 * std::max(1.0, std::abs(lp_value)));
    if (price) {
      ++pricing;
      std::sort(negatives.begin(), negatives.end(),
                [](const Negative& x, const Negative& y) { return x.d < y.d; });
      std::vector<std::pair<int, int>> add;
      const std::size_t limit = std::max<std::size_t>(200, 2 * static_cast<std::size_t>(g.n));
      for (std::size_t i = 0; i < negatives.size() && i < limit; ++i)
        add.emplace_back(negatives[i].a, negatives[i].b);
      model.add_edges(add);
    }
    if (cuts == 0 && !price) break;  // no cut, no edge to add: the LP's optimum over every edge
    ok = resolve(model.lp(), stop, cuts > 0);
  }
  if (best > -kInf) {
    // Less the rounding of the sums.
    out.value = std::max(0.0, best - 1e-9 * std::max(1.0, std::abs(best)));
    out.method = "LP";
  } else {
    out.note = "LP bound: CLP found no solution of the relaxation";
  }
  out.seconds = seconds_since(t0);
  return out;
}

LowerBound strongest_bound(const VisibilityMatrix& vis, const std::vector<char>& eligible,
                           const std::vector<char>& need, const std::vector<int>& starts,
                           std::size_t n, const std::function<double(int, int)>& w, double upper,
                           const StopCondition& stop) {
  // The older bound first, with all of the time as before (it ends early where it converges):
  // the LP only ever adds to it.
  const LowerBound old = covering_bound(vis, eligible, need, starts, n, w, upper, stop);
  if (old.method == "exact" || old.value >= upper - 1e-9 * std::max(1.0, std::abs(upper)))
    return old;
  const LowerBound lp = lp_bound(vis, eligible, need, starts, n, w, upper, stop);
  if (lp.method != "LP") return old;
  LowerBound out = lp.value > old.value ? lp : old;
  const LowerBound& other = lp.value > old.value ? old : lp;
  out.method += " (" + other.method + " " + fixed_text(other.value, 1) + ")";
  out.iterations = old.iterations + lp.iterations;
  out.seconds = old.seconds + lp.seconds;
  return out;
}

}  // namespace scantour::tour::detail
