#include "scantour/planner/map_job.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <span>
#include <unordered_map>

#include "scantour/core/input_file.hpp"
#include "scantour/core/text.hpp"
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

}  // namespace

namespace {

std::string f2(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

/// The standable cells nearest `start` (local frame), and the nearest one in the largest
/// passable component when that is another; empty when no cell is standable.
std::vector<Vec2d> nearest_standable(const density::NavigabilityGrid& g, const Vec2d& start) {
  const GridGeometry& geo = g.geometry();
  std::unordered_map<int, std::size_t> size;
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i)
      if (g.component(i, j) >= 0) ++size[g.component(i, j)];
  int largest = -1;
  std::size_t largest_size = 0;
  for (const auto& [c, n] : size)
    if (n > largest_size || (n == largest_size && c < largest)) {
      largest = c;
      largest_size = n;
    }
  double best = INFINITY, best_large = INFINITY;
  Vec2d at = Vec2d::Zero(), at_large = Vec2d::Zero();
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i) {
      if (!g.standable(i, j) || g.component(i, j) < 0) continue;
      const Vec2d c = geo.center(i, j);
      const double d = (c - start).squaredNorm();
      if (d < best) {
        best = d;
        at = c;
      }
      if (g.component(i, j) == largest && d < best_large) {
        best_large = d;
        at_large = c;
      }
    }
  std::vector<Vec2d> out;
  if (std::isfinite(best)) out.push_back(at);
  if (std::isfinite(best_large) && (at_large - at).norm() > 1e-9) out.push_back(at_large);
  return out;
}

/// Whether the vehicle can start at `start` (local frame) by the grid's passability.
bool start_navigable(const density::NavigabilityGrid& g, const Vec2d& start) {
  const auto cell = g.geometry().cell_of(start.x(), start.y());
  return cell && g.passable(cell->first, cell->second);
}

/// The names of the suggestions for an error message (scan frame).
std::string suggestion_text(const MapJob& job, const Vec2d& start) {
  if (job.start_suggestions.empty()) return "; no cell of the map is navigable for this vehicle";
  std::string s = "; the nearest navigable cells (scan frame): ";
  for (std::size_t k = 0; k < job.start_suggestions.size(); ++k) {
    const Vec2d& p = job.start_suggestions[k];
    s += (k ? "; " : "") + std::string("(") + f2(p.x() + job.origin.x()) + ", " +
         f2(p.y() + job.origin.y()) + "), " + f2((p - start).norm()) + " m away";
    if (k + 1 == job.start_suggestions.size() && k > 0) s += ", in the largest drivable area";
  }
  return s + " (map.png rings them)";
}

MapJobRun fail(Status s) {
  MapJobRun r;
  r.status = std::move(s);
  return r;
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

/// The time budget ran out before `step`: an error naming it, and what was built kept.
bool spent(const MapJobOptions& opt) {
  return opt.stop && opt.stop->expired();
}
MapJobRun out_of_time(std::optional<MapJob> job, std::string source, const char* step,
                      const MapJobOptions& opt) {
  MapJobRun r;
  r.job = std::move(job);
  if (opt.stop && opt.stop->cancelled()) {
    r.status = Status::Cancelled(source + ": cancelled before the " + step + " step");
    return r;
  }
  r.out_of_time = step;
  r.status = Status::Invalid(source + ": the time limit ran out before the " + step +
                             " step; nothing was planned");
  return r;
}

/// From the occupancy map on: navigability, the start check and the viewpoints.
MapJobRun finish_job(MapJob job, const MapJobOptions& opt) {
  const std::string& scan = job.source;
  if (spent(opt)) return out_of_time(std::nullopt, scan, "navigability", opt);
  if (job.has_scenario) {
    Box3d scan_bounds = job.map->occupied_bounds();
    scan_bounds.min += job.origin;
    scan_bounds.max += job.origin;
    if (auto s = job.scenario.validate_against(scan_bounds, 0.5 * job.scenario.sensor.max_range);
        !s.ok())
      return fail(s);
  }
  if (opt.on_step) opt.on_step("navigability");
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
  if (!grid.ok()) return fail(grid.status().with_context(scan));
  job.times.navigability = seconds_since(t2);
  job.grid.emplace(std::move(grid).value());
  MapJobRun run;
  const Vec2d start = Vec2d(job.scenario.start.x, job.scenario.start.y) - job.origin.head<2>();
  if (job.has_scenario && !start_navigable(*job.grid, start))
    job.start_suggestions = nearest_standable(*job.grid, start);
  if (job.grid->count(density::Traversability::kFree) == 0) {
    run.status = Status::Invalid(scan + ": no drivable ground found (no horizontal surface with " +
                                 f2(job.scenario.vehicle.height) + " m of free space above it)");
    run.job.emplace(std::move(job));
    return run;
  }
  if (!job.has_scenario || !opt.viewpoints) {
    run.job.emplace(std::move(job));
    return run;
  }

  if (spent(opt)) {
    std::string source = scan;  // before the job moves
    return out_of_time(std::move(job), std::move(source), "visibility", opt);
  }
  if (opt.on_step) opt.on_step("visibility");
  auto t3 = std::chrono::steady_clock::now();
  visibility::EmbreeOptions eo;
  eo.geometry = opt.geometry;
  eo.build_threads = opt.threads;
  auto occ = visibility::make_embree_occlusion(*job.map, eo);
  if (!occ.ok()) return fail(occ.status());
  job.times.occlusion_build = seconds_since(t3);
  std::vector<Vec3d> pois;
  for (const Poi& p : job.scenario.pois) pois.push_back(p.position - job.origin);
  auto vo = visibility::ViewpointOptions::from_scenario(job.scenario);
  vo.threads = opt.threads;
  vo.stride = opt.stride;
  vo.message_origin = job.origin;
  if (spent(opt)) {
    std::string source = scan;  // before the job moves
    return out_of_time(std::move(job), std::move(source), "viewpoints", opt);
  }
  auto t4 = std::chrono::steady_clock::now();
  auto vs = visibility::compute_viewpoints(*job.grid, *job.map, **occ, pois, start, vo);
  if (!vs.ok()) {
    // Most often the start is off navigable ground: name where the vehicle could start.
    std::string msg = vs.status().message();
    if (!start_navigable(*job.grid, start)) msg += suggestion_text(job, start);
    run.status = Status(vs.status().code(), msg).with_context(scan);
    run.job.emplace(std::move(job));
    return run;
  }
  job.times.viewpoints = seconds_since(t4);
  job.viewpoints.emplace(std::move(vs).value());
  job.occlusion = std::move(occ).value();
  run.job.emplace(std::move(job));
  return run;
}

}  // namespace

Status MapJobOptions::validate() const {
  if (resolution && (!(*resolution > 0.0) || !std::isfinite(*resolution)))
    return Status::Invalid("map job: resolution must be > 0 and finite");
  if (fill_radius && (!(*fill_radius >= 0.0) || !std::isfinite(*fill_radius)))
    return Status::Invalid("map job: fill_radius must be >= 0 and finite");
  if (ray_origin && !ray_origin->allFinite())
    return Status::Invalid("map job: ray_origin must be finite");
  if (threads < 1 || threads > 256) return Status::Invalid("map job: threads must be 1 to 256");
  if (stride < 1) return Status::Invalid("map job: stride must be >= 1");
  if (max_grid_cells < 1) return Status::Invalid("map job: max_grid_cells must be >= 1");
  if (auto s = clean.validate(); !s.ok()) return s.with_context("map job: clean");
  return Status::Ok();
}

MapJobRun run_map_job_partial(const std::string& scan, const std::optional<Scenario>& scenario,
                              const MapJobOptions& opt) {
  if (auto s = check_input_file(scan, "scan (point cloud or OctoMap .bt)"); !s.ok()) return fail(s);
  if (!cloud::is_octomap_file(scan)) {
    if (opt.on_step) opt.on_step("load");
    auto t0 = std::chrono::steady_clock::now();
    auto c = cloud::load_cloud(scan, opt.clean);
    if (!c.ok()) return fail(c.status());
    const double load = seconds_since(t0);
    auto run = run_map_job_partial(std::move(c).value(), scenario, opt);
    if (run.job) run.job->times.load = load;
    return run;
  }
  if (opt.on_step) opt.on_step("octree");
  auto t1 = std::chrono::steady_clock::now();
  auto m = density::OccupancyMap::read_bt(
      scan, {scenario ? scenario->map.max_voxels : Scenario().map.max_voxels});
  if (!m.ok()) return fail(m.status());
  const double octree = seconds_since(t1);
  auto run = run_map_job_partial(std::move(m).value(), scan, scenario, opt);
  if (run.job) run.job->times.octree = octree;
  return run;
}

MapJobRun run_map_job_partial(density::OccupancyMap map, std::string source,
                              const std::optional<Scenario>& scenario, const MapJobOptions& opt) {
  MapJob job;
  job.source = std::move(source);
  if (scenario) {
    job.scenario = *scenario;
    job.has_scenario = true;
  }
  job.map.emplace(std::move(map));
  return finish_job(std::move(job), opt);
}

MapJobRun run_map_job_partial(cloud::PointCloud cloud, const std::optional<Scenario>& scenario,
                              const MapJobOptions& opt) {
  MapJob job;
  job.source = cloud.source;
  if (scenario) {
    job.scenario = *scenario;
    job.has_scenario = true;
  }
  const double res = opt.resolution.value_or(job.scenario.map.resolution);
  job.origin = cloud.origin;
  // The grid the resolution asks for, before anything is built for it.
  if (!cloud.points.empty() && res > 0.0) {
    const Vec3d size = cloud.bounds.max - cloud.bounds.min;
    const double cells = (std::floor(size.x() / res) + 1) * (std::floor(size.y() / res) + 1);
    if (!(cells <= static_cast<double>(opt.max_grid_cells))) {
      const double finest =
          std::sqrt(size.x() * size.y() / static_cast<double>(opt.max_grid_cells));
      char msg[256];
      std::snprintf(msg, sizeof msg,
                    ": a resolution of %g m makes a %.0f x %.0f m scan a grid of %.1f M cells "
                    "(about %.1f GB); the limit is %.1f M cells: use a resolution of at least "
                    "%.3f m, or crop the scan",
                    res, size.x(), size.y(), cells / 1e6, cells * 60.0 / 1e9,
                    static_cast<double>(opt.max_grid_cells) / 1e6, std::ceil(finest * 1e3) / 1e3);
      return fail(Status::Invalid(job.source + msg));
    }
  }
  if (spent(opt)) return out_of_time(std::nullopt, job.source, "octree", opt);
  if (opt.on_step) opt.on_step("octree");
  auto t1 = std::chrono::steady_clock::now();
  auto m = opt.ray_origin ? density::OccupancyMap::from_rays(
                                cloud.points, (*opt.ray_origin - cloud.origin).cast<float>(), res)
                          : density::OccupancyMap::from_points(cloud.points, res);
  if (!m.ok()) return fail(m.status().with_context(job.source));
  job.times.octree = seconds_since(t1);
  job.map.emplace(std::move(m).value());
  job.cloud.emplace(std::move(cloud));
  return finish_job(std::move(job), opt);
}

Result<MapJob> run_map_job(const std::string& scan, const std::optional<Scenario>& scenario,
                           const MapJobOptions& opt) {
  auto run = run_map_job_partial(scan, scenario, opt);
  if (!run.status.ok()) return run.status;
  return std::move(*run.job);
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
  return json_text(j, 2) + "\n";
}

io::MapDrawing map_drawing(const MapJob& job, const std::vector<PathPose>& drive,
                           const std::vector<Vec2d>& stops, const PictureOptions& pictures) {
  const auto& grid = *job.grid;
  io::MapDrawing d;
  d.title = job.source.substr(job.source.find_last_of('/') + 1);
  d.geo = grid.geometry();
  d.cells = classes(grid);
  if (job.has_scenario) {
    d.start = Pose2{job.scenario.start.x - job.origin.x(), job.scenario.start.y - job.origin.y(),
                    job.scenario.start.yaw};
    for (const Poi& p : job.scenario.pois)
      d.pois.push_back(
          {Vec2d(p.position.x() - job.origin.x(), p.position.y() - job.origin.y()), p.id, true});
    // The reachable area: the start's component of passable cells.
    if (const auto cell = d.geo.cell_of(d.start->x, d.start->y)) {
      const int comp = grid.component(cell->first, cell->second);
      if (comp >= 0) {
        d.reachable.assign(d.geo.size(), 0);
        for (int j = 0; j < d.geo.height; ++j)
          for (int i = 0; i < d.geo.width; ++i)
            d.reachable[d.geo.index(i, j)] = grid.component(i, j) == comp ? 1 : 0;
      }
    }
    d.marks = job.start_suggestions;
    d.marks_label = "nearest navigable start";
  }
  if (job.viewpoints) {
    for (const auto& u : job.viewpoints->unobserved) d.pois[u.poi.index()].observed = false;
    for (const auto& v : job.viewpoints->viewpoints) {
      // Pass-by candidates are places along the drive, not views: the drive shows them.
      if (v.kind == visibility::ViewpointKind::kPassBy) continue;
      io::MapDrawing::View view{
          v.sensor.head<2>(), v.kind == visibility::ViewpointKind::kDirect, {}};
      for (PoiId p : v.sees) view.sees.push_back(p.value);
      d.views.push_back(std::move(view));
    }
    d.subtitle = std::to_string(job.viewpoints->viewpoints.size()) + " viewpoints, " +
                 std::to_string(job.scenario.pois.size() - job.viewpoints->unobserved.size()) +
                 " of " + std::to_string(job.scenario.pois.size()) + " POIs observable";
  } else if (job.has_scenario && d.reachable.empty()) {
    d.subtitle = job.start_suggestions.empty()
                     ? "the start is not on navigable ground, and no cell is for this vehicle"
                     : "the start is not on navigable ground: the rings are the nearest cells "
                       "that are";
  }
  d.drive = drive;
  d.stops = stops;
  // The work area: what the scenario and the drive touch, with a margin.
  if (job.has_scenario && !pictures.whole_map) {
    Vec2d lo = Vec2d::Constant(INFINITY), hi = Vec2d::Constant(-INFINITY);
    auto add = [&](const Vec2d& p) {
      if (!p.allFinite()) return;
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    };
    add({d.start->x, d.start->y});
    for (const auto& p : d.pois) add(p.position);
    for (const auto& p : drive) add({p.x, p.y});
    for (const auto& p : stops) add(p);
    for (const auto& p : d.marks) add(p);
    if (drive.empty())
      for (const auto& v : d.views) add(v.position);
    const double margin = std::max(4.0, 0.1 * std::max(hi.x() - lo.x(), hi.y() - lo.y()));
    io::Rect v{lo - Vec2d::Constant(margin), hi + Vec2d::Constant(margin)};
    // A crop that would keep most of the map anyway only cuts its edges off: draw it whole.
    const Vec2d g0(d.geo.x0, d.geo.y0);
    const Vec2d g1 = g0 + Vec2d(d.geo.width, d.geo.height) * d.geo.resolution;
    const Vec2d kept = v.max.cwiseMin(g1) - v.min.cwiseMax(g0);
    if (kept.x() < 0.8 * (g1.x() - g0.x()) || kept.y() < 0.8 * (g1.y() - g0.y())) d.view = v;
  }
  const double gw = d.geo.width * d.geo.resolution, gh = d.geo.height * d.geo.resolution;
  const double extent =
      d.view ? std::max(std::min(d.view->width(), gw), std::min(d.view->height(), gh))
             : std::max(gw, gh);
  d.pixels_per_metre = std::clamp(1400.0 / std::max(extent, 1.0), 2.0, 60.0);
  return d;
}

Result<std::string> map_picture(const MapJob& job, const std::vector<PathPose>& drive,
                                const std::vector<Vec2d>& stops, const PictureOptions& pictures) {
  return io::render_map_png(map_drawing(job, drive, stops, pictures));
}

Status write_map_outputs(const MapJob& job, const std::string& dir, io::Overwrite ow,
                         const PictureOptions& pictures) {
  const auto& grid = *job.grid;
  const auto cells = classes(grid);
  io::OutputSet out(dir, ow);  // all or nothing
  out.add("occupancy.bt", job.map->to_bt());
  out.add("navigability.pgm", io::encode_pgm(grid.geometry(), cells));
  out.add("navigability.yaml",
          io::encode_map_yaml("navigability.pgm", grid.geometry(), job.origin));
  if (job.viewpoints) out.add("viewpoints.json", viewpoints_json(job));
  out.add("map.png", map_picture(job, {}, {}, pictures));
  return out.commit();
}

}  // namespace scantour::planner
