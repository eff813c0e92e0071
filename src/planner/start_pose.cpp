// The start pose checked with the drive planner's own collision model (motion::FootprintChecker,
// the hybrid A*'s start check) before the visibility stage, and the free poses nearest it.

#include <cmath>
#include <cstdio>

#include "scantour/core/text.hpp"
#include "scantour/motion/vehicle.hpp"
#include "scantour/planner/map_job.hpp"

namespace scantour::planner {
namespace {

/// The position nearest `start` (local frame) where the footprint fits at the start's heading:
/// on a lattice of a quarter cell (the checker's sub-cells) around the start, out to `reach` m;
/// ties to the lower y, then the lower x. None when no lattice point within reach fits.
std::optional<Pose2> nearest_free_position(const motion::FootprintChecker& fc, const Pose2& start,
                                           double step, double reach) {
  const int n = static_cast<int>(std::ceil(reach / step));
  std::optional<Pose2> best;
  double best_d = INFINITY;
  for (int dj = -n; dj <= n; ++dj)
    for (int di = -n; di <= n; ++di) {
      const double d = std::hypot(di * step, dj * step);
      if (d > reach || d >= best_d) continue;
      const Pose2 p{start.x + di * step, start.y + dj * step, start.yaw};
      if (!fc.free(p.x, p.y, p.yaw)) continue;
      best_d = d;
      best = p;
    }
  return best;
}

/// The heading nearest the start's in which the footprint fits at the start's position (one per
/// heading bin of the drive planner), if any.
std::optional<Pose2> nearest_free_heading(const motion::FootprintChecker& fc, const Pose2& start,
                                          int bins) {
  for (int k = 1; k <= bins / 2; ++k)
    for (int sign : {1, -1}) {
      const double yaw = std::remainder(start.yaw + sign * k * 2.0 * M_PI / bins, 2.0 * M_PI);
      if (fc.free(start.x, start.y, yaw)) return Pose2{start.x, start.y, yaw};
    }
  return std::nullopt;
}

}  // namespace

Status check_start_pose(MapJob& job, int heading_bins) {
  if (!job.grid || !job.has_scenario) return Status::Ok();
  const Pose2 start{job.scenario.start.x - job.origin.x(), job.scenario.start.y - job.origin.y(),
                    job.scenario.start.yaw};
  const density::NavigabilityGrid& g = *job.grid;
  const auto cell = g.geometry().cell_of(start.x, start.y);
  // Off navigable ground: the visibility stage says so, naming the nearest navigable cells.
  if (!cell || !g.passable(cell->first, cell->second)) return Status::Ok();
  const motion::FootprintChecker fc(g, job.scenario.vehicle, heading_bins);
  if (fc.free(start.x, start.y, start.yaw)) return Status::Ok();
  const VehicleParams& v = job.scenario.vehicle;
  const double res = g.geometry().resolution;
  const double reach = std::max(2.0, std::hypot(v.length, v.width));
  std::vector<Pose2> poses;
  if (auto p = nearest_free_position(fc, start, 0.25 * res, reach)) poses.push_back(*p);
  if (auto p = nearest_free_heading(fc, start, std::max(4, heading_bins))) poses.push_back(*p);
  std::string msg = "the start (" + fixed_text(job.scenario.start.x) + ", " +
                    fixed_text(job.scenario.start.y) + ", yaw " + fixed_text(start.yaw) +
                    ") is in collision: the vehicle's footprint (" + fixed_text(v.length) + " x " +
                    fixed_text(v.width) +
                    " m) there covers cells that are not free ground (the drive planner's "
                    "footprint check; no drive can leave it)";
  if (poses.empty()) {
    msg += "; no free pose lies within " + fixed_text(reach) +
           " m at this heading, nor a heading here";
  } else {
    msg += "; the nearest free poses (scan frame): ";
    for (std::size_t k = 0; k < poses.size(); ++k) {
      const Pose2& p = poses[k];
      const double d = std::hypot(p.x - start.x, p.y - start.y);
      msg +=
          (k ? "; " : "") + std::string("(") + fixed_text(p.x + job.origin.x()) + ", " +
          fixed_text(p.y + job.origin.y()) + ", yaw " + fixed_text(p.yaw) + "), " +
          (d > 1e-9 ? fixed_text(d) + " m away"
                    : "turned " + fixed_text(std::remainder(p.yaw - start.yaw, 2 * M_PI)) + " rad");
    }
    msg += " (map.png rings them)";
  }
  job.start_suggestions.clear();
  for (const Pose2& p : poses) job.start_suggestions.emplace_back(p.x, p.y);
  return Status::Invalid(msg).with_context(job.source);
}

}  // namespace scantour::planner
