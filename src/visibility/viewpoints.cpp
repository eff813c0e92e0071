#include "scantour/visibility/viewpoints.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <thread>

namespace scantour::visibility {
namespace {

std::string f2(double v) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(2);
  s << v;
  return s.str();
}

}  // namespace

const char* to_string(ViewpointKind k) {
  return k == ViewpointKind::kDirect ? "direct" : "indirect";
}

const char* to_string(Unobservable r) {
  switch (r) {
    case Unobservable::kInsideObstacle:
      return "inside_obstacle";
    case Unobservable::kOutOfRange:
      return "out_of_range";
    case Unobservable::kNotReachable:
      return "not_reachable";
    case Unobservable::kOccluded:
      return "occluded";
  }
  return "?";
}

ViewpointOptions ViewpointOptions::from_scenario(const Scenario& s) {
  ViewpointOptions o;
  o.sensor_height = s.sensor.height;
  o.max_range = s.sensor.max_range;
  o.min_elevation = s.sensor.min_elevation;
  o.max_elevation = s.sensor.max_elevation;
  return o;
}

Status ViewpointOptions::validate() const {
  if (!(sensor_height > 0.0) || !std::isfinite(sensor_height))
    return Status::Invalid("viewpoints: sensor height must be > 0");
  if (!(max_range > 0.0) || !std::isfinite(max_range))
    return Status::Invalid("viewpoints: max range must be > 0");
  if (stride < 1) return Status::Invalid("viewpoints: stride must be >= 1");
  if (threads < 1 || threads > 256) return Status::Invalid("viewpoints: threads must be 1 to 256");
  if (!std::isfinite(end_margin)) return Status::Invalid("viewpoints: end margin must be finite");
  if (!(direct_radius >= 0.0) || !std::isfinite(direct_radius))
    return Status::Invalid("viewpoints: direct radius must be >= 0");
  return Status::Ok();
}

Result<ViewpointSet> compute_viewpoints(const density::NavigabilityGrid& grid,
                                        const density::OccupancyMap& map,
                                        const OcclusionQuery& occlusion,
                                        std::span<const Vec3d> pois, const Vec2d& start,
                                        const ViewpointOptions& opt) {
  if (auto s = opt.validate(); !s.ok()) return s;
  const GridGeometry& geo = grid.geometry();
  const auto start_cell = geo.cell_of(start.x(), start.y());
  if (!start_cell)
    return Status::Invalid("the start (" + f2(start.x()) + ", " + f2(start.y()) +
                           ") lies outside the map");
  if (!grid.passable(start_cell->first, start_cell->second)) {
    const auto st = grid.state(start_cell->first, start_cell->second);
    return Status::Invalid(
        "the start (" + f2(start.x()) + ", " + f2(start.y()) + ") is not on navigable ground (" +
        (st == density::Traversability::kUnknown ? std::string("no ground was scanned there")
         : st == density::Traversability::kObstacle
             ? std::string("an obstacle, a step or a keep-out zone")
             : "clearance " + f2(grid.clearance(start_cell->first, start_cell->second)) +
                   " m, the vehicle needs " + f2(grid.options().pass_radius) + " m") +
        ")");
  }
  const int start_comp = grid.component(start_cell->first, start_cell->second);
  const double margin = opt.end_margin < 0 ? map.resolution() : opt.end_margin;
  const double R = opt.max_range;
  const std::size_t np = pois.size();

  // For each POI: the cells that see it, and whether any candidate (reachable or not) was in
  // range and whether any reachable one saw it.
  struct PerPoi {
    std::vector<std::uint32_t> seen_by;
    bool in_range = false;
    bool seen_unreachable = false;
    std::size_t rays = 0;
  };
  std::vector<PerPoi> per(np);
  auto work = [&](std::size_t first, std::size_t step) {
    std::vector<Segment> segs;
    std::vector<std::uint32_t> cells;
    std::vector<std::uint8_t> out;
    for (std::size_t p = first; p < np; p += step) {
      const Vec3d& q = pois[p];
      segs.clear();
      cells.clear();
      if (!q.allFinite()) continue;
      const int i0 =
          std::max(0, static_cast<int>(std::floor((q.x() - R - geo.x0) / geo.resolution)));
      const int i1 = std::min(geo.width - 1,
                              static_cast<int>(std::floor((q.x() + R - geo.x0) / geo.resolution)));
      const int j0 =
          std::max(0, static_cast<int>(std::floor((q.y() - R - geo.y0) / geo.resolution)));
      const int j1 = std::min(geo.height - 1,
                              static_cast<int>(std::floor((q.y() + R - geo.y0) / geo.resolution)));
      const int st = opt.stride;
      const double r2 = (R + geo.resolution) * (R + geo.resolution);
      for (int j = (j0 + st - 1) / st * st; j <= j1; j += st) {
        const double dy = geo.y0 + (j + 0.5) * geo.resolution - q.y();
        if (dy * dy > r2) continue;
        for (int i = (i0 + st - 1) / st * st; i <= i1; i += st) {
          if (!grid.standable(i, j)) continue;
          const Vec2d c = geo.center(i, j);
          const Vec3d eye(c.x(), c.y(), grid.ground(i, j) + opt.sensor_height);
          const Vec3d d = q - eye;
          const double dist = d.norm();
          if (dist > R) continue;
          const double elev = std::atan2(d.z(), d.head<2>().norm());
          if ((opt.min_elevation && elev < *opt.min_elevation) ||
              (opt.max_elevation && elev > *opt.max_elevation))
            continue;
          per[p].in_range = true;
          const Vec3d end = dist > margin ? Vec3d(q - d * (margin / dist)) : eye;
          segs.push_back({eye.cast<float>(), end.cast<float>()});
          cells.push_back(static_cast<std::uint32_t>(geo.index(i, j)));
        }
      }
      out.assign(segs.size(), 0);
      occlusion.occluded(segs, out);
      per[p].rays = segs.size();
      for (std::size_t k = 0; k < segs.size(); ++k) {
        if (out[k]) continue;
        const std::uint32_t cell = cells[k];
        const int ci = static_cast<int>(cell % static_cast<std::uint32_t>(geo.width));
        const int cj = static_cast<int>(cell / static_cast<std::uint32_t>(geo.width));
        if (grid.component(ci, cj) == start_comp) {
          per[p].seen_by.push_back(cell);
        } else {
          per[p].seen_unreachable = true;
        }
      }
    }
  };
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t nthreads =
      std::min<std::size_t>(static_cast<std::size_t>(opt.threads), std::max<std::size_t>(np, 1));
  if (nthreads <= 1) {
    work(0, 1);
  } else {
    std::vector<std::thread> pool;
    for (std::size_t t = 0; t < nthreads; ++t) pool.emplace_back(work, t, nthreads);
    for (auto& th : pool) th.join();
  }
  ViewpointSet out;
  out.ray_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& pp : per) out.rays_cast += pp.rays;

  // Cell -> POIs seen, as sorted (cell, poi) pairs.
  std::vector<std::pair<std::uint32_t, std::int32_t>> pairs;
  for (std::size_t p = 0; p < np; ++p)
    for (std::uint32_t c : per[p].seen_by) pairs.emplace_back(c, static_cast<std::int32_t>(p));
  std::sort(pairs.begin(), pairs.end());
  out.seen_count = Grid2D<std::uint16_t>(geo, 0);
  for (const auto& pr : pairs) ++out.seen_count[pr.first];
  auto pois_of = [&](std::uint32_t cell) {
    std::vector<PoiId> v;
    auto it = std::lower_bound(pairs.begin(), pairs.end(),
                               std::pair<std::uint32_t, std::int32_t>{cell, -1});
    for (; it != pairs.end() && it->first == cell; ++it) v.push_back(PoiId(it->second));
    return v;
  };
  auto make = [&](std::uint32_t cell, ViewpointKind kind) {
    Viewpoint v;
    v.kind = kind;
    v.cell_i = static_cast<int>(cell % static_cast<std::uint32_t>(geo.width));
    v.cell_j = static_cast<int>(cell / static_cast<std::uint32_t>(geo.width));
    const Vec2d c = geo.center(v.cell_i, v.cell_j);
    v.sensor = Vec3d(c.x(), c.y(), grid.ground(v.cell_i, v.cell_j) + opt.sensor_height);
    v.clearance = grid.clearance(v.cell_i, v.cell_j);
    v.sees = pois_of(cell);
    return v;
  };

  // Direct viewpoints and the reasons of the POIs nobody sees.
  for (std::size_t p = 0; p < np; ++p) {
    const PoiId id(p);
    if (per[p].seen_by.empty()) {
      UnobservedPoi u{id, Unobservable::kOccluded, ""};
      if (pois[p].allFinite() && map.is_occupied(map.voxel_of(pois[p]))) {
        u.reason = Unobservable::kInsideObstacle;
        u.message = "it lies inside an occupied voxel";
      } else if (!per[p].in_range) {
        u.reason = Unobservable::kOutOfRange;
        u.message = "no navigable position lies within the sensor's range (" + f2(R) + " m)";
      } else if (per[p].seen_unreachable) {
        u.reason = Unobservable::kNotReachable;
        u.message = "it is visible only from ground the vehicle cannot reach from the start";
      } else {
        u.message = "every sight line from a navigable position in range is blocked";
      }
      out.unobserved.push_back(std::move(u));
      continue;
    }
    // Within direct_radius: the largest clearance (then the nearer, then the lower index);
    // else the nearest.
    std::uint32_t best = per[p].seen_by.front();
    double best_d = INFINITY;
    float best_c = -1.0f;
    bool best_close = false;
    for (std::uint32_t c : per[p].seen_by) {
      const int ci = static_cast<int>(c % static_cast<std::uint32_t>(geo.width));
      const int cj = static_cast<int>(c / static_cast<std::uint32_t>(geo.width));
      const Vec2d cc = geo.center(ci, cj);
      const double d =
          (Vec3d(cc.x(), cc.y(), grid.ground(ci, cj) + opt.sensor_height) - pois[p]).norm();
      const float cl = grid.clearance(ci, cj);
      const bool close = d <= opt.direct_radius;
      bool take;
      if (close != best_close) {
        take = close;
      } else if (close) {
        take = cl > best_c ||
               (cl == best_c && (d < best_d - 1e-9 || (std::abs(d - best_d) <= 1e-9 && c < best)));
      } else {
        take = d < best_d - 1e-9 ||
               (std::abs(d - best_d) <= 1e-9 && (cl > best_c || (cl == best_c && c < best)));
      }
      if (take) {
        best = c;
        best_d = d;
        best_c = cl;
        best_close = close;
      }
    }
    Viewpoint v = make(best, ViewpointKind::kDirect);
    v.for_poi = id;
    out.viewpoints.push_back(std::move(v));
  }

  // Indirect viewpoints: clusters (8-neighbour) of cells seeing two or more POIs.
  Grid2D<int> cluster(geo, -1);
  std::vector<std::pair<int, int>> stack;
  for (const auto& pr : pairs) {
    const std::uint32_t cell = pr.first;
    const int ci = static_cast<int>(cell % static_cast<std::uint32_t>(geo.width));
    const int cj = static_cast<int>(cell / static_cast<std::uint32_t>(geo.width));
    if (out.seen_count[cell] < 2 || cluster(ci, cj) >= 0) continue;
    const int id = out.num_clusters++;
    cluster(ci, cj) = id;
    stack.assign(1, {ci, cj});
    std::uint32_t hot = cell;
    while (!stack.empty()) {
      auto [x, y] = stack.back();
      stack.pop_back();
      const auto k = static_cast<std::uint32_t>(geo.index(x, y));
      const auto n = out.seen_count[k], nh = out.seen_count[hot];
      const int hi = static_cast<int>(hot % static_cast<std::uint32_t>(geo.width));
      const int hj = static_cast<int>(hot / static_cast<std::uint32_t>(geo.width));
      if (n > nh || (n == nh && (grid.clearance(x, y) > grid.clearance(hi, hj) ||
                                 (grid.clearance(x, y) == grid.clearance(hi, hj) && k < hot))))
        hot = k;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const int nx = x + di, ny = y + dj;
          if (!geo.contains(nx, ny) || cluster(nx, ny) >= 0 || out.seen_count(nx, ny) < 2) continue;
          cluster(nx, ny) = id;
          stack.emplace_back(nx, ny);
        }
    }
    Viewpoint v = make(hot, ViewpointKind::kIndirect);
    v.cluster = id;
    out.viewpoints.push_back(std::move(v));
  }

  std::vector<std::vector<PoiId>> rows;
  for (const Viewpoint& v : out.viewpoints) rows.push_back(v.sees);
  out.matrix = VisibilityMatrix(np, std::move(rows));
  return out;
}

}  // namespace scantour::visibility
