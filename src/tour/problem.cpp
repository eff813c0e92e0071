#include "scantour/tour/problem.hpp"

#include <algorithm>
#include <cmath>

namespace scantour::tour {

const char* to_string(TourStatus s) {
  switch (s) {
    case TourStatus::kOptimal:
      return "optimal";
    case TourStatus::kImproved:
      return "improved";
    case TourStatus::kPartial:
      return "partial";
    case TourStatus::kInfeasible:
      return "infeasible";
  }
  return "?";
}

MatrixOracle::MatrixOracle(std::vector<std::vector<double>> matrix, std::vector<Vec2d> positions)
    : m_(std::move(matrix)), pos_(std::move(positions)), asked_flags_(m_.size() * m_.size(), 0) {
  const std::size_t n = m_.size();
  closure_.assign(n * n, kNoArc);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n && j < m_[i].size(); ++j)
      closure_[i * n + j] = i == j ? 0.0 : m_[i][j];
  for (std::size_t k = 0; k < n; ++k)  // Floyd-Warshall
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j)
        closure_[i * n + j] =
            std::min(closure_[i * n + j], closure_[i * n + k] + closure_[k * n + j]);
}

Arc MatrixOracle::arc(int from, double, int to) {
  const auto k = static_cast<std::size_t>(from) * m_.size() + static_cast<std::size_t>(to);
  if (!asked_flags_[k]) {
    asked_flags_[k] = 1;
    asked_.push_back(static_cast<int>(k));
  }
  const double c = m_[static_cast<std::size_t>(from)][static_cast<std::size_t>(to)];
  return {c, c, 0.0};
}

Vec2d MatrixOracle::position(int node) const {
  return pos_.empty() ? Vec2d::Zero() : pos_[static_cast<std::size_t>(node)];
}

PlannerOracle::PlannerOracle(std::shared_ptr<ArcCache> cache, double start_yaw,
                             double seconds_per_arc, std::size_t expansions_per_arc)
    : cache_(std::move(cache)),
      start_yaw_(start_yaw),
      seconds_(seconds_per_arc),
      expansions_(expansions_per_arc) {}

std::shared_ptr<const ArcResult> PlannerOracle::full_arc(int from, double yaw, int to) {
  return cache_->arc(NodeIndex(from), yaw, NodeIndex(to),
                     StopCondition::either(seconds_, expansions_));
}

Arc PlannerOracle::arc(int from, double yaw, int to) {
  const auto r = full_arc(from, yaw, to);
  if (!r->found()) return {};
  return {r->cost, r->length, r->arrival.yaw};
}

double PlannerOracle::lower_bound(int from, int to) const {
  return cache_->lower_bound(NodeIndex(from), NodeIndex(to));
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
  t.status = TourStatus::kImproved;
  return t;
}

}  // namespace scantour::tour
