#include "nearest.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace scantour::tour::detail {

namespace {

/// The points of the pool bucketed by cell (compressed rows).
struct Grid {
  double x0 = 0, y0 = 0, cell = 1;
  long nx = 1, ny = 1;
  std::vector<std::size_t> start;  ///< nx * ny + 1 offsets into `items`
  std::vector<int> items;
  long cx(double x) const {
    return std::clamp(static_cast<long>(std::floor((x - x0) / cell)), 0L, nx - 1);
  }
  long cy(double y) const {
    return std::clamp(static_cast<long>(std::floor((y - y0) / cell)), 0L, ny - 1);
  }
};

Grid make_grid(const std::vector<Vec2d>& pts, const std::vector<int>& pool) {
  Grid g;
  double x1 = -INFINITY, y1 = -INFINITY;
  g.x0 = g.y0 = INFINITY;
  for (int i : pool) {
    const Vec2d& p = pts[static_cast<std::size_t>(i)];
    g.x0 = std::min(g.x0, p.x());
    g.y0 = std::min(g.y0, p.y());
    x1 = std::max(x1, p.x());
    y1 = std::max(y1, p.y());
  }
  const double w = std::max(x1 - g.x0, 0.0), h = std::max(y1 - g.y0, 0.0);
  const double n = static_cast<double>(std::max<std::size_t>(pool.size(), 1));
  // About two points a cell over the bounding box (a line of points: cells along it).
  const double area = std::max(w * h, std::max(w, h) * std::max(w, h) / n);
  g.cell = area > 0 ? std::sqrt(2.0 * area / n) : 1.0;
  if (!(g.cell > 0) || !std::isfinite(g.cell)) g.cell = 1.0;
  const double cap = 4.0 * n + 16.0;  // never more cells than a few per point
  g.nx = std::max(1L, static_cast<long>(std::min(cap, std::floor(w / g.cell) + 1)));
  g.ny = std::max(
      1L, static_cast<long>(std::min(cap / static_cast<double>(g.nx), std::floor(h / g.cell) + 1)));
  g.cell = std::max({g.cell, w / static_cast<double>(g.nx), h / static_cast<double>(g.ny)});
  const std::size_t cells = static_cast<std::size_t>(g.nx * g.ny);
  g.start.assign(cells + 1, 0);
  auto cell_of = [&](int i) {
    const Vec2d& p = pts[static_cast<std::size_t>(i)];
    return static_cast<std::size_t>(g.cy(p.y()) * g.nx + g.cx(p.x()));
  };
  for (int i : pool) ++g.start[cell_of(i) + 1];
  for (std::size_t c = 0; c < cells; ++c) g.start[c + 1] += g.start[c];
  g.items.resize(pool.size());
  std::vector<std::size_t> fill(g.start.begin(), g.start.end() - 1);
  for (int i : pool) g.items[fill[cell_of(i)]++] = i;
  return g;
}

}  // namespace

std::vector<int> nearest_points(const std::vector<Vec2d>& points, const std::vector<int>& pool_in,
                                std::size_t k, std::vector<double>* radius) {
  std::vector<int> pool = pool_in;
  if (pool.empty())
    for (std::size_t i = 0; i < points.size(); ++i) pool.push_back(static_cast<int>(i));
  std::vector<int> out(points.size() * k, -1);
  if (radius) radius->assign(points.size(), INFINITY);
  if (k == 0 || pool.empty()) return out;
  const Grid g = make_grid(points, pool);
  std::vector<std::pair<double, int>> cand;
  for (int i : pool) {
    const Vec2d& p = points[static_cast<std::size_t>(i)];
    const long ci = g.cx(p.x()), cj = g.cy(p.y());
    cand.clear();
    for (long r = 0;; ++r) {
      // Ring r: the cells at Chebyshev distance r from the point's cell.
      for (long j = cj - r; j <= cj + r; ++j) {
        if (j < 0 || j >= g.ny) continue;
        const bool edge = j == cj - r || j == cj + r;
        for (long c = ci - r; c <= ci + r; c += (edge || r == 0) ? 1 : 2 * r) {
          if (c < 0 || c >= g.nx) continue;
          const std::size_t cell = static_cast<std::size_t>(j * g.nx + c);
          for (std::size_t t = g.start[cell]; t < g.start[cell + 1]; ++t) {
            const int u = g.items[t];
            if (u != i) cand.emplace_back((points[static_cast<std::size_t>(u)] - p).norm(), u);
          }
        }
      }
      // Every point beyond ring r is at least r cells away from the point.
      const double reach = static_cast<double>(r) * g.cell;
      if (cand.size() >= k) {
        std::nth_element(cand.begin(), cand.begin() + static_cast<std::ptrdiff_t>(k - 1),
                         cand.end());
        if (cand[k - 1].first <= reach) break;
      }
      if (r > g.nx && r > g.ny) break;
    }
    const std::size_t take = std::min(k, cand.size());
    std::partial_sort(cand.begin(), cand.begin() + static_cast<std::ptrdiff_t>(take), cand.end());
    for (std::size_t t = 0; t < take; ++t)
      out[static_cast<std::size_t>(i) * k + t] = cand[t].second;
    if (radius && take == k) (*radius)[static_cast<std::size_t>(i)] = cand[k - 1].first;
  }
  return out;
}

}  // namespace scantour::tour::detail
