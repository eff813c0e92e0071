#pragma once
// An oracle over points and a TSPLIB metric: costs computed when asked, O(n) memory, so that a
// TSP of 10^4 to 10^6 cities needs no n x n table (the matrix of 13,509 cities alone is 1.46 GB).

#include <atomic>
#include <memory>
#include <mutex>
#include <vector>

#include "scantour/core/point_metric.hpp"
#include "scantour/tour/problem.hpp"

namespace scantour::tour {

/// arc(a, *, b) = point_distance(metric, points[a], points[b]); headings are ignored. Symmetric,
/// complete and whole-numbered by construction (TSPLIB's metrics round).
class CoordinateOracle final : public ArcOracle {
 public:
  /// `positions` (for the paper's Euclidean scores) may be empty: then (x, y) of the points, or
  /// the origin for GEO (latitudes and longitudes are no plane positions).
  CoordinateOracle(std::vector<Point3> points, PointMetric metric,
                   std::vector<Vec2d> positions = {});
  std::size_t size() const override { return pts_.size(); }
  Arc arc(int from, double yaw, int to) override;
  double cost(int from, int to) override { return distance(from, to); }
  /// The cheapest chain of arcs from `from` to `to`: the metrics' rounding can break the
  /// triangle inequality, so a row is computed by Dijkstra over the complete graph when first
  /// asked (O(n^2) time, n doubles kept per row asked). Thread safe.
  double lower_bound(int from, int to) const override;
  bool heading_independent() const override { return true; }
  CostShape cost_shape() const override { return {true, true, true, true}; }
  /// CEIL_2D only: its costs round up, so a chain costs at least the straight line (the other
  /// metrics round to the nearest whole number or are not plane distances).
  bool straight_line_bound() const override { return metric_ == PointMetric::kCeil2d; }
  /// Arcs asked for (nothing is planned: each is computed).
  std::size_t planned() const override { return asked_; }
  Vec2d position(int node) const override;

  /// The cost without the oracle's bookkeeping.
  double distance(int a, int b) const {
    return point_distance(metric_, pts_[static_cast<std::size_t>(a)],
                          pts_[static_cast<std::size_t>(b)]);
  }
  const std::vector<Point3>& points() const { return pts_; }
  PointMetric metric() const { return metric_; }

 private:
  std::vector<Point3> pts_;
  PointMetric metric_;
  std::vector<Vec2d> pos_;
  std::size_t asked_ = 0;
  mutable std::mutex rows_mutex_;
  mutable std::vector<std::unique_ptr<double[]>> rows_;  ///< chains from a node (forward)
  const double* row(std::size_t from) const;
};

}  // namespace scantour::tour
