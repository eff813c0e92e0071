#include "scantour/planner/map_job.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <span>
#include <unordered_map>

#include "scantour/core/input_file.hpp"
#include "scantour/core/text.hpp"
#include "scantour/core/timing.hpp"
#include "scantour/motion/curves.hpp"

namespace scantour::planner {
namespace {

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

/// What to change when the start is not on navigable ground (MapJob::navigability_hint):
/// the grid built again with a larger fill radius (twice, four times the scenario's, 1 m),
/// the smallest that puts the start on navigable ground named; else, on a grid finer than the
/// scenario's, its own resolution. Runs only on that failure (each try is one grid build).
std::string navigability_hint(const MapJob& job, std::span<const Vec3f> points,
                              density::NavigabilityOptions nav, const Vec2d& start) {
  const double now = nav.fill_radius, res = job.map->resolution();
  std::vector<double> tries = {2.0 * now, 4.0 * now, 1.0};
  std::sort(tries.begin(), tries.end());
  for (const double f : tries) {
    if (!(f > now + 1e-9) || f > 10.0 || f < res) continue;
    nav.fill_radius = f;
    auto g = density::NavigabilityGrid::build(*job.map, points, nav);
    if (!g.ok() || !start_navigable(*g, start)) continue;
    const std::string v = number_text(f);
    return "; with a fill radius of " + v + " m (now " + number_text(now) +
           " m) the start is on navigable ground: the scan's ground has gaps at this resolution (" +
           number_text(res) + " m); give `map --fill-radius " + v +
           "` or `map: {fill_radius: " + v + "}` in the scenario";
  }
  const double own = job.scenario.map.resolution;
  if (own > res + 1e-9)
    return "; the grid is finer (" + number_text(res) + " m) than the scenario's map.resolution (" +
           number_text(own) + " m): try --resolution " + number_text(own) +
           ", or a larger --fill-radius";
  return "";
}

/// The names of the suggestions for an error message (scan frame).
std::string suggestion_text(const MapJob& job, const Vec2d& start) {
  if (job.start_suggestions.empty())
    return "; no cell of the map is navigable for this vehicle" + job.navigability_hint;
  std::string s = "; the nearest navigable cells (scan frame): ";
  for (std::size_t k = 0; k < job.start_suggestions.size(); ++k) {
    const Vec2d& p = job.start_suggestions[k];
    s += (k ? "; " : "") + std::string("(") + fixed_text(p.x() + job.origin.x()) + ", " +
         fixed_text(p.y() + job.origin.y()) + "), " + fixed_text((p - start).norm()) + " m away";
    if (k + 1 == job.start_suggestions.size() && k > 0) s += ", in the largest drivable area";
  }
  return s + " (map.png rings them)" + job.navigability_hint;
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
  r.status = Status::BudgetSpent(source + ": the time limit ran out before the " + step +
                                 " step; nothing was planned");
  return r;
}

/// From the occupancy map on: navigability, the start check and (MapJobOptions::viewpoints)
/// the visibility stage.
MapJobRun finish_job(MapJob job, const MapJobOptions& opt) {
  const std::string& scan = job.source;
  if (spent(opt)) return out_of_time(std::nullopt, scan, "navigability", opt);
  if (job.has_scenario) {
    Box3d scan_bounds = job.map->occupied_bounds();
    scan_bounds.min += job.origin;
    scan_bounds.max += job.origin;
    // A tile reads no start (every passable cell is reachable): only its POIs are checked.
    Scenario checked = job.scenario;
    if (!opt.reachable_from_start) {
      checked.start.x = 0.5 * (scan_bounds.min.x() + scan_bounds.max.x());
      checked.start.y = 0.5 * (scan_bounds.min.y() + scan_bounds.max.y());
    }
    if (auto s = checked.validate_against(scan_bounds, 0.5 * job.scenario.sensor.max_range);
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
  // The vehicle's curves on this map (the maps are kept for the pictures).
  if (job.has_scenario)
    if (auto s = motion::check_turning_radius(job.scenario.vehicle.min_turning_radius,
                                              job.grid->geometry());
        !s.ok()) {
      run.status = s.with_context(scan);
      run.job.emplace(std::move(job));
      return run;
    }
  if (job.has_scenario && opt.reachable_from_start) {
    job.start_suggestions = start_suggestions(job);
    const Vec2d start = Vec2d(job.scenario.start.x, job.scenario.start.y) - job.origin.head<2>();
    if (!start_navigable(*job.grid, start))
      job.navigability_hint =
          navigability_hint(job, refine ? job.cloud->points : kNoPoints, nav_opt, start);
  }
  if (job.grid->count(density::Traversability::kFree) == 0) {
    run.status = Status::Invalid(scan + ": no drivable ground found (no horizontal surface with " +
                                 fixed_text(job.scenario.vehicle.height) +
                                 " m of free space above it)" + job.navigability_hint);
    run.job.emplace(std::move(job));
    return run;
  }
  if (job.has_scenario && opt.viewpoints) run.status = run_visibility(job, opt, &run.out_of_time);
  run.job.emplace(std::move(job));
  return run;
}

}  // namespace

std::vector<Vec2d> start_suggestions(const MapJob& job) {
  if (!job.grid) return {};
  const Vec2d start = Vec2d(job.scenario.start.x, job.scenario.start.y) - job.origin.head<2>();
  if (start_navigable(*job.grid, start)) return {};
  return nearest_standable(*job.grid, start);
}

Status run_visibility(MapJob& job, const MapJobOptions& opt, std::string* out_of_time_step) {
  if (!job.grid || !job.map)
    return Status::Internal("run_visibility: the map stage has not run on " + job.source);
  auto budget = [&](const char* step) {
    MapJobRun r = out_of_time(std::nullopt, job.source, step, opt);
    if (out_of_time_step) *out_of_time_step = r.out_of_time;
    return r.status;
  };
  if (spent(opt)) return budget("visibility");
  if (opt.on_step) opt.on_step("visibility");
  if (auto s = build_occlusion(job, opt); !s.ok()) return s;
  std::vector<Vec3d> pois;
  for (const Poi& p : job.scenario.pois) pois.push_back(p.position - job.origin);
  auto vo = visibility::ViewpointOptions::from_scenario(job.scenario);
  for (const Poi& p : job.scenario.pois) vo.normals.push_back(p.normal);
  vo.threads = opt.threads;
  vo.stride = opt.stride;
  vo.message_origin = job.origin;
  vo.reachable_from_start = opt.reachable_from_start;
  vo.cluster_block = opt.cluster_block;
  vo.drive = opt.observe.value_or(job.scenario.observe) == ObserveMode::kDrive;
  vo.stop = opt.stop ? &*opt.stop : nullptr;
  if (spent(opt)) return budget("viewpoints");
  const Vec2d start = Vec2d(job.scenario.start.x, job.scenario.start.y) - job.origin.head<2>();
  auto t4 = std::chrono::steady_clock::now();
  auto vs = visibility::compute_viewpoints(*job.grid, *job.map, *job.occlusion, pois, start, vo);
  if (!vs.ok()) {
    // Most often the start is off navigable ground: name where the vehicle could start.
    std::string msg = vs.status().message();
    if (vs.status().budget_spent()) {
      if (out_of_time_step) *out_of_time_step = "visibility";
      msg += "; nothing was planned";
    }
    if (!start_navigable(*job.grid, start)) msg += suggestion_text(job, start);
    return Status(vs.status().code(), msg).with_context(job.source);
  }
  job.viewpoints.emplace(std::move(vs).value());
  if (opt.reachable_from_start && opt.drop_shut_in) {
    const auto t5 = std::chrono::steady_clock::now();
    drop_shut_in(job, opt.hybrid_astar, opt.threads, opt.stop ? *opt.stop : StopCondition::never());
    job.times.shut_in = seconds_since(t5);
  }
  job.times.viewpoints = seconds_since(t4);
  return Status::Ok();
}

Status build_occlusion(MapJob& job, const MapJobOptions& opt) {
  if (!job.map) return Status::Internal("build_occlusion: no occupancy map in " + job.source);
  const auto t0 = std::chrono::steady_clock::now();
  visibility::EmbreeOptions eo;
  eo.geometry = opt.geometry;
  eo.build_threads = opt.threads;
  auto occ = visibility::make_embree_occlusion(*job.map, eo);
  if (!occ.ok()) return occ.status();
  job.occlusion = std::move(occ).value();
  job.times.occlusion_build = seconds_since(t0);
  return Status::Ok();
}

Status MapJobOptions::validate() const {
  if (resolution && (!(*resolution > 0.0) || !std::isfinite(*resolution)))
    return Status::Invalid("map job: resolution must be > 0 and finite");
  if (fill_radius && (!(*fill_radius >= 0.0) || !std::isfinite(*fill_radius)))
    return Status::Invalid("map job: fill_radius must be >= 0 and finite");
  if (ray_origin && !ray_origin->allFinite())
    return Status::Invalid("map job: ray_origin must be finite");
  if (threads < 1 || threads > 256) return Status::Invalid("map job: threads must be 1 to 256");
  if (stride < 1) return Status::Invalid("map job: stride must be >= 1");
  if (!(cluster_block >= 0.0) || !std::isfinite(cluster_block))
    return Status::Invalid("map job: cluster_block must be >= 0 and finite (0: unbounded)");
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
  // A limit that cannot hold the octree and navigability steps fails now, not after them.
  if (opt.stop)
    if (const auto left = opt.stop->remaining_seconds()) {
      const double need = map_steps_seconds(static_cast<double>(cloud.points.size()));
      if (*left < need) {
        char msg[320];
        std::snprintf(msg, sizeof msg,
                      ": the time limit leaves %.2f s, and the map stage's octree and "
                      "navigability steps need about %.2f s (%zu points at %.0f M points a "
                      "second each, a fast machine's rate); nothing was planned",
                      *left, need, cloud.points.size(), kMapPointsPerSecond / 1e6);
        MapJobRun r;
        r.out_of_time = "octree";
        r.status = Status::BudgetSpent(job.source + msg);
        return r;
      }
    }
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

}  // namespace scantour::planner
