#include "scantour/core/scenario.hpp"

#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <tuple>

namespace scantour {
namespace {

std::string num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

Status need_positive(const char* key, double v) {
  if (!std::isfinite(v) || v <= 0.0)
    return Status::Invalid(std::string(key) + " must be a finite number > 0 (got " + num(v) + ")");
  return Status::Ok();
}

/// need_positive, and not a denormal number (for values with no physical floor of their own).
Status need_normal(const char* key, double v) {
  if (auto s = need_positive(key, v); !s.ok()) return s;
  if (v < std::numeric_limits<double>::min())
    return Status::Invalid(std::string(key) + " must be at least " +
                           num(std::numeric_limits<double>::min()) + " (got " + num(v) +
                           ", a denormal number)");
  return Status::Ok();
}

/// At least `lo` (a value below any vehicle or scanner: denormal ones included), `unit` named.
Status need_at_least(const char* key, double v, double lo, double hi, const char* unit) {
  if (!(v >= lo))
    return Status::Invalid(std::string(key) + " must be within [" + num(lo) + ", " + num(hi) +
                           "] " + unit + " (got " + num(v) + ")");
  return Status::Ok();
}

Status need_finite(const std::string& key, double v) {
  if (!std::isfinite(v)) return Status::Invalid(key + " must be finite (got " + num(v) + ")");
  return Status::Ok();
}

}  // namespace

Status VehicleParams::validate() const {
  for (auto [k, v] : {std::pair{"vehicle.length", length},
                      {"vehicle.width", width},
                      {"vehicle.height", height},
                      {"vehicle.min_turning_radius", min_turning_radius}}) {
    if (auto s = need_positive(k, v); !s.ok()) return s;
  }
  if (length > 50.0 || width > 20.0)
    return Status::Invalid("vehicle.length/width: " + num(length) + " x " + num(width) +
                           " m is not a road vehicle (limit 50 x 20 m)");
  if (height > 10.0)
    return Status::Invalid("vehicle.height must be at most 10 m (got " + num(height) + ")");
  // Below a centimetre no vehicle carries a scanner (denormal sizes such as 1e-308 were taken).
  for (auto [k, v, hi] : {std::tuple{"vehicle.length", length, 50.0},
                          {"vehicle.width", width, 20.0},
                          {"vehicle.height", height, 10.0}})
    if (auto s = need_at_least(k, v, kMinVehicleSize, hi, "m"); !s.ok()) return s;
  // The drive's curves (OMPL's Reeds-Shepp and Dubins) are solved in units of the radius: below a
  // millimetre they fail OMPL's own assertions (SIGABRT) on maps of a few metres.
  if (min_turning_radius < kMinTurningRadius || min_turning_radius > 1000.0)
    return Status::Invalid("vehicle.min_turning_radius must be within [" + num(kMinTurningRadius) +
                           ", 1000] m (got " + num(min_turning_radius) +
                           "): the drive's curves are computed in units of it");
  if (auto s = need_positive("vehicle.speed", speed); !s.ok()) return s;
  if (speed > 50.0)
    return Status::Invalid("vehicle.speed must be at most 50 m/s (got " + num(speed) + ")");
  if (auto s = need_at_least("vehicle.speed", speed, 0.01, 50.0, "m/s"); !s.ok()) return s;
  if (max_reverse) {
    if (auto s = need_normal("vehicle.max_reverse", *max_reverse); !s.ok()) return s;
    if (*max_reverse > 1e4)
      return Status::Invalid("vehicle.max_reverse must be at most 10000 m (got " +
                             num(*max_reverse) + "; leave it out for no limit)");
  }
  if (!std::isfinite(reverse_cost) || reverse_cost < 0.0 || reverse_cost > 1e6)
    return Status::Invalid("vehicle.reverse_cost must be a finite number within [0, 1e6] (got " +
                           num(reverse_cost) + ")");
  return Status::Ok();
}

Status SensorParams::validate() const {
  if (auto s = need_positive("sensor.height", height); !s.ok()) return s;
  if (height > 20.0)
    return Status::Invalid("sensor.height must be at most 20 m (got " + num(height) + ")");
  if (auto s = need_at_least("sensor.height", height, 0.01, 20.0, "m"); !s.ok()) return s;
  if (auto s = need_positive("sensor.max_range", max_range); !s.ok()) return s;
  if (max_range > kMaxSensorRange)
    return Status::Invalid("sensor.max_range must be at most " + num(kMaxSensorRange) + " m (got " +
                           num(max_range) + ")");
  if (auto s = need_at_least("sensor.max_range", max_range, 0.01, kMaxSensorRange, "m"); !s.ok())
    return s;
  if (min_elevation && (!std::isfinite(*min_elevation) || std::abs(*min_elevation) > 1.5708))
    return Status::Invalid("sensor.min_elevation must be within [-pi/2, pi/2] rad (got " +
                           num(*min_elevation) + ")");
  if (max_elevation && (!std::isfinite(*max_elevation) || std::abs(*max_elevation) > 1.5708))
    return Status::Invalid("sensor.max_elevation must be within [-pi/2, pi/2] rad (got " +
                           num(*max_elevation) + ")");
  if (min_elevation && max_elevation && *min_elevation >= *max_elevation)
    return Status::Invalid("sensor.min_elevation must be below sensor.max_elevation");
  if (auto s = need_positive("sensor.sample_spacing", sample_spacing); !s.ok()) return s;
  if (sample_spacing < 0.01 || sample_spacing > 100.0)
    return Status::Invalid("sensor.sample_spacing must be within [0.01, 100] m (got " +
                           num(sample_spacing) + ")");
  if (max_incidence &&
      (!std::isfinite(*max_incidence) || *max_incidence <= 0.0 || *max_incidence > 1.5708))
    return Status::Invalid("sensor.max_incidence must be within (0, pi/2] rad (got " +
                           num(*max_incidence) + ")");
  if (max_point_spacing)
    if (auto s = need_normal("sensor.max_point_spacing", *max_point_spacing); !s.ok()) return s;
  if (max_point_spacing && *max_point_spacing > 100.0)
    return Status::Invalid("sensor.max_point_spacing must be at most 100 m (got " +
                           num(*max_point_spacing) + ")");
  if (auto s = need_positive("sensor.angular_resolution", angular_resolution); !s.ok()) return s;
  if (angular_resolution > 0.5)
    return Status::Invalid("sensor.angular_resolution must be at most 0.5 rad (got " +
                           num(angular_resolution) + ")");
  // A microradian is finer than any scanner's beams; a line a hundred seconds slower than any.
  if (auto s = need_at_least("sensor.angular_resolution", angular_resolution, 1e-6, 0.5, "rad");
      !s.ok())
    return s;
  if (auto s = need_positive("sensor.line_rate", line_rate); !s.ok()) return s;
  if (line_rate > 1e4)
    return Status::Invalid("sensor.line_rate must be at most 10000 Hz (got " + num(line_rate) +
                           ")");
  if (auto s = need_at_least("sensor.line_rate", line_rate, 0.01, 1e4, "Hz"); !s.ok()) return s;
  if (surface_tolerance && (!std::isfinite(*surface_tolerance) || !(*surface_tolerance >= 0.0) ||
                            (*surface_tolerance > 0.0 && !std::isnormal(*surface_tolerance))))
    return Status::Invalid(
        "sensor.surface_tolerance must be a finite distance >= 0 m, and not a denormal "
        "number (got " +
        num(*surface_tolerance) + ")");
  return Status::Ok();
}

const char* to_string(ObserveMode m) {
  return m == ObserveMode::kDrive ? "drive" : "stops";
}

Status MapParams::validate() const {
  if (auto s = need_positive("map.resolution", resolution); !s.ok()) return s;
  if (resolution < 0.01 || resolution > 5.0)
    return Status::Invalid("map.resolution must be within [0.01, 5] m (got " + num(resolution) +
                           ")");
  if (!std::isfinite(max_ground_slope) || max_ground_slope <= 0.0 || max_ground_slope >= 1.5)
    return Status::Invalid("map.max_ground_slope must be within (0, 1.5) rad (got " +
                           num(max_ground_slope) + ")");
  if (!std::isfinite(max_step) || max_step < 0.0 || max_step > 1.0)
    return Status::Invalid("map.max_step must be within [0, 1] m (got " + num(max_step) + ")");
  if (!std::isfinite(fill_radius) || fill_radius < 0.0 || fill_radius > 10.0)
    return Status::Invalid("map.fill_radius must be within [0, 10] m (got " + num(fill_radius) +
                           ")");
  if (sensor_origin && !sensor_origin->allFinite())
    return Status::Invalid("map.sensor_origin must be finite");
  if (!std::isfinite(beam_spacing) || !(beam_spacing >= std::numeric_limits<double>::min()) ||
      beam_spacing > 0.2)
    return Status::Invalid("map.beam_spacing must be within (0, 0.2] rad (got " +
                           num(beam_spacing) + ")");
  if (self_radius && (!std::isfinite(*self_radius) || *self_radius < 0.0 || *self_radius > 20.0))
    return Status::Invalid("map.self_radius must be within [0, 20] m (got " + num(*self_radius) +
                           ")");
  if (!std::isfinite(max_gap) || max_gap < 0.0 || max_gap > 50.0)
    return Status::Invalid("map.max_gap must be within [0, 50] m (got " + num(max_gap) + ")");
  if (max_voxels && (*max_voxels < 1 || *max_voxels > kMaxVoxelsCap))
    return Status::Invalid("map.max_voxels must be within [1, " + std::to_string(kMaxVoxelsCap) +
                           "] (got " + std::to_string(*max_voxels) +
                           "; each voxel takes memory in every map stage)");
  return Status::Ok();
}

const char* to_string(MapParams::Ground g) {
  switch (g) {
    case MapParams::Ground::kScan:
      return "scan";
    case MapParams::Ground::kSweep:
      return "sweep";
    case MapParams::Ground::kAuto:
      break;
  }
  return "auto";
}

bool inside_polygon(const std::vector<Vec2d>& poly, const Vec2d& p) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2d& a = poly[i];
    const Vec2d& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

const char* to_string(TourEnd e) {
  return e == TourEnd::kAnywhere ? "anywhere" : "start";
}

Status TimeParams::validate() const {
  for (auto [k, v] :
       {std::pair{"time.survey_speed", survey_speed}, {"time.transit_speed", transit_speed}}) {
    if (!v) continue;
    if (auto s = need_positive(k, *v); !s.ok()) return s;
    if (auto s = need_at_least(k, *v, 1e-3, 100.0, "m/s"); !s.ok()) return s;
    if (*v > 100.0)
      return Status::Invalid(std::string(k) + " must be within [0.001, 100] m/s (got " + num(*v) +
                             ")");
  }
  for (auto [k, v] : {std::pair{"time.stop_seconds", stop_seconds},
                      {"time.gear_change_seconds", gear_change_seconds},
                      {"time.shift_overhead_seconds", shift_overhead_seconds}})
    if (!std::isfinite(v) || v < 0.0)
      return Status::Invalid(std::string(k) + " must be a finite number >= 0 (s; got " + num(v) +
                             ")");
  return Status::Ok();
}

Status FleetVehicle::validate(const std::string& key) const {
  if (id.empty()) return Status::Invalid(key + ".id must not be empty");
  for (const auto& [k, v] : {std::pair<const char*, double>{"depot.x", depot.x},
                             {"depot.y", depot.y},
                             {"depot.yaw", depot.yaw}})
    if (auto s = need_finite(key + "." + k, v); !s.ok()) return s;
  if (end && !(std::isfinite(end->x) && std::isfinite(end->y) && std::isfinite(end->yaw)))
    return Status::Invalid(key + ".end must be finite (x, y, yaw)");
  if (!std::isfinite(max_shift_seconds) || max_shift_seconds <= 0.0)
    return Status::Invalid(key + ".max_shift_seconds must be a finite number > 0 (got " +
                           num(max_shift_seconds) + ")");
  if (shifts < 1 || shifts > 10000)
    return Status::Invalid(key + ".shifts must be a whole number from 1 to 10000 (got " +
                           std::to_string(shifts) + ")");
  return vehicle.validate();
}

namespace {

/// The first field in which a fleet vehicle differs from the scenario's vehicle, or "".
std::string differs(const VehicleParams& a, const VehicleParams& b) {
  if (a.length != b.length) return "length";
  if (a.width != b.width) return "width";
  if (a.height != b.height) return "height";
  if (a.min_turning_radius != b.min_turning_radius) return "min_turning_radius";
  if (a.can_reverse != b.can_reverse) return "can_reverse";
  if (a.speed != b.speed) return "speed";
  if (a.max_reverse != b.max_reverse) return "max_reverse";
  if (a.reverse_cost != b.reverse_cost) return "reverse_cost";
  return "";
}

Status validate_fleet(const Scenario& sc) {
  std::set<std::string> ids;
  for (std::size_t i = 0; i < sc.vehicles.size(); ++i) {
    const FleetVehicle& v = sc.vehicles[i];
    const std::string key = "vehicles[" + std::to_string(i) + "]";
    if (auto s = v.validate(key); !s.ok()) return s;
    if (!ids.insert(v.id).second) return Status::Invalid(key + ".id '" + v.id + "' is used twice");
    if (const std::string f = differs(v.vehicle, sc.vehicle); !f.empty())
      return Status::Unsupported(key + "." + f + " differs from vehicle." + f +
                                 ": every vehicle of the fleet shares the scenario's vehicle "
                                 "(footprint, turning radius, speed) for now; give it under "
                                 "vehicle: instead");
  }
  return Status::Ok();
}

}  // namespace

Status Scenario::validate() const {
  if (auto s = vehicle.validate(); !s.ok()) return s;
  if (auto s = time.validate(); !s.ok()) return s;
  if (auto s = sensor.validate(); !s.ok()) return s;
  if (auto s = map.validate(); !s.ok()) return s;
  if (auto s = need_finite("start.x", start.x); !s.ok()) return s;
  if (auto s = need_finite("start.y", start.y); !s.ok()) return s;
  if (auto s = need_finite("start.yaw", start.yaw); !s.ok()) return s;
  if (epsg && (*epsg <= 0 || *epsg > 999999))
    return Status::Invalid("epsg must be a positive EPSG code (got " + std::to_string(*epsg) + ")");
  if (pois.empty()) return Status::Invalid("pois: the scenario lists no point of interest");
  std::set<std::string> ids;
  for (std::size_t i = 0; i < pois.size(); ++i) {
    const Poi& p = pois[i];
    const std::string key = "pois[" + std::to_string(i) + "]";
    if (p.id.empty()) return Status::Invalid(key + ".id must not be empty");
    if (!ids.insert(p.id).second) return Status::Invalid(key + ".id '" + p.id + "' is used twice");
    for (int a = 0; a < 3; ++a) {
      if (auto s = need_finite(key + "." + "xyz"[a], p.position[a]); !s.ok()) return s;
    }
    // A direction at any scale ([1e308, 1e308, 0] and [1e-154, 1e-154, 0] are [1, 1, 0]):
    // unit_vector() normalises it without overflow or underflow.
    if (p.normal && !unit_vector(*p.normal))
      return Status::Invalid(key + ".normal must be a non-zero finite vector [nx, ny, nz]");
    if (p.priority && (!std::isfinite(*p.priority) || *p.priority < 0.0))
      return Status::Invalid(key + ".priority must be a finite number >= 0 (got " +
                             num(*p.priority) + ")");
  }
  if (auto s = validate_fleet(*this); !s.ok()) return s;
  for (std::size_t i = 0; i < zones.size(); ++i) {
    const Zone& z = zones[i];
    const std::string key = "zones[" + std::to_string(i) + "]";
    if (!std::isfinite(z.utility) || z.utility < 0.0 || z.utility > 1.0)
      return Status::Invalid(key + ".utility must be within [0, 1] (got " + num(z.utility) + ")");
    if (z.polygon.size() < 3)
      return Status::Invalid(key + ".polygon needs at least 3 corners (got " +
                             std::to_string(z.polygon.size()) + ")");
    for (const Vec2d& c : z.polygon)
      if (!c.allFinite()) return Status::Invalid(key + ".polygon has a corner that is not finite");
  }
  return Status::Ok();
}

Status Scenario::validate_against(const Box3d& b, double margin) const {
  if (b.empty()) return Status::Invalid("the scan has no points to check the scenario against");
  Box3d grown = b;
  grown.min.array() -= margin;
  grown.max.array() += margin;
  auto where = [&](const Vec3d& p) {
    return "(" + num(p.x()) + ", " + num(p.y()) + ", " + num(p.z()) + ")";
  };
  const Vec3d s(start.x, start.y, 0.5 * (b.min.z() + b.max.z()));
  if (!grown.contains(s))
    return Status::Invalid("start " + where(s) + " lies more than " + num(margin) +
                           " m outside the scan's bounds");
  for (const Poi& p : pois) {
    if (!grown.contains(p.position))
      return Status::Invalid("POI '" + p.id + "' at " + where(p.position) + " lies more than " +
                             num(margin) + " m outside the scan's bounds " + where(b.min) + " .. " +
                             where(b.max));
  }
  return Status::Ok();
}

}  // namespace scantour
