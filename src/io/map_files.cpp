// The map job's files and its picture (io/plan_files.hpp).

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "scantour/core/text.hpp"
#include "scantour/io/plan_files.hpp"
#include "scantour/io/render.hpp"

namespace scantour::io {
namespace {

std::vector<CellClass> classes(const density::NavigabilityGrid& g) {
  const GridGeometry& geo = g.geometry();
  std::vector<CellClass> out(geo.size());
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i) {
      const auto s = g.state(i, j);
      out[geo.index(i, j)] = s == density::Traversability::kUnknown    ? CellClass::kUnknown
                             : s == density::Traversability::kObstacle ? CellClass::kObstacle
                             : g.standable(i, j)                       ? CellClass::kStandable
                                                                       : CellClass::kFree;
    }
  return out;
}

}  // namespace

std::string viewpoints_json(const planner::MapJob& job) {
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
    // Colocated POIs merged into this one (scantour map): their ids, one entry for the set.
    if (p < job.merged_ids.size() && !job.merged_ids[p].empty())
      pois.back()["merged"] = job.merged_ids[p];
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
    un.push_back(e);
    // Each POI merged into it has its status and reason.
    if (u.poi.index() < job.merged_ids.size())
      for (const auto& id : job.merged_ids[u.poi.index()]) {
        e["id"] = id;
        un.push_back(e);
      }
  }
  j["unobserved"] = un;
  j["weights"] = vs.matrix.weights();
  j["stats"] = {
      {"rays", vs.rays_cast}, {"ray_seconds", vs.ray_seconds}, {"clusters", vs.num_clusters}};
  return json_text(j, 2) + "\n";
}

MapDrawing map_drawing(const planner::MapJob& job, const std::vector<PathPose>& drive,
                       const std::vector<Vec2d>& stops, const PictureOptions& pictures) {
  const auto& grid = *job.grid;
  MapDrawing d;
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
    // The pockets: reachable on the grid, not by the vehicle (drop_shut_in).
    if (!d.reachable.empty())
      for (std::uint32_t c : job.viewpoints->pocket_cells)
        if (c < d.reachable.size() && d.reachable[c]) d.reachable[c] = 2;
    for (const auto& u : job.viewpoints->unobserved) d.pois[u.poi.index()].observed = false;
    for (const auto& v : job.viewpoints->viewpoints) {
      // Pass-by candidates are places along the drive, not views: the drive shows them.
      if (v.kind == visibility::ViewpointKind::kPassBy) continue;
      MapDrawing::View view{v.sensor.head<2>(), v.kind == visibility::ViewpointKind::kDirect, {}};
      for (PoiId p : v.sees) view.sees.push_back(p.value);
      d.views.push_back(std::move(view));
    }
    // POIs merged into one (scantour map) count one by one, and the disc says for how many.
    std::size_t all = job.scenario.pois.size(), unobservable = 0;
    for (std::size_t k = 0; k < job.merged_ids.size() && k < d.pois.size(); ++k)
      if (!job.merged_ids[k].empty()) {
        all += job.merged_ids[k].size();
        d.pois[k].id += " (+" + std::to_string(job.merged_ids[k].size()) + ")";
      }
    for (const auto& u : job.viewpoints->unobserved)
      unobservable +=
          1 + (u.poi.index() < job.merged_ids.size() ? job.merged_ids[u.poi.index()].size() : 0);
    d.subtitle = std::to_string(job.viewpoints->viewpoints.size()) + " viewpoints, " +
                 std::to_string(all - unobservable) + " of " + std::to_string(all) +
                 " POIs observable";
  } else if (job.has_scenario && d.reachable.empty()) {
    d.subtitle = job.start_suggestions.empty()
                     ? "the start is not on navigable ground, and no cell is for this vehicle"
                     : "the start is not on navigable ground: the rings are the nearest cells "
                       "that are";
  }
  d.drive = drive;
  d.stops = stops;
  for (const auto& [a, b] : pictures.grid_lines)
    d.grid_lines.emplace_back(a - job.origin.head<2>(), b - job.origin.head<2>());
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
    Rect v{lo - Vec2d::Constant(margin), hi + Vec2d::Constant(margin)};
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

Result<std::string> map_picture(const planner::MapJob& job, const std::vector<PathPose>& drive,
                                const std::vector<Vec2d>& stops, const PictureOptions& pictures) {
  return render_map_png(map_drawing(job, drive, stops, pictures));
}

Status write_map_outputs(const planner::MapJob& job, const std::string& dir, Overwrite ow,
                         const PictureOptions& pictures) {
  const auto& grid = *job.grid;
  const auto cells = classes(grid);
  OutputSet out(dir, ow);  // all or nothing
  out.add("occupancy.bt", job.map->to_bt());
  out.add("navigability.pgm", encode_pgm(grid.geometry(), cells));
  out.add("navigability.yaml", encode_map_yaml("navigability.pgm", grid.geometry(), job.origin));
  if (job.viewpoints) out.add("viewpoints.json", viewpoints_json(job));
  out.add("map.png", map_picture(job, {}, {}, pictures));
  return out.commit();
}

}  // namespace scantour::io
