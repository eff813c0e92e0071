#include "scantour/tour/problem.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "dense_dijkstra.hpp"

namespace scantour::tour {

const char* to_string(TourStatus s) {
  switch (s) {
    case TourStatus::kOptimal:
      return "optimal";
    case TourStatus::kLocalOptimum:
      return "local_optimum";
    case TourStatus::kBudgetSpent:
      return "budget_spent";
    case TourStatus::kInfeasible:
      return "infeasible";
    case TourStatus::kCancelled:
      return "cancelled";
  }
  return "?";
}

double Tour::gap() const {
  if (!feasible()) return 1.0;
  if (status == TourStatus::kOptimal) return 0.0;
  if (!(bound > 0.0)) return cost > 0.0 ? 1.0 : 0.0;
  return std::max(0.0, (cost - bound) / cost);
}

Status bound_status(const Tour& t) {
  if (!t.feasible() || !(t.bound > t.cost + 1e-9 * std::max(1.0, std::abs(t.cost))))
    return Status::Ok();
  std::ostringstream m;
  m << std::setprecision(17) << "internal error: the tour's lower bound " << t.bound << " ("
    << (t.bound_method.empty() ? "no method" : t.bound_method) << ") exceeds its cost " << t.cost
    << ", so the bound is wrong; please report this with the input";
  return Status::Internal(m.str());
}

MatrixOracle::MatrixOracle(const std::vector<std::vector<double>>& matrix,
                           std::vector<Vec2d> positions)
    : n_(matrix.size()), c_(matrix.size() * matrix.size(), kNoArc), pos_(std::move(positions)) {
  for (std::size_t i = 0; i < n_; ++i)
    for (std::size_t j = 0; j < n_ && j < matrix[i].size(); ++j)
      c_[i * n_ + j] = i == j ? 0.0 : matrix[i][j];
  asked_bits_.assign((n_ * n_ + 63) / 64, 0);
  negative_ = std::any_of(c_.begin(), c_.end(), [](double c) { return c < 0.0; });
  rows_.resize(n_);
  row_ready_ = std::make_unique<std::atomic<const double*>[]>(n_);
}

MatrixOracle::MatrixOracle(std::size_t n, std::vector<double> costs, std::vector<Vec2d> positions)
    : n_(n), c_(std::move(costs)), pos_(std::move(positions)) {
  c_.resize(n_ * n_, kNoArc);
  for (std::size_t i = 0; i < n_; ++i) c_[i * n_ + i] = 0.0;
  asked_bits_.assign((n_ * n_ + 63) / 64, 0);
  negative_ = std::any_of(c_.begin(), c_.end(), [](double c) { return c < 0.0; });
  rows_.resize(n_);
  row_ready_ = std::make_unique<std::atomic<const double*>[]>(n_);
}

namespace {

/// The cheapest chains over a dense n x n matrix of costs >= 0: from `s` to every node
/// (`forward`) or from every node into `s` (the reversed graph's). O(n^2).
std::unique_ptr<double[]> dense_dijkstra(const std::vector<double>& c, std::size_t n, std::size_t s,
                                         bool forward) {
  if (forward)
    return detail::dense_dijkstra(n, s, [&](std::size_t u, std::size_t v) { return c[u * n + v]; });
  return detail::dense_dijkstra(n, s, [&](std::size_t u, std::size_t v) { return c[v * n + u]; });
}

}  // namespace

const double* MatrixOracle::row(std::size_t from) const {
  if (const double* r = row_ready_[from].load(std::memory_order_acquire)) return r;
  std::lock_guard<std::mutex> lock(rows_mutex_);
  if (const double* r = row_ready_[from].load(std::memory_order_relaxed)) return r;
  rows_[from] = dense_dijkstra(c_, n_, from, true);
  row_ready_[from].store(rows_[from].get(), std::memory_order_release);
  return rows_[from].get();
}

const double* MatrixOracle::into_start() const {
  if (const double* r = into_start_ready_.load(std::memory_order_acquire)) return r;
  std::lock_guard<std::mutex> lock(rows_mutex_);
  if (const double* r = into_start_ready_.load(std::memory_order_relaxed)) return r;
  into_start_ = dense_dijkstra(c_, n_, 0, false);
  into_start_ready_.store(into_start_.get(), std::memory_order_release);
  return into_start_.get();
}

double MatrixOracle::lower_bound(int from, int to) const {
  if (!negative_) {
    const auto f = static_cast<std::size_t>(from), t = static_cast<std::size_t>(to);
    if (t == 0) return into_start()[f];
    return row(f)[t];
  }
  std::call_once(closure_once_, [this] {
    const std::size_t n = n_;
    closure_ = c_;
    for (std::size_t k = 0; k < n; ++k) {  // Floyd-Warshall, rows as flat arrays
      const double* rk = &closure_[k * n];
      for (std::size_t i = 0; i < n; ++i) {
        double* ri = &closure_[i * n];
        const double dik = ri[k];
        if (!(dik < kNoArc)) continue;
        for (std::size_t j = 0; j < n; ++j) ri[j] = std::min(ri[j], dik + rk[j]);
      }
    }
  });
  return closure_[static_cast<std::size_t>(from) * n_ + static_cast<std::size_t>(to)];
}

CostShape MatrixOracle::cost_shape() const {
  std::call_once(shape_once_, [this] {
    CostShape c;
    c.known = c.symmetric = c.complete = c.integral = true;
    for (std::size_t a = 0; a < n_; ++a)
      for (std::size_t b = 0; b < n_; ++b) {
        const double x = c_[a * n_ + b];
        if (!(x >= 0.0 && x < kNoArc)) c.complete = false;
        if (x < kNoArc && x != std::floor(x)) c.integral = false;
        if (b > a && !(x == c_[b * n_ + a])) c.symmetric = false;
      }
    shape_ = c;
  });
  return shape_;
}

Arc MatrixOracle::arc(int from, double, int to) {
  const auto k = static_cast<std::size_t>(from) * n_ + static_cast<std::size_t>(to);
  const std::uint64_t bit = std::uint64_t{1} << (k % 64);
  if (!(asked_bits_[k / 64] & bit)) {
    asked_bits_[k / 64] |= bit;
    ++asked_;
  }
  const double c = c_[k];
  return {c, c, 0.0};
}

Vec2d MatrixOracle::position(int node) const {
  return pos_.empty() ? Vec2d::Zero() : pos_[static_cast<std::size_t>(node)];
}

double TimeCost::of(const ArcResult& arc, bool enters_stop) const {
  return arc.cost / speed() + arc.gear_changes * model.gear_change_seconds +
         (enters_stop ? model.stop_seconds : 0.0);
}

double TimeCost::bound(double metres, bool enters_stop) const {
  return model.lower_bound_seconds(metres) + (enters_stop ? model.stop_seconds : 0.0);
}

PlannerOracle::PlannerOracle(std::shared_ptr<ArcCache> cache, double start_yaw,
                             double seconds_per_arc, std::size_t expansions_per_arc)
    : cache_(std::move(cache)),
      start_yaw_(start_yaw),
      seconds_(seconds_per_arc),
      expansions_(expansions_per_arc) {}

std::shared_ptr<const ArcResult> PlannerOracle::full_arc(int from, double yaw, int to) {
  if (open_ && to == 0) {
    auto r = std::make_shared<ArcResult>();
    r->status = ArcStatus::kFound;
    const Vec2d p = position(from);
    r->path = {{p.x(), p.y(), yaw, false}};
    r->arrival = {p.x(), p.y(), yaw};
    return r;
  }
  return cache_->arc(
      NodeIndex(from), yaw, NodeIndex(to),
      stop_ ? stop_->sub(seconds_, expansions_) : StopCondition::either(seconds_, expansions_));
}

Arc PlannerOracle::arc(int from, double yaw, int to) {
  const auto r = full_arc(from, yaw, to);
  if (!r->found()) {
    Arc none;
    none.cut = r->status == ArcStatus::kBudgetSpent && stop_ && stop_->expired();
    return none;
  }
  return {cost_of(*r, to != 0), r->length, r->arrival.yaw};
}

double PlannerOracle::lower_bound(int from, int to) const {
  if (open_ && to == 0) return 0.0;
  const double b = cache_->lower_bound(NodeIndex(from), NodeIndex(to));
  return time_ ? time_->bound(b, to != 0) : b;
}

std::vector<PoiId> CoverageProblem::uncoverable() const {
  std::vector<PoiId> out;
  for (std::size_t p = 0; p < visibility.num_pois(); ++p)
    if (visibility.column(PoiId(p)).empty()) out.push_back(PoiId(p));
  return out;
}

bool covers(const CoverageProblem& p, const std::vector<int>& nodes) {
  std::vector<char> seen(p.visibility.num_pois(), 0);
  for (int n : nodes)
    for (PoiId q : p.visibility.row(ViewpointId(n - 1))) seen[q.index()] = 1;
  for (std::size_t q = 0; q < seen.size(); ++q)
    if (!seen[q] && !p.visibility.column(PoiId(q)).empty()) return false;
  return true;
}

Tour evaluate(CoverageProblem& p, const std::vector<int>& nodes) {
  return evaluate(p, nodes, kNoArc);
}

Tour evaluate(CoverageProblem& p, const std::vector<int>& nodes, double bound) {
  Tour t;
  t.nodes = nodes;
  t.cost = 0.0;
  t.length = 0.0;
  // rest[k]: lower bound of legs k.. to the end (leg k ends at nodes[k], the last at the start).
  std::vector<double> rest;
  if (bound < kNoArc) {
    rest.assign(nodes.size() + 2, 0.0);
    for (std::size_t k = nodes.size() + 1; k-- > 0;) {
      const int from = k == 0 ? 0 : nodes[k - 1];
      const int to = k == nodes.size() ? 0 : nodes[k];
      rest[k] = rest[k + 1] + p.arcs->lower_bound(from, to);
    }
  }
  int at = 0;
  double yaw = p.arcs->start_yaw();
  auto leg = [&](int to) {
    if (!rest.empty() && t.cost + rest[t.legs.size()] >= bound) {
      t.cost = t.length = kNoArc;
      t.pruned = true;
      return false;
    }
    const Arc a = p.arcs->arc(at, yaw, to);
    t.legs.push_back(a);
    if (!a.exists()) {
      t.cost = t.length = kNoArc;
      return false;
    }
    t.cost += a.cost;
    t.length += a.length;
    yaw = a.arrival_yaw;
    at = to;
    return true;
  };
  for (int n : nodes)
    if (!leg(n)) return t;
  if (!leg(0)) return t;
  t.status = TourStatus::kLocalOptimum;  // a tour exists; the solvers set what they proved
  return t;
}

CoverageProblem observed_only(const CoverageProblem& p, const std::vector<int>& nodes) {
  std::vector<char> seen(p.visibility.num_pois(), 0);
  for (int v : nodes)
    for (PoiId q : p.visibility.row(ViewpointId(static_cast<std::size_t>(v - 1))))
      seen[q.index()] = 1;
  std::vector<std::vector<PoiId>> rows(p.visibility.num_viewpoints());
  for (std::size_t v = 0; v < rows.size(); ++v)
    for (PoiId q : p.visibility.row(ViewpointId(v)))
      if (seen[q.index()]) rows[v].push_back(q);
  return {VisibilityMatrix(p.visibility.num_pois(), std::move(rows)), p.arcs, p.start_alternatives};
}

}  // namespace scantour::tour
