// The covering search's sparse mode (sparse_cost.hpp): candidate lists by position, the working
// cost on demand, the set-up without an n x n table.

#include "sparse_cost.hpp"

#include <algorithm>
#include <cmath>

#include "nearest.hpp"

namespace scantour::tour::detail {

namespace {

/// True unless every node sits at the same point (then lists by position mean nothing).
bool has_positions(const ArcOracle& o) {
  const std::size_t n = o.size();
  if (n < 2) return false;
  const Vec2d p0 = o.position(0);
  for (std::size_t v = 1; v < n; ++v)
    if ((o.position(static_cast<int>(v)) - p0).norm() > 0.0) return true;
  return false;
}

bool whole(double x) {
  return !(x < kBig) || x == std::floor(x);
}

}  // namespace

bool use_sparse(const CoverageProblem& p, const SearchOptions& options) {
  using T = SearchOptions::CostTable;
  if (options.cost_table == T::kSparse) return true;
  if (options.cost_table == T::kDense) return false;
  const ArcOracle& o = *p.arcs;
  const bool dense_array = o.heading_independent() && o.dense_costs();
  return o.size() > kSparseNodes && !dense_array && has_positions(o);
}

SparseCost::SparseCost(ArcOracle& oracle, bool exact, const std::vector<int>& pool,
                       std::size_t width, const StopCondition& stop)
    : o_(&oracle), exact_(exact), n_(oracle.size()), w_(std::max<std::size_t>(width, 1)) {
  std::vector<Vec2d> xy(n_);
  for (std::size_t v = 0; v < n_; ++v) xy[v] = oracle.position(static_cast<int>(v));
  near_ = nearest_points(xy, pool, w_);
  // Rows by index, for the binary search of find().
  for (std::size_t v = 0; v < n_; ++v) {
    int* row = &near_[v * w_];
    std::size_t len = 0;
    while (len < w_ && row[len] >= 0) ++len;
    std::sort(row, row + len);
  }
  if (!exact_) {
    out_.assign(n_ * w_, INFINITY);
    in_.assign(n_ * w_, INFINITY);
  }
  for (std::size_t v = 0; v < n_; ++v)
    for (std::size_t t = 0; t < w_; ++t) {
      const int u = near_[v * w_ + t];
      if (u < 0) break;
      const int iv = static_cast<int>(v);
      double a, b;
      if (exact_) {
        a = oracle.cost(iv, u);
        b = oracle.cost(u, iv);
      } else {
        const bool cut = stop.expired();
        a = cut ? oracle.cheap_lower_bound(iv, u) : oracle.lower_bound(iv, u);
        b = cut ? oracle.cheap_lower_bound(u, iv) : oracle.lower_bound(u, iv);
        out_[v * w_ + t] = narrow_down(a);  // rounded down: a bound stays a bound
        in_[v * w_ + t] = narrow_down(b);
        // Pairs off the lists take the cheap bound: it must be symmetric too.
        const double ca = oracle.cheap_lower_bound(iv, u), cb = oracle.cheap_lower_bound(u, iv);
        if (std::abs(ca - cb) > 1e-9 * std::max(1.0, std::abs(ca))) symmetric_ = false;
      }
      if ((a < kBig) != (b < kBig) ||
          (a < kBig && std::abs(a - b) > 1e-9 * std::max(1.0, std::abs(a))))
        symmetric_ = false;
      if (!whole(a) || !whole(b)) integral_ = false;
    }
  if (!exact_) integral_ = false;
}

long SparseCost::find(int v, int u) const {
  const int* row = &near_[static_cast<std::size_t>(v) * w_];
  const int* end = row + w_;
  // A row is sorted by index and padded with -1 at its end: -1 counts as past every index.
  const int* it = std::lower_bound(row, end, u, [](int x, int y) { return x >= 0 && x < y; });
  return it != end && *it == u ? static_cast<long>(it - row) : -1;
}

double SparseCost::operator()(int a, int b) const {
  if (a == b) return 0.0;
  if (exact_) return o_->cost(a, b);
  if (const long t = find(a, b); t >= 0)
    return out_[static_cast<std::size_t>(a) * w_ + static_cast<std::size_t>(t)];
  if (const long t = find(b, a); t >= 0)
    return in_[static_cast<std::size_t>(b) * w_ + static_cast<std::size_t>(t)];
  return o_->cheap_lower_bound(a, b);
}

WorkingCost SparseCost::working() const {
  return WorkingCost::callback(
      [](const void* self, int a, int b) { return (*static_cast<const SparseCost*>(self))(a, b); },
      this, n_);
}

SparseSetup prepare_sparse(CoverageProblem& p, bool via, std::size_t width,
                           const StopCondition& stop) {
  SparseSetup s;
  ArcOracle& o = *p.arcs;
  s.n = o.size();
  const std::size_t n = s.n;
  s.exact = o.heading_independent();
  const CostShape shape = s.exact ? o.cost_shape() : CostShape{};
  // Reachable: a chain of arcs leads there from the start and back. A complete oracle says so
  // for every node; else the oracle's chain bound is asked per pair (no row of n is needed).
  s.eligible.assign(n, 0);
  const bool complete = shape.known && shape.complete;
  for (std::size_t v = 1; v < n; ++v) {
    if (p.visibility.row(ViewpointId(v - 1)).empty() && !via) continue;
    if (!complete) {
      const int iv = static_cast<int>(v);
      const bool cut = !s.exact && stop.expired();
      const double out = cut ? o.cheap_lower_bound(0, iv) : o.lower_bound(0, iv);
      const double back = cut ? o.cheap_lower_bound(iv, 0) : o.lower_bound(iv, 0);
      if (!(out < kBig) || !(back < kBig)) continue;
    }
    s.eligible[v] = 1;
  }
  std::vector<int> pool = {0};
  for (std::size_t v = 1; v < n; ++v)
    if (s.eligible[v]) pool.push_back(static_cast<int>(v));
  auto cost = std::make_shared<SparseCost>(o, s.exact, pool, width, stop);
  s.symmetric = shape.known ? shape.symmetric : cost->sampled_symmetric();
  s.integral = s.exact && (shape.known ? shape.integral : cost->sampled_integral());
  s.cost = std::move(cost);
  mark_needs(p.visibility, s.eligible, s.need, s.unreachable, s.one_seer);
  return s;
}

void mark_needs(const VisibilityMatrix& vis, const std::vector<char>& eligible,
                std::vector<char>& need, std::vector<PoiId>& unreachable, bool& one_seer) {
  need.assign(vis.num_pois(), 0);
  for (std::size_t q = 0; q < vis.num_pois(); ++q) {
    const auto col = vis.column(PoiId(q));
    for (ViewpointId v : col) need[q] = need[q] || eligible[v.index() + 1];
    if (!col.empty() && !need[q]) unreachable.push_back(PoiId(q));
    if (col.size() > 1) one_seer = false;
  }
  for (std::size_t v = 1; v < eligible.size() && one_seer; ++v)
    if (vis.row(ViewpointId(v - 1)).size() > 1) one_seer = false;
}

}  // namespace scantour::tour::detail
