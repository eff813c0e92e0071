#include "scantour/planner/map_job.hpp"

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <span>

#include "scantour/core/input_file.hpp"
#include "scantour/io/map_io.hpp"

namespace scantour::planner {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::vector<io::CellClass> classes(const density::NavigabilityGrid& g) {
  const GridGeometry& geo = g.geometry();
  std::vector<io::CellClass> out(geo.size());
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i) {
      const auto s = g.state(i, j);
      out[geo.index(i, j)] = s == density::Traversability::kUnknown    ? io::CellClass::kUnknown
                             : s == density::Traversability::kObstacle ? io::CellClass::kObstacle
                             : g.standable(i, j)                       ? io::CellClass::kStandable
                                                                       : io::CellClass::kFree;
    }
  return out;
}

/// True when every point is the centre of its voxel at resolution `res` (within a thousandth
/// of a voxel): a cloud written from an occupancy map's voxels, such as FR-079's
/// geb079_occupied_voxels.pcd. Such points say nothing about where in a voxel a surface lies.
bool voxel_centres(std::span<const Vec3f> points, double res) {
  if (points.empty()) return false;
  for (const Vec3f& p : points)
    for (int k = 0; k < 3; ++k) {
      const double u = static_cast<double>(p[k]) / res;
      if (std::abs(u - std::floor(u) - 0.5) > 1e-3) return false;
    }
  return true;
}

}  // namespace

Result<MapJob> run_map_job(const std::string& scan, const std::optional<Scenario>& scenario,
                           const MapJobOptions& opt) {
  MapJob job;
  job.source = scan;
  if (scenario) {
    job.scenario = *scenario;
    job.has_scenario = true;
  }
  const double res = opt.resolution.value_or(job.scenario.map.resolution);
  auto t0 = std::chrono::steady_clock::now();
  if (auto s = check_input_file(scan, "scan (point cloud or OctoMap .bt)"); !s.ok()) return s;
  if (cloud::is_octomap_file(scan)) {
    auto t1 = std::chrono::steady_clock::now();
    auto m = density::OccupancyMap::read_bt(scan);
    if (!m.ok()) return m.status();
    job.times.octree = seconds_since(t1);
    job.map.emplace(std::move(m).value());
  } else {
    auto c = cloud::load_cloud(scan, opt.clean);
    if (!c.ok()) return c.status();
    job.times.load = seconds_since(t0);
    job.origin = c->origin;
    auto t1 = std::chrono::steady_clock::now();
    auto m = opt.ray_origin ? density::OccupancyMap::from_rays(
                                  c->points, (*opt.ray_origin - c->origin).cast<float>(), res)
                            : density::OccupancyMap::from_points(c->points, res);
    if (!m.ok()) return m.status().with_context(scan);
    job.times.octree = seconds_since(t1);
    job.map.emplace(std::move(m).value());
    job.cloud.emplace(std::move(c).value());
  }
  if (job.has_scenario) {
    Box3d scan_bounds = job.map->occupied_bounds();
    scan_bounds.min += job.origin;
    scan_bounds.max += job.origin;
    if (auto s = job.scenario.validate_against(scan_bounds, 0.5 * job.scenario.sensor.max_range);
        !s.ok())
      return s;
  }
  auto t2 = std::chrono::steady_clock::now();
  auto nav_opt = density::NavigabilityOptions::from_scenario(job.scenario, job.origin);
  if (opt.fill_radius) nav_opt.fill_radius = *opt.fill_radius;
  // map.ground auto: a point cloud is taken for one sweep from map.sensor_origin (default the
  // scan frame's origin) when the sensor's column is empty and ringed by ground (its blind
  // circle; merged scans have ground there); an OctoMap file only with map.sensor_origin.
  const MapParams& mp = job.scenario.map;
  if (mp.ground == MapParams::Ground::kAuto && (job.cloud || mp.sensor_origin)) {
    nav_opt.sensor = mp.sensor_origin.value_or(Vec3d::Zero()) - job.origin;
    nav_opt.require_blind_circle = true;
  }
  static const std::vector<Vec3f> kNoPoints;
  // The points refine the ground's height inside its voxel. Points that are only the voxels'
  // centres carry no such height (the map of an octree's voxels): the grid is then built from
  // the voxels alone, as for the .bt file they came from, so that both plan the same.
  const bool refine = job.cloud && !voxel_centres(job.cloud->points, job.map->resolution());
  auto grid =
      density::NavigabilityGrid::build(*job.map, refine ? job.cloud->points : kNoPoints, nav_opt);
  if (!grid.ok()) return grid.status().with_context(scan);
  job.times.navigability = seconds_since(t2);
  job.grid.emplace(std::move(grid).value());
  if (job.grid->count(density::Traversability::kFree) == 0)
    return Status::Invalid(scan + ": no drivable ground found (no horizontal surface with " +
                           std::to_string(job.scenario.vehicle.height) +
                           " m of free space above it)");
  if (!job.has_scenario || !opt.viewpoints) return job;

  auto t3 = std::chrono::steady_clock::now();
  visibility::EmbreeOptions eo;
  eo.geometry = opt.geometry;
  eo.build_threads = opt.threads;
  auto occ = visibility::make_embree_occlusion(*job.map, eo);
  if (!occ.ok()) return occ.status();
  job.times.occlusion_build = seconds_since(t3);
  std::vector<Vec3d> pois;
  for (const Poi& p : job.scenario.pois) pois.push_back(p.position - job.origin);
  auto vo = visibility::ViewpointOptions::from_scenario(job.scenario);
  vo.threads = opt.threads;
  vo.stride = opt.stride;
  vo.message_origin = job.origin;
  auto t4 = std::chrono::steady_clock::now();
  auto vs = visibility::compute_viewpoints(
      *job.grid, *job.map, **occ, pois,
      Vec2d(job.scenario.start.x, job.scenario.start.y) - job.origin.head<2>(), vo);
  if (!vs.ok()) return vs.status().with_context(scan);
  job.times.viewpoints = seconds_since(t4);
  job.viewpoints.emplace(std::move(vs).value());
  job.occlusion = std::move(occ).value();
  return job;
}

std::string viewpoints_json(const MapJob& job) {
  using nlohmann::json;
  json j;
  j["source"] = job.source;
  j["local_origin"] = {job.origin.x(), job.origin.y(), job.origin.z()};
  j["resolution"] = job.map->resolution();
  if (job.scenario.epsg) j["epsg"] = *job.scenario.epsg;
  json vps = json::array();
  const auto& vs = *job.viewpoints;
  for (std::size_t v = 0; v < vs.viewpoints.size(); ++v) {
    const auto& vp = vs.viewpoints[v];
    const Vec3d p = vp.sensor + job.origin;
    json sees = json::array();
    for (PoiId q : vp.sees) sees.push_back(job.scenario.pois[q.index()].id);
    json e = {{"index", v},        {"kind", visibility::to_string(vp.kind)},
              {"x", p.x()},        {"y", p.y()},
              {"sensor_z", p.z()}, {"clearance", vp.clearance},
              {"sees", sees}};
    if (vp.kind == visibility::ViewpointKind::kDirect)
      e["for_poi"] = job.scenario.pois[vp.for_poi.index()].id;
    vps.push_back(e);
  }
  j["viewpoints"] = vps;
  json pois = json::array();
  for (std::size_t p = 0; p < job.scenario.pois.size(); ++p) {
    json seen_by = json::array();
    for (ViewpointId v : vs.matrix.column(PoiId(p))) seen_by.push_back(v.value);
    const Poi& poi = job.scenario.pois[p];
    pois.push_back({{"id", poi.id},
                    {"x", poi.position.x()},
                    {"y", poi.position.y()},
                    {"z", poi.position.z()},
                    {"seen_by", seen_by}});
  }
  j["pois"] = pois;
  json un = json::array();
  auto scan_frame = [&](const Vec3d& local) {
    const Vec3d p = local + job.origin;
    return json::array({p.x(), p.y(), p.z()});
  };
  for (const auto& u : vs.unobserved) {
    json e = {{"id", job.scenario.pois[u.poi.index()].id},
              {"reason", visibility::to_string(u.reason)},
              {"message", u.message}};
    // Scan frame, as the POIs: where it would be seen from, what blocks it, where to move it.
    if (u.nearest_position) e["nearest_position"] = scan_frame(*u.nearest_position);
    if (u.blocked_at) e["blocked_at"] = scan_frame(*u.blocked_at);
    if (u.nudge_to) e["nudge_to"] = scan_frame(*u.nudge_to);
    un.push_back(std::move(e));
  }
  j["unobserved"] = un;
  j["weights"] = vs.matrix.weights();
  j["stats"] = {
      {"rays", vs.rays_cast}, {"ray_seconds", vs.ray_seconds}, {"clusters", vs.num_clusters}};
  return j.dump(2) + "\n";
}

io::MapDrawing map_drawing(const MapJob& job, const std::vector<PathPose>& drive,
                           const std::vector<Vec2d>& stops) {
  const auto cells = classes(*job.grid);
  io::MapDrawing d;
  d.title = job.source.substr(job.source.find_last_of('/') + 1);
  d.geo = job.grid->geometry();
  d.cells = cells;
  const double extent = std::max(d.geo.width, d.geo.height) * d.geo.resolution;
  d.pixels_per_metre = std::clamp(1400.0 / std::max(extent, 1.0), 2.0, 60.0);
  if (job.has_scenario) {
    d.start = Pose2{job.scenario.start.x - job.origin.x(), job.scenario.start.y - job.origin.y(),
                    job.scenario.start.yaw};
    for (const Poi& p : job.scenario.pois)
      d.pois.push_back(
          {Vec2d(p.position.x() - job.origin.x(), p.position.y() - job.origin.y()), p.id, true});
  }
  if (job.viewpoints) {
    for (const auto& u : job.viewpoints->unobserved) d.pois[u.poi.index()].observed = false;
    for (const auto& v : job.viewpoints->viewpoints) {
      io::MapDrawing::View view{
          v.sensor.head<2>(), v.kind == visibility::ViewpointKind::kDirect, {}};
      for (PoiId p : v.sees) view.sees.push_back(p.value);
      d.views.push_back(std::move(view));
    }
    d.title += ": " + std::to_string(job.viewpoints->viewpoints.size()) + " viewpoints, " +
               std::to_string(job.scenario.pois.size() - job.viewpoints->unobserved.size()) +
               " of " + std::to_string(job.scenario.pois.size()) + " POIs observable";
  }
  d.drive = drive;
  d.stops = stops;
  return d;
}

Result<std::string> map_picture(const MapJob& job, const std::vector<PathPose>& drive,
                                const std::vector<Vec2d>& stops) {
  return io::render_map_png(map_drawing(job, drive, stops));
}

Status write_map_outputs(const MapJob& job, const std::string& dir, io::Overwrite ow) {
  if (auto s = io::ensure_directory(dir); !s.ok()) return s;
  const auto& grid = *job.grid;
  const auto cells = classes(grid);
  std::vector<std::pair<std::string, std::string>> files;
  files.emplace_back(dir + "/occupancy.bt", job.map->to_bt());
  files.emplace_back(dir + "/navigability.pgm", io::encode_pgm(grid.geometry(), cells));
  files.emplace_back(dir + "/navigability.yaml",
                     io::encode_map_yaml("navigability.pgm", grid.geometry(), job.origin));
  if (job.viewpoints) files.emplace_back(dir + "/viewpoints.json", viewpoints_json(job));
  auto png = map_picture(job);
  if (!png.ok()) return png.status().with_context(dir + "/map.png");
  files.emplace_back(dir + "/map.png", std::move(png).value());
  for (const auto& [path, bytes] : files)
    if (auto s = io::check_target(path, bytes, ow); !s.ok()) return s;
  for (const auto& [path, bytes] : files)
    if (auto s = io::write_file_atomic(path, bytes, ow); !s.ok()) return s;
  return Status::Ok();
}

}  // namespace scantour::planner
