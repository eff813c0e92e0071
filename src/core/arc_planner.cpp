#include "scantour/core/arc_planner.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace scantour {

const char* to_string(ArcStatus s) {
  switch (s) {
    case ArcStatus::kFound:
      return "found";
    case ArcStatus::kStartInCollision:
      return "start_in_collision";
    case ArcStatus::kGoalInCollision:
      return "goal_in_collision";
    case ArcStatus::kExhausted:
      return "no_path";
    case ArcStatus::kBudgetSpent:
      return "budget_spent";
  }
  return "?";
}

ArcResult EuclideanArcPlanner::plan(const ArcQuery& q, const StopCondition&) const {
  ArcResult r;
  const Vec2d a(q.from.x, q.from.y);
  const Vec2d d = q.to - a;
  r.status = ArcStatus::kFound;
  r.length = r.cost = d.norm();
  const double bearing = r.length > 0 ? std::atan2(d.y(), d.x()) : q.from.yaw;
  r.arrival = {q.to.x(), q.to.y(), q.to_yaw.value_or(bearing)};
  r.path = {{q.from.x, q.from.y, bearing, false}, {q.to.x(), q.to.y(), r.arrival.yaw, false}};
  return r;
}

void ArcPlanner::lower_bounds(const Vec2d& from, std::span<const Vec2d> targets,
                              std::span<double> out) const {
  if (targets.size() != out.size())
    throw std::invalid_argument("ArcPlanner::lower_bounds: targets and out differ in size");
  for (std::size_t k = 0; k < targets.size(); ++k) out[k] = lower_bound(from, targets[k]);
}

}  // namespace scantour
