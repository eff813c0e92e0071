#include "scantour/motion/vehicle.hpp"

#include <algorithm>
#include <cmath>

namespace scantour::motion {

FootprintChecker::FootprintChecker(const density::NavigabilityGrid& grid, const VehicleParams& v,
                                   int heading_bins)
    : grid_(&grid), vehicle_(v), bins_(std::max(1, heading_bins)) {
  inner_ = 0.5 * v.width;
  outer_ = 0.5 * std::hypot(v.length, v.width);
  discs_ = std::max(1, static_cast<int>(std::ceil(v.length / v.width)));
  disc_spacing_ = v.length / discs_;
  disc_radius_ = std::hypot(0.5 * v.width, 0.5 * disc_spacing_);
  const double r = grid.geometry().resolution;
  const double bin = 2.0 * M_PI / bins_;
  // A cell's square meets the box if its centre lies within half a cell diagonal of it; the
  // pose may sit anywhere in its sub-cell (kSub x kSub per cell) and turn by half a bin.
  const double sub = r / kSub;
  const double grow = 0.5 * std::sqrt(2.0) * r + 0.5 * std::sqrt(2.0) * sub + 0.5 * bin * outer_;
  const double hl = 0.5 * v.length + grow, hw = 0.5 * v.width + grow;
  const int reach = static_cast<int>(std::ceil((outer_ + grow) / r)) + 1;
  templates_.resize(static_cast<std::size_t>(bins_) * kSub * kSub);
  for (int b = 0; b < bins_; ++b) {
    const double yaw = -M_PI + (b + 0.5) * bin;
    const double cy = std::cos(yaw), sy = std::sin(yaw);
    for (int sj = 0; sj < kSub; ++sj)
      for (int si = 0; si < kSub; ++si) {
        // The pose's offset from its cell's centre: the centre of sub-cell (si, sj).
        const double ox = (si + 0.5) * sub - 0.5 * r, oy = (sj + 0.5) * sub - 0.5 * r;
        auto& t =
            templates_[(static_cast<std::size_t>(b) * kSub + static_cast<std::size_t>(sj)) * kSub +
                       static_cast<std::size_t>(si)];
        for (int dj = -reach; dj <= reach; ++dj)
          for (int di = -reach; di <= reach; ++di) {
            const double dx = di * r - ox, dy = dj * r - oy;
            if (std::abs(dx * cy + dy * sy) <= hl && std::abs(-dx * sy + dy * cy) <= hw)
              t.emplace_back(di, dj);
          }
      }
  }
}

double FootprintChecker::clearance_at(double x, double y) const {
  const GridGeometry& g = grid_->geometry();
  const auto c = g.cell_of(x, y);
  if (!c) return -1.0;
  if (grid_->state(c->first, c->second) != density::Traversability::kFree) return -1.0;
  const Vec2d centre = g.center(c->first, c->second);
  return grid_->clearance(c->first, c->second) - (Vec2d(x, y) - centre).norm();
}

double FootprintChecker::utility_at(double x, double y) const {
  const auto c = grid_->geometry().cell_of(x, y);
  return c ? grid_->utility(c->first, c->second) : 0.0;
}

bool FootprintChecker::free(double x, double y, double yaw) const {
  const double c = clearance_at(x, y);
  if (c < 0.0) return false;
  if (c >= outer_) return true;
  if (c < inner_ - 1e-9) return false;
  // Disc cover along the long axis.
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  bool covered = true;
  for (int k = 0; k < discs_ && covered; ++k) {
    const double s = -0.5 * vehicle_.length + (k + 0.5) * disc_spacing_;
    covered = clearance_at(x + s * cy, y + s * sy) >= disc_radius_;
  }
  return covered || exact(x, y, yaw);
}

bool FootprintChecker::exact(double x, double y, double yaw) const {
  const GridGeometry& g = grid_->geometry();
  const auto c = g.cell_of(x, y);
  if (!c) return false;
  // The template first: if every cell it lists is free, the box is free.
  int b = static_cast<int>(std::floor((wrap_angle(yaw) + M_PI) / (2.0 * M_PI) * bins_));
  b = std::clamp(b, 0, bins_ - 1);
  const Vec2d centre = g.center(c->first, c->second);
  const int si = std::clamp(
      static_cast<int>((x - centre.x() + 0.5 * g.resolution) / g.resolution * kSub), 0, kSub - 1);
  const int sj = std::clamp(
      static_cast<int>((y - centre.y() + 0.5 * g.resolution) / g.resolution * kSub), 0, kSub - 1);
  bool all_free = true;
  for (const auto& [di, dj] :
       templates_[(static_cast<std::size_t>(b) * kSub + static_cast<std::size_t>(sj)) * kSub +
                  static_cast<std::size_t>(si)]) {
    const int i = c->first + di, j = c->second + dj;
    if (!g.contains(i, j) || grid_->state(i, j) != density::Traversability::kFree) {
      all_free = false;
      break;
    }
  }
  if (all_free) return true;
  // Else the cells under this very pose's box (grown by half a cell diagonal).
  const double grow = 0.5 * std::sqrt(2.0) * g.resolution;
  const double hl = 0.5 * vehicle_.length + grow, hw = 0.5 * vehicle_.width + grow;
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  const double ex = std::abs(hl * cy) + std::abs(hw * sy),
               ey = std::abs(hl * sy) + std::abs(hw * cy);
  if (x - ex < g.x0 || y - ey < g.y0 || x + ex > g.x0 + g.width * g.resolution ||
      y + ey > g.y0 + g.height * g.resolution)
    return false;  // the box leaves the grid
  const auto lo = g.cell_of(x - ex, y - ey);
  const auto hi = g.cell_of(std::min(x + ex, g.x0 + (g.width - 1e-6) * g.resolution),
                            std::min(y + ey, g.y0 + (g.height - 1e-6) * g.resolution));
  if (!lo || !hi) return false;
  for (int j = lo->second; j <= hi->second; ++j)
    for (int i = lo->first; i <= hi->first; ++i) {
      const Vec2d cc = g.center(i, j);
      const double dx = cc.x() - x, dy = cc.y() - y;
      if (std::abs(dx * cy + dy * sy) > hl || std::abs(-dx * sy + dy * cy) > hw) continue;
      if (grid_->state(i, j) != density::Traversability::kFree) return false;
    }
  return true;
}

}  // namespace scantour::motion
