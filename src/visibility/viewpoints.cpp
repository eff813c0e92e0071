#include "scantour/visibility/viewpoints.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <sstream>
#include <tuple>

#include "scantour/core/paced_loop.hpp"
#include "scantour/core/parallel.hpp"
#include "scantour/core/text.hpp"
#include "scantour/core/timing.hpp"

namespace scantour::visibility {
namespace {

/// The sensor's quality limits that are set, for the message of an out_of_range POI.
std::string limits_text(const SensorReach& r) {
  std::string t;
  if (r.max_incidence) t += ", incidence at most " + fixed_text(*r.max_incidence) + " rad";
  if (r.max_point_spacing) {
    std::ostringstream s;
    s << *r.max_point_spacing;
    t += ", point spacing at most " + s.str() + " m";
  }
  return t;
}

std::string xyz(const Vec3d& p) {
  return "(" + fixed_text(p.x()) + ", " + fixed_text(p.y()) + ", " + fixed_text(p.z()) + ")";
}

/// The cells [first, last] along one axis of a grid of `n` cells from `x0` at `res` that a
/// window [lo, hi] (m) overlaps, clamped to the grid (first > last: none). The window may be far
/// wider than the grid (a sensor range of 10 km over a room): the cell numbers are clamped as
/// doubles before they become int, so that no conversion overflows.
std::pair<int, int> cell_span(double lo, double hi, double x0, double res, int n) {
  const double last = static_cast<double>(n - 1);
  const double a = std::clamp(std::floor((lo - x0) / res), 0.0, std::max(last, 0.0) + 1.0);
  const double b = std::clamp(std::floor((hi - x0) / res), -1.0, last);
  return {static_cast<int>(a), static_cast<int>(b)};
}

}  // namespace

const char* to_string(ViewpointKind k) {
  return k == ViewpointKind::kDirect     ? "direct"
         : k == ViewpointKind::kIndirect ? "indirect"
                                         : "pass_by";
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
    case Unobservable::kNoStandingRoom:
      return "no_standing_room";
  }
  return "?";
}

ViewpointOptions ViewpointOptions::from_scenario(const Scenario& s) {
  ViewpointOptions o;
  static_cast<SensorReach&>(o) = SensorReach::from_scenario(s);
  return o;
}

Status ViewpointOptions::validate() const {
  if (!(sensor_height > 0.0) || !std::isfinite(sensor_height))
    return Status::Invalid("viewpoints: sensor height must be > 0");
  if (!(max_range > 0.0) || !std::isfinite(max_range))
    return Status::Invalid("viewpoints: max range must be > 0");
  if (stride < 1) return Status::Invalid("viewpoints: stride must be >= 1");
  if (threads < 1 || threads > 256) return Status::Invalid("viewpoints: threads must be 1 to 256");
  if (!message_origin.allFinite())
    return Status::Invalid("viewpoints: the message origin must be finite");
  if (!(direct_radius >= 0.0) || !std::isfinite(direct_radius))
    return Status::Invalid("viewpoints: direct radius must be >= 0");
  if (surface_tolerance && (!(*surface_tolerance >= 0.0) || !std::isfinite(*surface_tolerance)))
    return Status::Invalid("viewpoints: the surface tolerance must be >= 0 m and finite");
  if (!(cluster_block >= 0.0) || !std::isfinite(cluster_block))
    return Status::Invalid("viewpoints: cluster block must be >= 0 and finite (0: unbounded)");
  return Status::Ok();
}

namespace {

/// What compute_viewpoints works on, and the rules its steps share.
struct ViewContext {
  const density::NavigabilityGrid& grid;
  const density::OccupancyMap& map;
  const OcclusionQuery& occlusion;
  const ViewpointOptions& opt;
  const GridGeometry& geo;
  int start_comp;  ///< the start's component: the reachable cells (unless opt.reachable_from_start
                   ///< is off)
  double res;      ///< the voxels' edge
  double tolerance;  ///< m, the sight lines' surface tolerance (SensorReach::surface_tolerance)

  /// The vehicle can reach cell (i, j) (ViewpointOptions::reachable_from_start).
  bool reachable(int i, int j) const {
    return opt.reachable_from_start ? grid.component(i, j) == start_comp : grid.passable(i, j);
  }
  /// The cluster block of cell (i, j) (ViewpointOptions::cluster_block; 0 when unbounded).
  std::pair<std::int64_t, std::int64_t> block(int i, int j) const {
    if (!(opt.cluster_block > 0.0)) return {0, 0};
    const Vec2d c = geo.center(i, j);
    return {static_cast<std::int64_t>(cell_floor(c.x() / opt.cluster_block)),
            static_cast<std::int64_t>(cell_floor(c.y() / opt.cluster_block))};
  }

  int cell_i(std::uint32_t cell) const {
    return static_cast<int>(cell % static_cast<std::uint32_t>(geo.width));
  }
  int cell_j(std::uint32_t cell) const {
    return static_cast<int>(cell / static_cast<std::uint32_t>(geo.width));
  }
  /// The sensor above cell (i, j).
  Vec3d eye(int i, int j) const {
    const Vec2d c = geo.center(i, j);
    return Vec3d(c.x(), c.y(), grid.ground(i, j) + opt.sensor_height);
  }
  /// The direction d (eye to target) lies outside the vertical field of view.
  bool out_of_view(const Vec3d& d) const {
    const double elev = std::atan2(d.z(), d.head<2>().norm());
    return (opt.min_elevation && elev < *opt.min_elevation) ||
           (opt.max_elevation && elev > *opt.max_elevation);
  }
  /// A local position in the user's frame, for a message.
  std::string xyzo(const Vec3d& local) const { return xyz(local + opt.message_origin); }
};

/// The start's component, or why the start cannot be one.
Result<int> start_component(const density::NavigabilityGrid& grid, const Vec2d& start) {
  const auto start_cell = grid.geometry().cell_of(start.x(), start.y());
  if (!start_cell)
    return Status::Invalid("the start (" + fixed_text(start.x()) + ", " + fixed_text(start.y()) +
                           ") lies outside the map");
  if (!grid.passable(start_cell->first, start_cell->second)) {
    const auto st = grid.state(start_cell->first, start_cell->second);
    return Status::Invalid(
        "the start (" + fixed_text(start.x()) + ", " + fixed_text(start.y()) +
        ") is not on navigable ground (" +
        (st == density::Traversability::kUnknown ? std::string("no ground was scanned there")
         : st == density::Traversability::kObstacle
             ? std::string("an obstacle, a step or a keep-out zone")
             : "clearance " + fixed_text(grid.clearance(start_cell->first, start_cell->second)) +
                   " m, the vehicle needs " + fixed_text(grid.options().pass_radius) + " m") +
        ")");
  }
  return grid.component(start_cell->first, start_cell->second);
}

/// For each POI: the reachable cells that see it, and for the reasons of a POI nobody
/// reachable sees: the nearest standable cell in range (any component), the nearest reachable
/// one in range, and the nearest unreachable one that sees it (cell index, or -1).
struct PerPoi {
  std::vector<std::uint32_t> seen_by;
  std::int64_t nearest_standable = -1, nearest_reachable = -1, nearest_unreachable_seen = -1;
  std::int64_t nearest_reachable_ground = -1;  // passable, not standable
  double d_standable = INFINITY, d_reachable = INFINITY, d_unreachable_seen = INFINITY;
  double d_reachable_ground = INFINITY;
  bool occupied_voxel = false;
  std::optional<Vec3d> normal;  ///< unit; only where a quality limit is set
  std::size_t rays = 0;
};

struct Scratch {  // buffers kept per worker
  std::vector<Segment> segs;
  std::vector<std::uint32_t> cells;
  std::vector<double> dists;
  std::vector<std::uint8_t> out, out2;
  std::vector<std::uint8_t> ground_only;  ///< per sight line: from reachable ground, not standable
  std::vector<std::uint32_t> ground_seen;
  std::vector<std::pair<std::size_t, Segment>> second;
  std::vector<Segment> segs2;
};

/// The first sight line from every standable cell in range and view of POI q (its cell and
/// distance beside it; the second line, where there is one, in `second`), and the nearest
/// cells of each kind in range.
void collect_sight_lines(const ViewContext& sc, const Vec3d& q, PerPoi& pp, Scratch& w) {
  const GridGeometry& geo = sc.geo;
  const density::NavigabilityGrid& grid = sc.grid;
  const double R = sc.opt.max_range;
  const auto [i0, i1] = cell_span(q.x() - R, q.x() + R, geo.x0, geo.resolution, geo.width);
  const auto [j0, j1] = cell_span(q.y() - R, q.y() + R, geo.y0, geo.resolution, geo.height);
  const int st = sc.opt.stride;
  const double r2 = (R + geo.resolution) * (R + geo.resolution);
  for (int j = (j0 + st - 1) / st * st; j <= j1; j += st) {
    const double dy = geo.y0 + (j + 0.5) * geo.resolution - q.y();
    if (dy * dy > r2) continue;
    for (int i = (i0 + st - 1) / st * st; i <= i1; i += st) {
      const bool standable = grid.standable(i, j);
      // Reachable ground where the vehicle cannot stand: only for the reason of a POI.
      if (!standable && !sc.reachable(i, j)) continue;
      const Vec3d eye = sc.eye(i, j);
      const Vec3d d = q - eye;
      const double dist = d.norm();
      if (dist > R) continue;
      if (sc.out_of_view(d)) continue;
      // The quality limits, as for a drive sample standing still (SensorReach::quality).
      if (sc.opt.has_limits() && !sc.opt.within_limits(sc.opt.quality(d, pp.normal, 0.0))) continue;
      const auto cell = static_cast<std::uint32_t>(geo.index(i, j));
      if (!standable) {
        if (dist < pp.d_reachable_ground) {
          pp.d_reachable_ground = dist;
          pp.nearest_reachable_ground = cell;
        }
        // A drive-by plan's car need not stand: it sees from ground it passes (sort_seers).
        if (!sc.opt.drive) continue;
      } else {
        if (dist < pp.d_standable) {
          pp.d_standable = dist;
          pp.nearest_standable = cell;
        }
        if (sc.reachable(i, j) && dist < pp.d_reachable) {
          pp.d_reachable = dist;
          pp.nearest_reachable = cell;
        }
      }
      w.ground_only.push_back(standable ? 0 : 1);
      Segment two[2];
      const int n = sight_lines(eye, q, sc.res, pp.occupied_voxel, sc.tolerance, two);
      w.segs.push_back(two[0]);
      if (n == 2) w.second.push_back({w.segs.size() - 1, two[1]});
      w.cells.push_back(cell);
      w.dists.push_back(dist);
    }
  }
}

/// Casts the collected sight lines: w.out[k] is set when every line of cell k is blocked.
void cast_sight_lines(const ViewContext& sc, PerPoi& pp, Scratch& w) {
  w.out.assign(w.segs.size(), 0);
  sc.occlusion.occluded(w.segs, w.out);
  pp.rays = w.segs.size();
  // The second sight line (towards the POI) of the POI in an occupied voxel, where the
  // first one was blocked.
  w.segs2.clear();
  for (const auto& [k, seg] : w.second)
    if (w.out[k]) w.segs2.push_back(seg);
  if (!w.segs2.empty()) {
    w.out2.assign(w.segs2.size(), 0);
    sc.occlusion.occluded(w.segs2, w.out2);
    pp.rays += w.segs2.size();
    std::size_t m = 0;
    for (const auto& [k, seg] : w.second)
      if (w.out[k]) w.out[k] = w.out2[m++];
  }
}

/// The cells with a clear sight line: reachable ones into pp.seen_by, the nearest unreachable
/// one aside. Tight cells (the vehicle fits in some headings only) see a POI only when no open
/// cell (room to stand in any heading) does: a drive to a tight cell is a hard manoeuvre, and
/// open cells keep the tour's arcs cheap (issue 13's narrow streets need the tight ones).
void sort_seers(const ViewContext& sc, PerPoi& pp, Scratch& w) {
  const density::NavigabilityGrid& grid = sc.grid;
  w.ground_seen.clear();
  for (std::size_t k = 0; k < w.segs.size(); ++k) {
    if (w.out[k]) continue;
    const std::uint32_t cell = w.cells[k];
    if (w.ground_only[k]) {
      w.ground_seen.push_back(cell);
    } else if (sc.reachable(sc.cell_i(cell), sc.cell_j(cell))) {
      pp.seen_by.push_back(cell);
    } else if (w.dists[k] < pp.d_unreachable_seen) {
      pp.d_unreachable_seen = w.dists[k];
      pp.nearest_unreachable_seen = cell;
    }
  }
  // Drive-by plans: reachable ground where the car cannot stand sees a POI only when no
  // standable cell does (the drive passes there; the hybrid A* checks its footprint at the goal).
  if (pp.seen_by.empty()) pp.seen_by.swap(w.ground_seen);
  auto open = [&](std::uint32_t c) {
    return grid.clearance(sc.cell_i(c), sc.cell_j(c)) >= grid.options().stand_radius;
  };
  if (std::any_of(pp.seen_by.begin(), pp.seen_by.end(), open))
    pp.seen_by.erase(std::remove_if(pp.seen_by.begin(), pp.seen_by.end(),
                                    [&](std::uint32_t c) { return !open(c); }),
                     pp.seen_by.end());
}

/// Who sees POI q, into pp (w: this worker's buffers).
void sight_poi(const ViewContext& sc, const Vec3d& q, const std::optional<Vec3d>& given, PerPoi& pp,
               Scratch& w) {
  w.segs.clear();
  w.cells.clear();
  w.dists.clear();
  w.second.clear();
  w.ground_only.clear();
  if (!q.allFinite()) return;
  pp.occupied_voxel = sc.map.is_occupied(sc.map.voxel_of(q));
  if (sc.opt.has_limits()) pp.normal = poi_normal(sc.map, q, given);
  collect_sight_lines(sc, q, pp, w);
  cast_sight_lines(sc, pp, w);
  sort_seers(sc, pp, w);
}

/// Cell -> POIs seen, as sorted (cell, poi) pairs.
using CellPoi = std::pair<std::uint32_t, std::int32_t>;

/// A counting sort by cell over the grid's `cells`: O(pairs + cells), the POIs of a cell in
/// increasing order (the order of std::sort on the pairs, at a tenth of its time for 10^7 pairs).
std::vector<CellPoi> cell_poi_pairs(const std::vector<PerPoi>& per, std::size_t cells) {
  std::vector<std::size_t> start(cells + 1, 0);
  for (const auto& pp : per)
    for (std::uint32_t c : pp.seen_by) ++start[c + 1];
  for (std::size_t c = 0; c < cells; ++c) start[c + 1] += start[c];
  std::vector<CellPoi> pairs(start[cells]);
  for (std::size_t p = 0; p < per.size(); ++p)
    for (std::uint32_t c : per[p].seen_by) pairs[start[c]++] = {c, static_cast<std::int32_t>(p)};
  return pairs;
}

Viewpoint make_viewpoint(const ViewContext& sc, const std::vector<CellPoi>& pairs,
                         std::uint32_t cell, ViewpointKind kind) {
  Viewpoint v;
  v.kind = kind;
  v.cell_i = sc.cell_i(cell);
  v.cell_j = sc.cell_j(cell);
  v.sensor = sc.eye(v.cell_i, v.cell_j);
  v.clearance = sc.grid.clearance(v.cell_i, v.cell_j);
  auto it = std::lower_bound(pairs.begin(), pairs.end(), CellPoi{cell, -1});
  for (; it != pairs.end() && it->first == cell; ++it) v.sees.push_back(PoiId(it->second));
  return v;
}

/// The sensor above a cell given by its index.
Vec3d sensor_of(const ViewContext& sc, std::int64_t cell) {
  const int ci = static_cast<int>(cell % sc.geo.width), cj = static_cast<int>(cell / sc.geo.width);
  return sc.eye(ci, cj);
}

/// The reachable standable positions within range of q plus reach_m, nearest first (ties by
/// position), at most kNudgeEyes.
constexpr std::size_t kNudgeEyes = 128, kNudgeCandidates = 1000;

std::vector<std::pair<double, Vec3d>> nudge_eyes(const ViewContext& sc, const Vec3d& q,
                                                 double reach_m) {
  const GridGeometry& geo = sc.geo;
  std::vector<std::pair<double, Vec3d>> eyes;
  const double rr = sc.opt.max_range + reach_m;
  const auto [i0, i1] = cell_span(q.x() - rr, q.x() + rr, geo.x0, geo.resolution, geo.width);
  const auto [j0, j1] = cell_span(q.y() - rr, q.y() + rr, geo.y0, geo.resolution, geo.height);
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      if (!sc.grid.standable(i, j) || !sc.reachable(i, j)) continue;
      const Vec3d eye = sc.eye(i, j);
      const double d = (eye - q).norm();
      if (d <= rr) eyes.emplace_back(d, eye);
    }
  std::sort(eyes.begin(), eyes.end(), [](const auto& a, const auto& b) {
    return a.first < b.first || (a.first == b.first && std::tie(a.second.x(), a.second.y()) <
                                                           std::tie(b.second.x(), b.second.y()));
  });
  if (eyes.size() > kNudgeEyes) eyes.resize(kNudgeEyes);
  return eyes;
}

/// The voxel offsets within reach_m (voxels of edge res, `reach` of them at most along an
/// axis), nearest first, at most kNudgeCandidates: {d2, dz, dy, dx}.
std::vector<std::array<int, 4>> nudge_offsets(int reach, double res, double reach_m) {
  std::vector<std::array<int, 4>> offsets;
  for (int dz = -reach; dz <= reach; ++dz)
    for (int dy = -reach; dy <= reach; ++dy)
      for (int dx = -reach; dx <= reach; ++dx) {
        const int d2 = dx * dx + dy * dy + dz * dz;
        if (d2 > 0 && d2 * res * res <= reach_m * reach_m) offsets.push_back({d2, dz, dy, dx});
      }
  std::sort(offsets.begin(), offsets.end());
  if (offsets.size() > kNudgeCandidates) offsets.resize(kNudgeCandidates);
  return offsets;
}

/// The nearest voxel centre within a metre (two voxels at least) of an unobserved POI that
/// one of the reachable standable positions nearest the POI sees (in range and field of
/// view, by the rule of sight_lines): where the POI could be moved to be observed, and the
/// position that sees it. Checks up to kNudgeCandidates voxels, nearest first, against the
/// kNudgeEyes nearest positions.
std::optional<std::pair<Vec3d, Vec3d>> nudge(const ViewContext& sc, const Vec3d& q) {
  const density::OccupancyMap& map = sc.map;
  const double res = sc.res;
  const double reach_m = std::max(1.0, 2.0 * res);
  const auto eyes = nudge_eyes(sc, q, reach_m);
  if (eyes.empty()) return std::nullopt;
  const density::VoxelIndex v = map.voxel_of(q);
  const int reach = static_cast<int>(std::ceil(reach_m / res));
  std::vector<Segment> segs;
  std::vector<std::size_t> eye_of;
  std::vector<std::uint8_t> blocked;
  for (const auto& o : nudge_offsets(reach, res, reach_m)) {
    const Vec3d c = map.center_of({v.x + o[3], v.y + o[2], v.z + o[1]});
    if (poi_enclosed(map, c)) continue;
    const bool occ = map.is_occupied(map.voxel_of(c));
    segs.clear();
    eye_of.clear();
    for (std::size_t e = 0; e < eyes.size(); ++e) {
      const Vec3d d = c - eyes[e].second;
      if (d.norm() > sc.opt.max_range) continue;
      if (sc.out_of_view(d)) continue;
      Segment two[2];
      const int n = sight_lines(eyes[e].second, c, res, occ, sc.tolerance, two);
      for (int k = 0; k < n; ++k) {
        segs.push_back(two[k]);
        eye_of.push_back(e);
      }
    }
    if (segs.empty()) continue;
    blocked.assign(segs.size(), 1);
    sc.occlusion.occluded(segs, blocked);
    for (std::size_t k = 0; k < segs.size(); ++k)
      if (!blocked[k]) return std::make_pair(c, eyes[eye_of[k]].second);
  }
  return std::nullopt;
}

void add_nudge(const ViewContext& sc, UnobservedPoi& u, const Vec3d& q) {
  if (const auto n = nudge(sc, q)) {
    u.nudge_to = n->first;
    u.message += "; moved " + fixed_text((n->first - q).norm()) + " m, to " + sc.xyzo(n->first) +
                 ", it would be seen from " + sc.xyzo(n->second);
  }
}

/// The reachable standable cell nearest q (by the horizontal distance of its centre; rings of
/// cells around q's column, ended once no nearer cell can follow): "; the nearest position the
/// vehicle can reach is ..., D m from it", or "" when it can reach none. O((D / cell)^2) cells.
std::string nearest_reachable_text(const ViewContext& sc, const Vec3d& q) {
  const GridGeometry& geo = sc.geo;
  const double res = geo.resolution;
  const double ci = std::clamp(std::floor((q.x() - geo.x0) / res), 0.0, geo.width - 1.0);
  const double cj = std::clamp(std::floor((q.y() - geo.y0) / res), 0.0, geo.height - 1.0);
  const int i0 = static_cast<int>(ci), j0 = static_cast<int>(cj);
  const int rmax = std::max({i0, geo.width - 1 - i0, j0, geo.height - 1 - j0});
  double best = INFINITY;
  std::int64_t at = -1;
  for (int r = 0; r <= rmax; ++r) {
    if ((r - 1) * res > best) break;
    for (int j = j0 - r; j <= j0 + r; ++j)
      for (int i = i0 - r; i <= i0 + r; ++i) {
        if (std::max(std::abs(i - i0), std::abs(j - j0)) != r || !geo.contains(i, j)) continue;
        if (!sc.grid.standable(i, j) || !sc.reachable(i, j)) continue;
        const double d = (geo.center(i, j) - q.head<2>()).norm();
        if (d < best) {
          best = d;
          at = geo.index(i, j);
        }
      }
  }
  if (at < 0) return "; the vehicle can reach no standable position on this map";
  const Vec3d p = sensor_of(sc, at);
  return "; the nearest position the vehicle can reach is " + sc.xyzo(p) + ", " +
         fixed_text((p - q).norm()) + " m from it";
}

/// kOccluded: every sight line from a reachable position in range is blocked; the message names
/// the first occupied voxel met from the nearest position.
void explain_occluded(const ViewContext& sc, const PerPoi& pp, std::int64_t nearest, const Vec3d& q,
                      UnobservedPoi& u) {
  u.reason = Unobservable::kOccluded;
  u.nearest_position = sensor_of(sc, nearest);
  u.message = "every sight line from a reachable position in range is blocked";
  Segment segs_near[2];
  const int n =
      sight_lines(*u.nearest_position, q, sc.res, pp.occupied_voxel, sc.tolerance, segs_near);
  if (const auto hit = first_occupied_voxel(sc.map, segs_near[n - 1])) {
    u.blocked_at = sc.map.center_of(*hit);
    u.message += "; from the nearest, " + sc.xyzo(*u.nearest_position) +
                 ", by the occupied voxel at " + sc.xyzo(*u.blocked_at) + ", " +
                 fixed_text((q - *u.blocked_at).norm()) + " m in front of it";
  }
  add_nudge(sc, u, q);
}

/// The reason of a POI no reachable position sees (the order of Unobservable's comment).
UnobservedPoi explain(const ViewContext& sc, const PerPoi& pp, const Vec3d& q, PoiId id) {
  UnobservedPoi u{id, Unobservable::kOccluded, "", std::nullopt, std::nullopt, std::nullopt};
  if (!q.allFinite()) {
    u.reason = Unobservable::kOutOfRange;
    u.message = "its position is not finite";
    return u;
  }
  if (poi_enclosed(sc.map, q)) {
    u.reason = Unobservable::kInsideObstacle;
    u.message =
        "it is enclosed by occupied voxels (its voxel and the six around it), so no sight "
        "line can reach it";
    add_nudge(sc, u, q);
    return u;
  }
  if (pp.nearest_unreachable_seen >= 0) {
    u.reason = Unobservable::kNotReachable;
    u.nearest_position = sensor_of(sc, pp.nearest_unreachable_seen);
    u.message =
        "it is visible only from ground the vehicle cannot reach from the start; the "
        "nearest such position is " +
        sc.xyzo(*u.nearest_position) + ", " + fixed_text(pp.d_unreachable_seen) + " m from it" +
        nearest_reachable_text(sc, q);
    return u;
  }
  // A drive-by plan's car need not stand: reachable ground in range whose every sight line is
  // blocked makes the POI occluded, never short of standing room.
  if (sc.opt.drive && pp.nearest_reachable < 0 && pp.nearest_reachable_ground >= 0) {
    explain_occluded(sc, pp, pp.nearest_reachable_ground, q, u);
    return u;
  }
  if (pp.nearest_reachable < 0 && pp.nearest_reachable_ground >= 0) {
    u.reason = Unobservable::kNoStandingRoom;
    u.nearest_position = sensor_of(sc, pp.nearest_reachable_ground);
    u.message = "the vehicle can reach ground within the sensor's range (the nearest at " +
                sc.xyzo(*u.nearest_position) + ", " + fixed_text(pp.d_reachable_ground) +
                " m from it) but cannot stand on any of it: the vehicle's footprint fits "
                "there in no heading";
    return u;
  }
  const std::string range =
      fixed_text(sc.opt.max_range) + " m" +
      (sc.opt.min_elevation || sc.opt.max_elevation ? " and field of view" : "") +
      limits_text(sc.opt);
  if (pp.nearest_reachable < 0 && pp.nearest_standable >= 0) {
    // Positions in range exist, but the vehicle cannot get to them: a matter of reach.
    u.reason = Unobservable::kNotReachable;
    u.nearest_position = sensor_of(sc, pp.nearest_standable);
    u.message = "standable positions lie within the sensor's range (" + range + "; the nearest " +
                sc.xyzo(*u.nearest_position) + ", " + fixed_text(pp.d_standable) +
                " m from it), but the vehicle cannot reach them from the start (and they do "
                "not see it)" +
                nearest_reachable_text(sc, q);
    return u;
  }
  if (pp.nearest_reachable < 0) {
    u.reason = Unobservable::kOutOfRange;
    u.message = "no position the vehicle can stand on lies within the sensor's range (" + range +
                ")" + nearest_reachable_text(sc, q);
    return u;
  }
  explain_occluded(sc, pp, pp.nearest_reachable, q, u);
  return u;
}

/// The direct viewpoint's cell among those that see POI q: within direct_radius, the largest
/// clearance (then the nearer, then the lower index); else the nearest.
std::uint32_t direct_cell(const ViewContext& sc, const std::vector<std::uint32_t>& seen_by,
                          const Vec3d& q) {
  std::uint32_t best = seen_by.front();
  double best_d = INFINITY;
  float best_c = -1.0f;
  bool best_close = false;
  for (std::uint32_t c : seen_by) {
    const int ci = sc.cell_i(c), cj = sc.cell_j(c);
    const double d = (sc.eye(ci, cj) - q).norm();
    const float cl = sc.grid.clearance(ci, cj);
    const bool close = d <= sc.opt.direct_radius;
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
  return best;
}

/// Indirect viewpoints: clusters (8-neighbour) of cells seeing two or more POIs, each one's hot
/// spot (most POIs seen; ties to the larger clearance, then to the lower cell index).
void add_indirect_viewpoints(const ViewContext& sc, const std::vector<CellPoi>& pairs,
                             ViewpointSet& out) {
  const GridGeometry& geo = sc.geo;
  const density::NavigabilityGrid& grid = sc.grid;
  Grid2D<int> cluster(geo, -1);
  std::vector<std::pair<int, int>> stack;
  for (const auto& pr : pairs) {
    const std::uint32_t cell = pr.first;
    const int ci = sc.cell_i(cell), cj = sc.cell_j(cell);
    if (out.seen_count[cell] < 2 || cluster(ci, cj) >= 0) continue;
    const int id = out.num_clusters++;
    cluster(ci, cj) = id;
    stack.assign(1, {ci, cj});
    std::uint32_t hot = cell;
    const auto block = sc.block(ci, cj);
    while (!stack.empty()) {
      auto [x, y] = stack.back();
      stack.pop_back();
      const auto k = static_cast<std::uint32_t>(geo.index(x, y));
      const auto n = out.seen_count[k], nh = out.seen_count[hot];
      const int hi = sc.cell_i(hot), hj = sc.cell_j(hot);
      if (n > nh || (n == nh && (grid.clearance(x, y) > grid.clearance(hi, hj) ||
                                 (grid.clearance(x, y) == grid.clearance(hi, hj) && k < hot))))
        hot = k;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const int nx = x + di, ny = y + dj;
          if (!geo.contains(nx, ny) || cluster(nx, ny) >= 0 || out.seen_count(nx, ny) < 2 ||
              sc.block(nx, ny) != block)
            continue;
          cluster(nx, ny) = id;
          stack.emplace_back(nx, ny);
        }
    }
    Viewpoint v = make_viewpoint(sc, pairs, hot, ViewpointKind::kIndirect);
    v.cluster = id;
    out.viewpoints.push_back(std::move(v));
  }
}

}  // namespace

Result<ViewpointSet> compute_viewpoints(const density::NavigabilityGrid& grid,
                                        const density::OccupancyMap& map,
                                        const OcclusionQuery& occlusion,
                                        std::span<const Vec3d> pois, const Vec2d& start,
                                        const ViewpointOptions& opt) {
  if (auto s = opt.validate(); !s.ok()) return s;
  Result<int> start_comp = -1;
  if (opt.reachable_from_start) start_comp = start_component(grid, start);
  if (!start_comp.ok()) return start_comp.status();
  const ViewContext sc{grid,
                       map,
                       occlusion,
                       opt,
                       grid.geometry(),
                       *start_comp,
                       map.resolution(),
                       opt.tolerance(map.resolution())};
  const std::size_t np = pois.size();

  std::vector<PerPoi> per(np);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Scratch> scratch(parallel_workers(np, opt.threads));
  // Under a time limit, in chunks: a step that cannot end in time fails early (paced_loop.hpp).
  // What follows the rays (pairs, viewpoints, the matrix, the shut-in check) took about as long
  // as the rays on the district with 20,000 POIs (4.3 s after 4.6 s): counted as much again.
  if (auto s = paced_parallel_for(
          np, opt.threads, opt.stop, "the visibility stage", "POI",
          [&](std::size_t p, std::size_t worker) {
            sight_poi(sc, pois[p], p < opt.normals.size() ? opt.normals[p] : std::nullopt, per[p],
                      scratch[worker]);
          },
          1.0);
      !s.ok())
    return s;
  ViewpointSet out;
  out.ray_seconds = seconds_since(t0);
  for (const auto& pp : per) out.rays_cast += pp.rays;

  const std::vector<CellPoi> pairs = cell_poi_pairs(per, sc.geo.size());
  out.seen_count = Grid2D<std::uint16_t>(sc.geo, 0);
  for (const auto& pr : pairs) ++out.seen_count[pr.first];

  // Direct viewpoints and the reasons of the POIs nobody sees.
  for (std::size_t p = 0; p < np; ++p) {
    const PoiId id(p);
    if (per[p].seen_by.empty()) {
      out.unobserved.push_back(explain(sc, per[p], pois[p], id));
      continue;
    }
    Viewpoint v =
        make_viewpoint(sc, pairs, direct_cell(sc, per[p].seen_by, pois[p]), ViewpointKind::kDirect);
    v.for_poi = id;
    out.viewpoints.push_back(std::move(v));
  }
  add_indirect_viewpoints(sc, pairs, out);

  std::vector<std::vector<PoiId>> rows;
  for (const Viewpoint& v : out.viewpoints) rows.push_back(v.sees);
  out.matrix = VisibilityMatrix(np, std::move(rows));
  return out;
}

}  // namespace scantour::visibility
