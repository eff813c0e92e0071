#pragma once
// A dense 2-D grid over the ground plane. Cell (i, j) covers x in [x0 + i r, x0 + (i+1) r) and
// y in [y0 + j r, y0 + (j+1) r): row j = 0 is the southern (lowest y) row.
//
// Cell keys are computed in one place, from local coordinates (the scan's frame minus its local
// origin, cloud::CleanOptions::origin), by cell_floor(): the tie rule is that a point on a cell
// edge belongs to the cell above it, and "on the edge" includes what rounding put up to
// kEdgeTolerance of a cell below it. So x = -8.5 at 0.1 m cells from x0 = -10.2, computed as
// 16.999999999999993 cells, is in cell 17, as it is when the same pose reaches the planner
// through another origin or another sum. Headings are binned by the same rule.

#include <cmath>
#include <cstddef>
#include <optional>
#include <vector>

#include "scantour/core/geometry.hpp"

namespace scantour {

/// Cells a coordinate may fall short of an integer and still count as on that edge.
inline constexpr double kEdgeTolerance = 1e-6;

/// The index of the cell holding `v`, a coordinate in cells from the grid's corner (the tie rule
/// above): floor(v), but an integer less than kEdgeTolerance above v counts as reached.
inline double cell_floor(double v) {
  return std::floor(v + kEdgeTolerance);
}

struct GridGeometry {
  double x0 = 0.0, y0 = 0.0;  ///< corner of cell (0, 0), local frame
  double resolution = 0.1;    ///< m per cell
  int width = 0, height = 0;  ///< cells along x and y

  std::size_t size() const {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  }
  bool contains(int i, int j) const { return i >= 0 && j >= 0 && i < width && j < height; }
  std::size_t index(int i, int j) const {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(width) +
           static_cast<std::size_t>(i);
  }
  /// The cell holding (x, y), if it is on the grid.
  std::optional<std::pair<int, int>> cell_of(double x, double y) const {
    if (!std::isfinite(x) || !std::isfinite(y)) return std::nullopt;
    const double fi = cell_floor((x - x0) / resolution), fj = cell_floor((y - y0) / resolution);
    if (fi < 0 || fj < 0 || fi >= width || fj >= height) return std::nullopt;
    return std::pair{static_cast<int>(fi), static_cast<int>(fj)};
  }
  Vec2d center(int i, int j) const {
    return {x0 + (i + 0.5) * resolution, y0 + (j + 0.5) * resolution};
  }
};

template <class T>
class Grid2D {
 public:
  Grid2D() = default;
  Grid2D(const GridGeometry& g, T fill) : geo_(g), data_(g.size(), fill) {}

  const GridGeometry& geometry() const { return geo_; }
  int width() const { return geo_.width; }
  int height() const { return geo_.height; }
  T& operator()(int i, int j) { return data_[geo_.index(i, j)]; }
  const T& operator()(int i, int j) const { return data_[geo_.index(i, j)]; }
  T& operator[](std::size_t k) { return data_[k]; }
  const T& operator[](std::size_t k) const { return data_[k]; }
  std::size_t size() const { return data_.size(); }
  const std::vector<T>& data() const { return data_; }
  std::vector<T>& data() { return data_; }

 private:
  GridGeometry geo_;
  std::vector<T> data_;
};

}  // namespace scantour
