// The plan's files (io/plan_files.hpp): plan.json, waypoints.csv, plan.gpkg (its layers:
// plan_layers.cpp; GDAL: gpkg_writer.cpp), route.geojson, route.gpx, plan.png, plan.svg and
// timings.json.

#include "scantour/io/plan_files.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <unordered_map>

#include "gpkg_writer.hpp"
#include "plan_layers.hpp"
#include "scantour/core/text.hpp"
#include "scantour/core/version.hpp"
#include "scantour/io/georef.hpp"
#include "scantour/io/map_sheets.hpp"

namespace scantour::io {
namespace {

using planner::Plan;

/// `s` for XML text and attributes: valid UTF-8 without control characters (safe_text), the
/// five special characters as entities.
std::string xml_escape(const std::string& raw) {
  const std::string s = safe_text(raw);
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

/// A GPX point's height: `<ele>` in metres, 3 decimals; nothing when it is not known.
std::string gpx_ele(double z) {
  if (!std::isfinite(z)) return "";
  z = std::round(z * 1000.0) / 1000.0;
  if (z == 0.0) z = 0.0;  // no "-0.000"
  std::ostringstream e;
  e << std::fixed << std::setprecision(3) << "<ele>" << z << "</ele>";
  return e.str();
}

/// GPX 1.1: the stops as waypoints and as a route (in order), the drive as a track with one
/// segment per gear stretch. Longitude and latitude in degrees, 8 decimals (about 1 mm); each
/// point's `ele` the ground's height under it (`drive_z`, `stop_z`: the scan's z, m).
std::string plan_gpx(const planner::Plan& plan, const std::string& name,
                     const std::vector<Vec2d>& drive, const std::vector<double>& drive_z,
                     const std::vector<Vec2d>& stops, const std::vector<double>& stop_z) {
  std::ostringstream x;
  x << std::fixed << std::setprecision(8);
  auto at = [&](const Vec2d& p) {
    std::ostringstream a;
    a << std::fixed << std::setprecision(8) << "lat=\"" << p.y() << "\" lon=\"" << p.x() << "\"";
    return a.str();
  };
  auto trkpt = [&](std::size_t i) {
    const std::string e = gpx_ele(drive_z[i]);
    return "   <trkpt " + at(drive[i]) + (e.empty() ? "/>\n" : ">" + e + "</trkpt>\n");
  };
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<gpx version=\"1.1\" creator=\"scantour " << kVersion
    << "\" xmlns=\"http://www.topografix.com/GPX/1/1\">\n"
    << " <metadata><name>" << xml_escape(name) << "</name><desc>"
    << count_text(plan.stops.size(), "stop") << ", " << std::setprecision(2) << plan.length
    << " m</desc></metadata>\n";
  std::vector<std::string> labels;
  for (std::size_t k = 0; k < plan.stops.size(); ++k) {
    std::string obs;
    for (const auto& id : plan.stops[k].observes) obs += (obs.empty() ? "" : " ") + id;
    labels.push_back(xml_escape(obs));
    x << " <wpt " << at(stops[k]) << ">" << gpx_ele(stop_z[k]) << "<name>" << k + 1
      << "</name><desc>observes " << labels[k] << "</desc><sym>Flag</sym></wpt>\n";
  }
  x << " <rte><name>stops in order</name>\n";
  for (std::size_t k = 0; k < plan.stops.size(); ++k)
    x << "  <rtept " << at(stops[k]) << ">" << gpx_ele(stop_z[k]) << "<name>" << k + 1
      << "</name></rtept>\n";
  x << " </rte>\n <trk><name>drive</name><desc>one segment per gear stretch</desc>\n";
  for (std::size_t i = 0; i < drive.size(); ++i) {
    // A pose's gear is that of the stretch ending at it; a new segment starts where it changes.
    if (i == 0 || (i > 1 && plan.drive[i].reverse != plan.drive[i - 1].reverse)) {
      if (i > 0) x << "  </trkseg>\n";
      x << "  <trkseg>\n";
      if (i > 0) x << trkpt(i - 1);
    }
    x << trkpt(i);
  }
  if (!drive.empty()) x << "  </trkseg>\n";
  x << " </trk>\n</gpx>\n";
  return x.str();
}

/// A FeatureCollection of one geometry type, as RFC 7946 wants it (WGS 84), with the source CRS
/// named aside.
std::string feature_collection(nlohmann::json features, const Georeference& g) {
  nlohmann::json geo = {{"type", "FeatureCollection"}, {"features", std::move(features)}};
  geo["scantour_source_crs"] =
      "EPSG:" + std::to_string(g.epsg()) + " (" + g.name() + "), reprojected to WGS 84 by PROJ";
  return json_text(geo, 1) + "\n";
}

nlohmann::json point_feature(nlohmann::json properties, const Vec2d& p) {
  return {{"type", "Feature"},
          {"properties", std::move(properties)},
          {"geometry", {{"type", "Point"}, {"coordinates", {p.x(), p.y()}}}}};
}

/// route.geojson (the drive: LineStrings only), stops.geojson (the start and the stops:
/// Points) and, for drive-by plans, observations.geojson (Points): one geometry type a file,
/// so that GDAL writes each to a Shapefile. Only when the scenario names its CRS (an `epsg`
/// code): GeoJSON without a `crs` member is read as WGS 84, which a scan's local frame is not.
Status add_geo_files(OutputSet& out, const planner::Plan& plan, const planner::MapJob& job) {
  if (!job.scenario.epsg) return Status::Ok();
  const Vec3d& o = job.origin;
  std::vector<Vec2d> drive_xy, stop_xy, seen_xy;
  for (const auto& p : plan.drive) drive_xy.emplace_back(p.x + o.x(), p.y + o.y());
  stop_xy.emplace_back(job.scenario.start.x, job.scenario.start.y);
  for (const auto& st : plan.stops) stop_xy.push_back(st.sensor.head<2>());
  for (const auto& x : plan.observations)
    if (x.while_driving) seen_xy.push_back(x.eye.head<2>());
  auto g = Georeference::from_epsg(*job.scenario.epsg);
  if (!g.ok()) return g.status().with_context("the scenario's epsg");
  auto d = g->to_lon_lat(drive_xy);
  if (!d.ok()) return d.status().with_context("the drive");
  auto st = g->to_lon_lat(stop_xy);
  if (!st.ok()) return st.status().with_context("the stops");
  auto se = g->to_lon_lat(seen_xy);
  if (!se.ok()) return se.status().with_context("the observation points");
  nlohmann::json coords = nlohmann::json::array();
  for (const Vec2d& p : *d) coords.push_back({p.x(), p.y()});
  nlohmann::json route = nlohmann::json::array();
  route.push_back({{"type", "Feature"},
                   {"properties", {{"kind", "drive"}, {"length_m", plan.length}}},
                   {"geometry", {{"type", "LineString"}, {"coordinates", coords}}}});
  out.add("route.geojson", feature_collection(std::move(route), *g));
  // The start first (order 0), then the stops in driving order; `observes` as one text (ids
  // apart by spaces), which every GIS format can hold.
  nlohmann::json stops = nlohmann::json::array();
  stops.push_back(point_feature({{"kind", "start"}, {"order", 0}, {"observes", ""}}, (*st)[0]));
  for (std::size_t k = 0; k < plan.stops.size(); ++k) {
    std::string obs;
    for (const auto& id : plan.stops[k].observes) obs += (obs.empty() ? "" : " ") + id;
    stops.push_back(
        point_feature({{"kind", "stop"}, {"order", k + 1}, {"observes", obs}}, (*st)[k + 1]));
  }
  out.add("stops.geojson", feature_collection(std::move(stops), *g));
  std::vector<double> stop_z;
  for (const auto& s : plan.stops) stop_z.push_back(detail::ground_height(job, s.sensor.head<2>()));
  out.add("route.gpx", plan_gpx(plan, job.scenario.name, *d, detail::drive_heights(plan, job),
                                std::vector<Vec2d>(st->begin() + 1, st->end()), stop_z));
  if (plan.observe != ObserveMode::kDrive) return Status::Ok();
  // Drive-by plans: where along the drive each POI seen while driving is observed.
  nlohmann::json seen = nlohmann::json::array();
  for (std::size_t k = 0, m = 0; k < plan.observations.size(); ++k) {
    const auto& x = plan.observations[k];
    if (!x.while_driving) continue;
    seen.push_back(point_feature(
        {{"kind", "observation"}, {"poi", x.poi}, {"along_m", x.along}, {"range_m", x.range}},
        (*se)[m++]));
  }
  out.add("observations.geojson", feature_collection(std::move(seen), *g));
  return Status::Ok();
}

}  // namespace

std::vector<std::string> plan_file_names(const Scenario& scenario, ObserveMode observe,
                                         const PictureOptions& pictures) {
  std::vector<std::string> names = {"plan.json", "waypoints.csv", "plan.gpkg"};
  if (scenario.epsg) {
    names.insert(names.end(), {"route.geojson", "stops.geojson"});
    if (observe == ObserveMode::kDrive) names.push_back("observations.geojson");
    names.push_back("route.gpx");
  }
  names.insert(names.end(), {"plan.png", "plan.svg"});
  if (pictures.any_sheets()) names.push_back("plan-sheets.png");
  for (int r = 1; r <= pictures.sheets; ++r)
    for (int c = 1; c <= pictures.sheets; ++c)
      names.push_back("plan-sheet-r" + std::to_string(r) + "c" + std::to_string(c) + ".png");
  return names;
}

Status check_plan_folder(const std::string& dir, Overwrite overwrite, const Scenario& scenario,
                         ObserveMode observe, const PictureOptions& pictures) {
  OutputSet out(dir, overwrite);
  for (const auto& name : plan_file_names(scenario, observe, pictures)) out.expect(name);
  if (pictures.sheets <= 0 && pictures.sheet_size > 0.0 && overwrite == Overwrite::kNo) {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("plan-sheet-", 0) == 0)
        return Status::Invalid(dir + "/" + name +
                               ": exists (map sheets would be written beside it); give "
                               "--overwrite or another folder");
    }
  }
  return out.check();
}

std::string timings_json(const planner::Plan& plan) {
  // Every stage listed, in order, whether it ran or not, so that the file keeps its shape from
  // run to run (a rerun replaces its own timings.json: io::OutputSet::add_timings).
  nlohmann::json stages = nlohmann::json::array();
  for (const char* name :
       {"map", "visibility", "pass_by", "arcs", "tour", "proof", "drive_credit", "drive"}) {
    const auto it = std::find_if(plan.stages.begin(), plan.stages.end(),
                                 [&](const planner::StageRun& s) { return s.stage == name; });
    const bool ran = it != plan.stages.end();
    stages.push_back({{"stage", name},
                      {"ran", ran},
                      {"reused", ran && it->reused},
                      {"seconds", ran ? it->seconds : 0.0},
                      {"detail", ran ? it->detail : ""}});
  }
  const nlohmann::json timings = {{"load", plan.seconds.load},
                                  {"octree", plan.seconds.octree},
                                  {"navigability", plan.seconds.navigability},
                                  {"visibility", plan.seconds.visibility},
                                  {"tour", plan.seconds.tour},
                                  {"proof", plan.seconds.proof},
                                  {"drive", plan.seconds.drive},
                                  {"total", plan.seconds.total},
                                  {"stages", stages}};
  return json_text(timings, 1) + "\n";
}

Result<std::string> plan_json(const planner::Plan& plan, const planner::MapJob& job,
                              const std::string& extra_members) {
  if (extra_members.empty()) return plan_json(plan, job);
  nlohmann::json j = nlohmann::json::parse(plan_json(plan, job));
  nlohmann::json extra;
  try {
    extra = nlohmann::json::parse(extra_members);
  } catch (const nlohmann::json::exception& e) {
    return Status::Internal(std::string("plan.json's extra members are not JSON: ") + e.what());
  }
  if (!extra.is_object()) return Status::Internal("plan.json's extra members are not an object");
  for (auto it = extra.begin(); it != extra.end(); ++it) {
    if (j.contains(it.key()))
      return Status::Internal("plan.json has a member '" + it.key() + "' already");
    j[it.key()] = it.value();
  }
  return json_text(j, 1) + "\n";
}

namespace {
/// The fleet's shifts (scenario `vehicles:` only, so that other plans' files stay as they were):
/// `shifts`, and `fleet` with the totals and the bounds (docs/formats.md).
void add_fleet(const planner::PlanFleet& f, nlohmann::json& j) {
  using nlohmann::json;
  json shifts = json::array();
  for (const auto& s : f.shifts) {
    std::vector<int> stops;
    for (int k : s.stops) stops.push_back(k + 1);  // as the stops' `order`
    shifts.push_back({{"vehicle", s.vehicle},
                      {"shift", s.shift},
                      {"duration_s", s.duration},
                      {"length_m", s.length},
                      {"transit_out_s", s.transit_out},
                      {"transit_back_s", s.transit_back},
                      {"transit_out_is_leg", s.out_is_leg},
                      {"transit_back_is_leg", s.back_is_leg},
                      {"legs", {s.first_leg, s.end_leg}},
                      {"stops", stops},
                      {"pois", s.pois}});
  }
  std::vector<int> left;
  for (int k : f.left_out_stops) left.push_back(k + 1);
  const bool bounded = f.bound_shifts > 0 && f.kept_every_node;
  j["shifts"] = shifts;
  j["fleet"] = {
      {"shifts", f.shifts.size()},
      {"duration_s", f.duration},
      {"length_m", f.length},
      {"stops_left_out", left},
      {"bound_shifts", f.bound_shifts > 0 ? json(f.bound_shifts) : json()},
      {"bound_duration_s", f.bound_shifts > 0 ? json(f.bound_duration) : json()},
      {"gap",
       bounded && f.duration > 0.0 ? json((f.duration - f.bound_duration) / f.duration) : json()},
      {"transit_model", f.transit_model}};
}
}  // namespace

std::string plan_json(const planner::Plan& plan, const planner::MapJob& job) {
  using nlohmann::json;
  const Vec3d& o = job.origin;
  json stops = json::array();
  for (std::size_t k = 0; k < plan.stops.size(); ++k) {
    const auto& s = plan.stops[k];
    stops.push_back({{"order", k + 1},
                     {"viewpoint", s.viewpoint},
                     {"x", s.sensor.x()},
                     {"y", s.sensor.y()},
                     {"sensor_z", s.sensor.z()},
                     {"arrival_yaw", s.arrival_yaw},
                     {"observes", s.observes},
                     {"sees", s.sees}});
  }
  json legs = json::array();
  for (const auto& l : plan.legs) {
    legs.push_back({{"length", l.length},
                    {"cost", l.cost},
                    {"duration_s", l.duration},
                    {"gear_changes", l.gear_changes},
                    {"first_pose", l.first_pose},
                    {"last_pose", l.last_pose}});
    if (!l.planned) legs.back()["planned"] = false;  // the time limit left it a straight line
  }
  json drive = json::array();
  for (const auto& p : plan.drive)
    drive.push_back({p.x + o.x(), p.y + o.y(), p.yaw, p.reverse ? -1 : 1});
  json un = json::array();
  for (const auto& u : plan.unobserved)
    un.push_back({{"id", u.id}, {"reason", to_string(u.reason)}, {"message", u.message}});
  json j = {
      {"format", "scantour-plan/1"},
      {"version", kVersion},
      {"scenario", job.scenario.name},
      {"scan", job.source},
      {"status", plan.complete() ? "complete" : "partial"},
      {"tour_status", tour::to_string(plan.tour_status)},
      {"method", to_string(plan.method)},
      {"seed", plan.seed},
      {"local_origin", {o.x(), o.y(), o.z()}},
      {"epsg", job.scenario.epsg ? json(*job.scenario.epsg) : json()},
      {"start",
       {{"x", job.scenario.start.x}, {"y", job.scenario.start.y}, {"yaw", job.scenario.start.yaw}}},
      {"length", plan.length},
      {"cost", plan.cost},
      {"duration_s", plan.duration},
      {"duration",
       {{"driving_s", plan.driving_seconds},
        {"gear_changes_s", plan.gear_change_seconds},
        {"stops_s", plan.stop_seconds},
        {"overhead_s", plan.overhead_seconds}}},
      {"bound", plan.bound},
      {"gap", plan.gap},
      {"bound_method", plan.bound_method},
      {"proof",
       {{"ran", plan.proof.ran},
        {"proved_optimal", plan.proof.proved()},
        {"tours_checked", plan.proof.tours_checked},
        {"arcs_planned", plan.proof.arcs},
        {"skipped", plan.proof.skipped.empty() ? json() : json(plan.proof.skipped)},
        {"local_search_cost", plan.local_search_cost}}},
      {"arcs_planned", plan.arcs_planned},
      {"arcs_full_graph", plan.arcs_full_graph},
      {"stops", stops},
      {"legs", legs},
      {"smoothing",
       {{"poses", plan.smoothing.poses},
        {"poses_moved", plan.smoothing.moved},
        {"length_before", plan.smoothing.length_before},
        {"length_after", plan.smoothing.length_after},
        {"heading_change_before", plan.smoothing.heading_change_before},
        {"heading_change_after", plan.smoothing.heading_change_after},
        {"max_curvature_before", plan.smoothing.max_curvature_before},
        {"max_curvature_after", plan.smoothing.max_curvature_after},
        {"min_clearance_before", plan.smoothing.min_clearance_before},
        {"min_clearance_after", plan.smoothing.min_clearance_after}}},
      {"drive_columns", {"x", "y", "yaw", "gear"}},
      {"drive", drive},
      {"unobserved", un},
      {"timings", "timings.json"}};
  // Only with `end: anywhere`, so that other plans' files stay as they were.
  if (job.scenario.end == TourEnd::kAnywhere) j["end"] = "anywhere";
  // Only with --cost time, so that other plans' files stay as they were.
  if (plan.cost_kind == planner::CostKind::kTime) j["cost_kind"] = "time";
  // Only when --time-limit cut a stage short, so that other plans' files stay as they were.
  if (!plan.time_limit_hit.empty()) j["time_limit_hit"] = plan.time_limit_hit;
  if (const std::size_t u = plan.unplanned_legs()) j["unplanned_legs"] = u;
  // Only when colocated POIs were merged (planner/poi_merge.hpp), so that other plans' files
  // stay as they were: each set's ids, the one that stood for the set first.
  if (!plan.merged_pois.empty())
    j["merged_pois"] = {{"tolerance_m", plan.merge_tolerance}, {"sets", plan.merged_pois}};
  if (plan.observe == ObserveMode::kDrive) {
    // Drive-by plans only, so that a stop-and-go plan's file stays as it was.
    json obs = json::array();
    for (const auto& x : plan.observations)
      obs.push_back({{"poi", x.poi},
                     {"how", x.while_driving ? "drive" : "stop"},
                     {"stop", x.stop >= 0 ? json(x.stop + 1) : json()},
                     {"leg", x.leg >= 0 ? json(x.leg) : json()},
                     {"along_m", x.along},
                     {"x", x.eye.x()},
                     {"y", x.eye.y()},
                     {"sensor_z", x.eye.z()},
                     {"yaw", x.yaw},
                     {"range_m", x.range},
                     {"incidence_rad", x.incidence >= 0.0 ? json(x.incidence) : json()}});
    json pass = json::array();
    for (const auto& p : plan.pass_by)
      pass.push_back({{"viewpoint", p.viewpoint}, {"x", p.sensor.x()}, {"y", p.sensor.y()}});
    j["observe"] = "drive";
    j["observations"] = obs;
    j["pass_by"] = pass;
    // The tour's bound and gap bound the stop-and-go tour's cost, not the drive-by route's
    // (which may cost less than any tour of stops): they are written with that tour, and the
    // plan's own `bound` and `gap` are null (docs/formats.md).
    j["bound"] = nullptr;
    j["gap"] = nullptr;
    j["bound_method"] = nullptr;
    j["stop_and_go"] = {{"stops", plan.stop_and_go_stops},
                        {"length", plan.stop_and_go_length},
                        {"cost", plan.stop_and_go_cost},
                        {"bound", plan.bound},
                        {"gap", plan.gap},
                        {"bound_method", plan.bound_method},
                        {"viewpoints_dropped", plan.drive_credit_drops}};
    j["pass_by_candidates"] = plan.pass_by_candidates;
  }
  if (plan.fleet) add_fleet(*plan.fleet, j);
  return json_text(j, 1) + "\n";
}

MapDrawing plan_drawing(const planner::Plan& plan, const planner::MapJob& job,
                        const PictureOptions& pictures) {
  const Vec3d& o = job.origin;
  std::vector<Vec2d> stops;
  for (const auto& st : plan.stops) stops.push_back((st.sensor - o).head<2>());
  MapDrawing d = map_drawing(job, plan.drive, stops, pictures);
  d.plan = true;
  // Only the chosen stops: the other candidates (pale, without sight lines) only when asked
  // for; sight lines only from the stops (those of every viewpoint hide the drive).
  std::vector<MapDrawing::View> views;
  for (auto& v : d.views) {
    bool is_stop = false;
    for (const Vec2d& st : stops) is_stop = is_stop || (st - v.position).norm() < 1e-6;
    v.at_stop = is_stop;
    v.faint = !is_stop;
    if (!is_stop) v.sees.clear();
    if (is_stop || pictures.show_candidates) views.push_back(std::move(v));
  }
  d.views = std::move(views);
  std::unordered_map<std::string, std::size_t> at;
  for (std::size_t k = 0; k < d.pois.size(); ++k) at.emplace(d.pois[k].id, k);
  // POIs the plan leaves unobserved: not observable when no drive reaches a viewpoint that
  // sees them (or the visibility stage found none); observable but not planned otherwise (the
  // time limit cut the tour short).
  for (const auto& u : plan.unobserved)
    if (const auto it = at.find(u.id); it != at.end()) {
      MapDrawing::Poi& p = d.pois[it->second];
      if (u.reason == planner::UnobservedReason::kNoDrive) p.observed = false;
      if (p.observed) p.planned = false;
    }
  std::ostringstream title, sub;
  title << std::fixed << std::setprecision(1) << d.title << ": "
        << (plan.complete() ? "complete" : "partial") << " plan, " << plan.stops.size()
        << (plan.stops.size() == 1 ? " stop, " : " stops, ") << plan.length << " m";
  // The plan's count: colocated POIs merged into one disc each still count one by one.
  const std::size_t n = std::max(plan.pois, job.scenario.pois.size());
  sub << std::fixed << std::setprecision(1) << "tour " << tour::to_string(plan.tour_status);
  if (plan.tour_status != tour::TourStatus::kInfeasible)
    sub << (plan.tour_status == tour::TourStatus::kOptimal && plan.proof.proved() ? " (proved)"
                                                                                  : "")
        << ", cost " << plan.bounded_cost() << ", bound " << plan.bound << " (gap "
        << 100.0 * plan.gap << "%)";
  sub << "; " << n - std::min(n, plan.unobserved.size()) << " of " << n << " POIs observed";
  if (plan.observe == ObserveMode::kDrive) {
    // Drive-by: POIs seen from the drive in their own colour, with the line they were seen on.
    std::size_t driving = 0;
    for (const auto& x : plan.observations) {
      if (!x.while_driving) continue;
      ++driving;
      const auto it = at.find(x.poi);
      if (it == at.end()) continue;
      d.pois[it->second].seen_driving = true;
      d.sight_lines.emplace_back((x.eye - o).head<2>(), d.pois[it->second].position);
    }
    sub << " (" << driving << " while driving)";
  }
  sub << "; " << plan.method << ", seed " << plan.seed;
  // A disc that stands for colocated POIs says for how many more.
  for (const auto& set : plan.merged_pois)
    if (const auto it = at.find(set.front()); it != at.end())
      d.pois[it->second].id += " (+" + std::to_string(set.size() - 1) + ")";
  d.title = title.str();
  d.subtitle = sub.str();
  return d;
}

Status write_plan(const planner::Plan& plan, const planner::MapJob& job, const std::string& dir,
                  Overwrite ow, const PictureOptions& pictures) {
  // All or nothing (OutputSet), every file under the same rule but timings.json, which
  // scantour may replace when the file there is its own (OutputSet::add_timings).
  // A plan that contradicts itself is a bug; nothing of it is written.
  if (auto s = planner::check_consistency(plan); !s.ok()) return s;
  OutputSet out(dir, ow);
  out.add("plan.json", plan_json(plan, job, pictures.extra_plan_members));
  // Timings change from run to run; they live apart so that every other file is reproducible.
  out.add_timings("timings.json", timings_json(plan));
  std::ostringstream csv;
  // heading_deg: arrival_yaw as a compass heading (degrees clockwise from grid north).
  csv << std::setprecision(10) << "order,x,y,sensor_z,arrival_yaw,heading_deg,observes\n";
  for (std::size_t k = 0; k < plan.stops.size(); ++k) {
    const auto& s = plan.stops[k];
    csv << k + 1 << "," << s.sensor.x() << "," << s.sensor.y() << "," << s.sensor.z() << ","
        << s.arrival_yaw << "," << detail::compass_degrees(s.arrival_yaw) << ",\"";
    for (std::size_t i = 0; i < s.observes.size(); ++i) csv << (i ? " " : "") << s.observes[i];
    csv << "\"\n";
  }
  out.add("waypoints.csv", csv.str());
  out.add("plan.gpkg",
          detail::geopackage_bytes(detail::plan_layers(plan, job), detail::plan_crs(job)));
  if (auto st = add_geo_files(out, plan, job); !st.ok()) return st;
  const MapDrawing drawing = plan_drawing(plan, job, pictures);
  out.add("plan.png", render_map_png(drawing));
  out.add("plan.svg", render_map_svg(drawing));
  if (pictures.any_sheets()) {
    auto sheets = render_map_sheets(drawing, pictures.sheets, pictures.sheet_size, "plan");
    if (!sheets.ok()) return sheets.status();
    for (auto& [name, png] : *sheets) out.add(name, std::move(png));
  }
  return out.commit();
}

}  // namespace scantour::io
