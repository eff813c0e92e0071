#include "scantour/motion/vehicle.hpp"

#include <cmath>

namespace scantour::motion {

FootprintChecker::FootprintChecker(const density::NavigabilityGrid& grid, const VehicleParams& v)
    : grid_(&grid), vehicle_(v) {
  inner_ = 0.5 * v.width;
  outer_ = 0.5 * std::hypot(v.length, v.width);
  discs_ = std::max(1, static_cast<int>(std::ceil(v.length / v.width)));
  disc_spacing_ = v.length / discs_;
  disc_radius_ = std::hypot(0.5 * v.width, 0.5 * disc_spacing_);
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
  // Every cell whose square meets the box must be free: test the cells whose centres lie in
  // the box grown by half a cell's diagonal.
  const GridGeometry& g = grid_->geometry();
  const double grow = 0.5 * std::sqrt(2.0) * g.resolution;
  const double hl = 0.5 * vehicle_.length + grow, hw = 0.5 * vehicle_.width + grow;
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  const double ex = std::abs(hl * cy) + std::abs(hw * sy), ey = std::abs(hl * sy) + std::abs(hw * cy);
  const auto lo = g.cell_of(std::max(x - ex, g.x0), std::max(y - ey, g.y0));
  const auto hi = g.cell_of(std::min(x + ex, g.x0 + (g.width - 1e-6) * g.resolution),
                            std::min(y + ey, g.y0 + (g.height - 1e-6) * g.resolution));
  if (!lo || !hi) return false;
  if (x - ex < g.x0 || y - ey < g.y0 || x + ex > g.x0 + g.width * g.resolution ||
      y + ey > g.y0 + g.height * g.resolution)
    return false;  // the box leaves the grid
  for (int j = lo->second; j <= hi->second; ++j)
    for (int i = lo->first; i <= hi->first; ++i) {
      const Vec2d c = g.center(i, j);
      const double dx = c.x() - x, dy = c.y() - y;
      const double along = dx * cy + dy * sy, across = -dx * sy + dy * cy;
      if (std::abs(along) > hl || std::abs(across) > hw) continue;
      if (grid_->state(i, j) != density::Traversability::kFree) return false;
    }
  return true;
}

}  // namespace scantour::motion
