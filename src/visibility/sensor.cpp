// The sensor's reach and the quality of what it records: one rule for the stops and the drive.

#include <algorithm>
#include <cmath>

#include "scantour/visibility/drive_observation.hpp"
#include "scantour/visibility/viewpoints.hpp"

namespace scantour::visibility {

SensorReach SensorReach::from_scenario(const Scenario& s) {
  SensorReach r;
  r.sensor_height = s.sensor.height;
  r.max_range = s.sensor.max_range;
  r.min_elevation = s.sensor.min_elevation;
  r.max_elevation = s.sensor.max_elevation;
  r.max_incidence = s.sensor.max_incidence;
  r.max_point_spacing = s.sensor.max_point_spacing;
  r.angular_resolution = s.sensor.angular_resolution;
  r.surface_tolerance = s.sensor.surface_tolerance;
  return r;
}

ViewQuality SensorReach::quality(const Vec3d& d, const std::optional<Vec3d>& normal,
                                 double along) const {
  ViewQuality q;
  const double range = d.norm();
  double cos_inc = 1.0;
  if (normal && range > 1e-9) {
    cos_inc = std::min(1.0, std::abs(normal->dot(d) / range));
    q.incidence = std::acos(cos_inc);
  }
  const double across = range * angular_resolution / std::max(cos_inc, 1e-3);
  q.spacing = std::max(across, along);
  return q;
}

bool SensorReach::within_limits(const ViewQuality& q) const {
  if (max_incidence && q.incidence >= 0.0 && q.incidence > *max_incidence) return false;
  if (max_point_spacing && !(q.spacing <= *max_point_spacing)) return false;
  return true;
}

std::optional<Vec3d> poi_normal(const density::OccupancyMap& map, const Vec3d& poi,
                                const std::optional<Vec3d>& given) {
  if (const auto u = given ? unit_vector(*given) : std::nullopt) return u;
  return estimate_normal(map, poi, 2.5 * map.resolution());
}

}  // namespace scantour::visibility
