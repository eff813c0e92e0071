#include "scantour/core/duration.hpp"

#include <cmath>

namespace scantour {

PathMotion measure_path(std::span<const PathPose> path) {
  PathMotion m;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double d = std::hypot(path[i].x - path[i - 1].x, path[i].y - path[i - 1].y);
    (path[i].reverse ? m.reverse : m.forward) += d;
    if (i >= 2 && path[i].reverse != path[i - 1].reverse) ++m.gear_changes;
  }
  return m;
}

DurationModel DurationModel::from(const Scenario& s) {
  DurationModel d;
  d.survey_speed = s.time.survey_speed.value_or(s.vehicle.speed);
  d.transit_speed = s.time.transit_speed.value_or(d.survey_speed);
  d.stop_seconds = s.time.stop_seconds;
  d.gear_change_seconds = s.time.gear_change_seconds;
  d.shift_overhead_seconds = s.time.shift_overhead_seconds;
  return d;
}

double DurationModel::drive_seconds(const PathMotion& m, bool surveying) const {
  return m.length() / speed(surveying) + m.gear_changes * gear_change_seconds;
}

}  // namespace scantour
