// What a plan's GIS files hold beyond plan.json (plan_layers.hpp): plan.gpkg's layers, heights,
// compass headings and arrival times.

#include "plan_layers.hpp"

#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>

#include "scantour/core/duration.hpp"

namespace scantour::io::detail {
namespace {

using planner::MapJob;
using planner::Plan;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The ids apart by commas (no spaces), which every GIS format holds as one text.
std::string comma_list(const std::vector<std::string>& ids) {
  std::string s;
  for (const auto& id : ids) s += (s.empty() ? "" : ",") + id;
  return s;
}

GisValue number_or_null(double v) {
  return std::isfinite(v) ? GisValue(v) : GisValue();
}

long long count(std::size_t k) {
  return static_cast<long long>(k);
}

/// The route layer: one LineString per gear stretch of each leg. A leg drives the poses from
/// first_pose - 1 (first_pose for the first leg) to last_pose; a segment's gear is its later
/// pose's (PathPose::reverse).
GisLayer route_layer(const Plan& plan, const MapJob& job, const std::vector<double>& z) {
  GisLayer layer{"route",
                 true,
                 {{"leg", GisType::kInteger},
                  {"gear", GisType::kText},
                  {"shift", GisType::kInteger},
                  {"length_m", GisType::kReal},
                  {"planned", GisType::kInteger}},
                 {}};
  const Vec3d& o = job.origin;
  // Heights where the grid gives them (drive_heights), else the local origin's.
  auto point = [&](std::size_t i) {
    return Vec3d(plan.drive[i].x + o.x(), plan.drive[i].y + o.y(),
                 std::isfinite(z[i]) ? z[i] : o.z());
  };
  for (std::size_t l = 0; l < plan.legs.size(); ++l) {
    const planner::PlanLeg& leg = plan.legs[l];
    const std::size_t from = l == 0 || leg.first_pose == 0 ? leg.first_pose : leg.first_pose - 1;
    if (leg.last_pose >= plan.drive.size() || from >= leg.last_pose) continue;
    std::size_t begin = from;
    for (std::size_t j = from + 1; j <= leg.last_pose; ++j) {
      const bool reverse = plan.drive[j].reverse;
      if (j < leg.last_pose && plan.drive[j + 1].reverse == reverse) continue;
      GisFeature f;
      double length = 0.0;
      for (std::size_t i = begin; i <= j; ++i) {
        f.points.push_back(point(i));
        if (i > begin) length += (f.points[i - begin] - f.points[i - begin - 1]).head<2>().norm();
      }
      f.values = {count(l + 1), std::string(reverse ? "reverse" : "forward"), GisValue(), length,
                  leg.planned ? 1LL : 0LL};
      layer.features.push_back(std::move(f));
      begin = j;
    }
  }
  return layer;
}

GisLayer stops_layer(const Plan& plan, const MapJob& job) {
  GisLayer layer{"stops",
                 false,
                 {{"order", GisType::kInteger},
                  {"viewpoint", GisType::kInteger},
                  {"arrival_s", GisType::kReal},
                  {"heading", GisType::kReal},
                  {"yaw_rad", GisType::kReal},
                  {"observes", GisType::kText}},
                 {}};
  const auto arrivals = stop_arrivals(plan, job);
  for (std::size_t k = 0; k < plan.stops.size(); ++k) {
    const planner::PlanStop& s = plan.stops[k];
    layer.features.push_back(
        {{s.sensor},
         {count(k + 1), static_cast<long long>(s.viewpoint),
          arrivals[k] ? GisValue(*arrivals[k]) : GisValue(), compass_degrees(s.arrival_yaw),
          s.arrival_yaw, comma_list(s.observes)}});
  }
  return layer;
}

/// How one POI is observed: at a stop (its order) or while driving, and from where.
struct Seen {
  bool driving = false;
  long long stop = 0;  ///< 1, 2, ... when at a stop
  Vec3d eye = Vec3d::Zero();
  double along = kNaN;
};

std::unordered_map<std::string, Seen> observed(const Plan& plan) {
  std::unordered_map<std::string, Seen> seen;
  if (plan.observe == ObserveMode::kDrive) {
    for (const auto& x : plan.observations)
      seen.emplace(x.poi, Seen{x.while_driving, x.stop >= 0 ? count(x.stop) + 1 : 0, x.eye,
                               x.while_driving ? x.along : kNaN});
  } else {
    for (std::size_t k = 0; k < plan.stops.size(); ++k)
      for (const auto& id : plan.stops[k].observes)
        seen.emplace(id, Seen{false, count(k + 1), plan.stops[k].sensor, kNaN});
  }
  return seen;
}

GisLayer pois_layer(const Plan& plan, const MapJob& job) {
  GisLayer layer{"pois",
                 false,
                 {{"id", GisType::kText},
                  {"status", GisType::kText},
                  {"how", GisType::kText},
                  {"stop", GisType::kInteger},
                  {"from_x", GisType::kReal},
                  {"from_y", GisType::kReal},
                  {"from_z", GisType::kReal},
                  {"along_m", GisType::kReal},
                  {"range_m", GisType::kReal},
                  {"reason", GisType::kText},
                  {"message", GisType::kText}},
                 {}};
  const auto seen = observed(plan);
  std::unordered_map<std::string, const planner::UnobservedPoi*> left;
  for (const auto& u : plan.unobserved) left.emplace(u.id, &u);
  for (const Poi& p : job.scenario.pois) {
    GisFeature f{{p.position}, {}};
    if (const auto it = seen.find(p.id); it != seen.end()) {
      const Seen& s = it->second;
      f.values = {p.id,
                  std::string("observed"),
                  std::string(s.driving ? "drive" : "stop"),
                  s.stop > 0 ? GisValue(s.stop) : GisValue(),
                  s.eye.x(),
                  s.eye.y(),
                  s.eye.z(),
                  number_or_null(s.along),
                  (p.position - s.eye).norm(),
                  GisValue(),
                  GisValue()};
    } else {
      // Observable but not planned: the time limit cut the tour short; unobservable otherwise.
      const auto u = left.find(p.id);
      const bool cut =
          u != left.end() && u->second->reason == planner::UnobservedReason::kTimeLimit;
      f.values = {
          p.id,
          std::string(cut ? "not_planned" : "unobservable"),
          GisValue(),
          GisValue(),
          GisValue(),
          GisValue(),
          GisValue(),
          GisValue(),
          GisValue(),
          u != left.end() ? GisValue(std::string(to_string(u->second->reason))) : GisValue(),
          u != left.end() ? GisValue(u->second->message) : GisValue()};
    }
    layer.features.push_back(std::move(f));
  }
  return layer;
}

/// Drive-by plans: a line from where the sensor was to the POI, for each POI seen while driving.
GisLayer observations_layer(const Plan& plan, const MapJob& job) {
  GisLayer layer{"observations",
                 true,
                 {{"poi", GisType::kText},
                  {"leg", GisType::kInteger},
                  {"along_m", GisType::kReal},
                  {"range_m", GisType::kReal},
                  {"heading", GisType::kReal},
                  {"yaw_rad", GisType::kReal},
                  {"incid_rad", GisType::kReal}},
                 {}};
  std::unordered_map<std::string, Vec3d> at;
  for (const Poi& p : job.scenario.pois) at.emplace(p.id, p.position);
  for (const auto& x : plan.observations) {
    const auto it = at.find(x.poi);
    if (!x.while_driving || it == at.end()) continue;
    layer.features.push_back(
        {{x.eye, it->second},
         {x.poi, x.leg >= 0 ? GisValue(static_cast<long long>(x.leg) + 1) : GisValue(), x.along,
          x.range, compass_degrees(x.yaw), x.yaw,
          x.incidence >= 0.0 ? GisValue(x.incidence) : GisValue()}});
  }
  return layer;
}

GisLayer start_layer(const MapJob& job) {
  const Pose2& s = job.scenario.start;
  GisLayer layer{
      "start",
      false,
      {{"heading", GisType::kReal}, {"yaw_rad", GisType::kReal}, {"end", GisType::kText}},
      {}};
  const double z = ground_height(job, {s.x, s.y});
  layer.features.push_back(
      {{Vec3d(s.x, s.y, std::isfinite(z) ? z : job.origin.z())},
       {compass_degrees(s.yaw), s.yaw,
        std::string(job.scenario.end == TourEnd::kAnywhere ? "anywhere" : "start")}});
  return layer;
}

}  // namespace

double compass_degrees(double yaw) {
  double d = std::fmod(90.0 - yaw * 180.0 / M_PI, 360.0);
  if (d < 0.0) d += 360.0;
  d = std::round(d * 1e9) / 1e9;        // 10, not 9.99999999999997, for a yaw of 80 degrees
  if (d >= 360.0 || d == 0.0) d = 0.0;  // no 360 from rounding, no -0
  return d;
}

double ground_height(const MapJob& job, const Vec2d& scan_xy) {
  if (!job.grid) return kNaN;
  const density::NavigabilityGrid& g = *job.grid;
  const Vec2d p = scan_xy - job.origin.head<2>();
  const GridGeometry& geo = g.geometry();
  const double fi = std::floor((p.x() - geo.x0) / geo.resolution);
  const double fj = std::floor((p.y() - geo.y0) / geo.resolution);
  if (!std::isfinite(fi) || !std::isfinite(fj) || std::abs(fi) > 1e9 || std::abs(fj) > 1e9)
    return kNaN;
  const int ci = static_cast<int>(fi), cj = static_cast<int>(fj);
  // The cell, then rings of cells around it: the nearest ring with ground, its nearest cell.
  for (int r = 0; r <= 5; ++r) {
    double best = kNaN, best_d = std::numeric_limits<double>::infinity();
    for (int j = cj - r; j <= cj + r; ++j)
      for (int i = ci - r; i <= ci + r; ++i) {
        if (std::max(std::abs(i - ci), std::abs(j - cj)) != r || !geo.contains(i, j)) continue;
        const float h = g.ground(i, j);
        const double d = (geo.center(i, j) - p).squaredNorm();
        if (std::isfinite(h) && d < best_d) {
          best = h;
          best_d = d;
        }
      }
    if (std::isfinite(best)) return best + job.origin.z();
  }
  return kNaN;
}

std::vector<double> drive_heights(const Plan& plan, const MapJob& job) {
  const Vec2d o = job.origin.head<2>();
  std::vector<double> z;
  z.reserve(plan.drive.size());
  for (const auto& p : plan.drive) z.push_back(ground_height(job, Vec2d(p.x, p.y) + o));
  // Where no ground is near: the height of the pose before, or of the first pose with one.
  for (std::size_t i = 1; i < z.size(); ++i)
    if (!std::isfinite(z[i])) z[i] = z[i - 1];
  for (std::size_t i = z.size(); i-- > 1;)
    if (!std::isfinite(z[i - 1])) z[i - 1] = z[i];
  return z;
}

std::vector<std::optional<double>> stop_arrivals(const Plan& plan, const MapJob& job) {
  std::vector<std::optional<double>> arrival(plan.stops.size());
  const double stop_seconds = DurationModel::from(job.scenario).stop_seconds;
  // Each leg enters the next stop or the next pass-by viewpoint (drive-by plans), whichever its
  // last pose is at; the leg back to the start neither.
  std::size_t s = 0, p = 0;
  double t = 0.0;
  bool estimated = false;
  for (const planner::PlanLeg& leg : plan.legs) {
    if (leg.last_pose >= plan.drive.size())
      return std::vector<std::optional<double>>(arrival.size());
    t += leg.duration;
    estimated = estimated || !leg.planned;
    const Vec2d end =
        Vec2d(plan.drive[leg.last_pose].x, plan.drive[leg.last_pose].y) + job.origin.head<2>();
    const double to_stop =
        s < plan.stops.size() ? (plan.stops[s].sensor.head<2>() - end).norm() : kNaN;
    const double to_pass =
        p < plan.pass_by.size() ? (plan.pass_by[p].sensor.head<2>() - end).norm() : kNaN;
    if (std::isfinite(to_stop) && !(to_pass < to_stop) && to_stop < 1e-3) {
      if (!estimated) arrival[s] = t;
      t += stop_seconds;
      ++s;
    } else if (std::isfinite(to_pass) && to_pass < 1e-3) {
      ++p;
    }
  }
  if (s != plan.stops.size()) return std::vector<std::optional<double>>(arrival.size());
  return arrival;
}

std::vector<GisLayer> plan_layers(const Plan& plan, const MapJob& job) {
  const std::vector<double> z = drive_heights(plan, job);
  std::vector<GisLayer> layers;
  layers.push_back(route_layer(plan, job, z));
  layers.push_back(stops_layer(plan, job));
  layers.push_back(pois_layer(plan, job));
  layers.push_back(observations_layer(plan, job));
  layers.push_back(start_layer(job));
  return layers;
}

GisCrs plan_crs(const MapJob& job) {
  GisCrs crs;
  crs.epsg = job.scenario.epsg;
  crs.local_name = "scantour scan frame (not georeferenced)";
  return crs;
}

}  // namespace scantour::io::detail
