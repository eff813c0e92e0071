#include "scantour/density/navigability.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <string>

namespace scantour::density {
namespace {

std::string fmt(double v) {
  std::ostringstream o;
  o << std::setprecision(6) << v;
  return o.str();
}

constexpr float kInf = std::numeric_limits<float>::infinity();

/// 1-D squared distance transform of f (Felzenszwalb and Huttenlocher 2012).
void edt_1d(const float* f, int n, float* d, std::vector<int>& v, std::vector<float>& z) {
  int k = 0;
  v[0] = 0;
  z[0] = -kInf;
  z[1] = kInf;
  for (int q = 1; q < n; ++q) {
    if (f[q] == kInf) continue;
    if (f[v[k]] == kInf) {
      v[k] = q;
      continue;
    }
    float s;
    while (true) {
      const int p = v[k];
      const float fq = static_cast<float>(q), fp = static_cast<float>(p);
      s = ((f[q] + fq * fq) - (f[p] + fp * fp)) / (2.0f * (fq - fp));
      if (s <= z[k] && k > 0) {
        --k;
        continue;
      }
      break;
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  if (f[v[0]] == kInf) {
    for (int q = 0; q < n; ++q) d[q] = kInf;
    return;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < static_cast<float>(q)) ++k;
    const float dq = static_cast<float>(q - v[k]);
    d[q] = dq * dq + f[v[k]];
  }
}

}  // namespace

std::vector<float> distance_transform(const std::vector<char>& site, int w, int h) {
  std::vector<float> g(site.size());
  for (std::size_t i = 0; i < site.size(); ++i) g[i] = site[i] ? 0.0f : kInf;
  const int n = std::max(w, h);
  std::vector<float> f(static_cast<std::size_t>(n)), d(static_cast<std::size_t>(n)),
      zz(static_cast<std::size_t>(n) + 1);
  std::vector<int> v(static_cast<std::size_t>(n));
  for (int i = 0; i < w; ++i) {  // columns
    for (int j = 0; j < h; ++j) f[j] = g[static_cast<std::size_t>(j) * w + i];
    edt_1d(f.data(), h, d.data(), v, zz);
    for (int j = 0; j < h; ++j) g[static_cast<std::size_t>(j) * w + i] = d[j];
  }
  for (int j = 0; j < h; ++j) {  // rows
    float* row = g.data() + static_cast<std::size_t>(j) * w;
    std::copy(row, row + w, f.begin());
    edt_1d(f.data(), w, d.data(), v, zz);
    for (int i = 0; i < w; ++i) row[i] = std::sqrt(d[i]);
  }
  return g;
}

NavigabilityOptions NavigabilityOptions::from_scenario(const Scenario& s, const Vec3d& origin) {
  NavigabilityOptions o;
  o.vehicle_height = s.vehicle.height;
  o.max_slope = s.map.max_ground_slope;
  o.max_step = s.map.max_step;
  o.fill_radius = s.map.fill_radius;
  o.pass_radius = 0.5 * s.vehicle.width;
  o.stand_radius = 0.5 * std::hypot(s.vehicle.length, s.vehicle.width);
  o.vehicle_length = s.vehicle.length;
  o.vehicle_width = s.vehicle.width;
  o.self_radius = s.map.self_radius.value_or(o.stand_radius + 0.5);
  o.beam_spacing = s.map.beam_spacing;
  o.max_gap = s.map.max_gap;
  // The sensor for a sweep; kAuto is decided by the caller, who knows the input's kind.
  if (s.map.ground == MapParams::Ground::kSweep)
    o.sensor = s.map.sensor_origin.value_or(Vec3d::Zero()) - origin;
  for (Zone z : s.zones) {
    for (Vec2d& c : z.polygon) c -= origin.head<2>();
    o.zones.push_back(std::move(z));
  }
  return o;
}

Status NavigabilityOptions::validate() const {
  if (!(vehicle_height > 0.0) || !std::isfinite(vehicle_height))
    return Status::Invalid("navigability: vehicle height must be > 0");
  if (!(max_slope > 0.0 && max_slope < 1.5))
    return Status::Invalid("navigability: max slope must be in (0, 1.5) rad");
  if (!(max_step >= 0.0 && max_step < 2.0))
    return Status::Invalid("navigability: max step must be in [0, 2) m");
  if (!(pass_radius > 0.0) || !(stand_radius >= pass_radius) || !std::isfinite(stand_radius))
    return Status::Invalid("navigability: need 0 < pass radius <= stand radius");
  if (!(fill_radius >= 0.0 && fill_radius <= 10.0))
    return Status::Invalid("navigability: fill radius must be in [0, 10] m");
  if (!(vehicle_length >= 0.0 && vehicle_width >= 0.0) || !std::isfinite(vehicle_length) ||
      !std::isfinite(vehicle_width) || ((vehicle_length > 0.0) != (vehicle_width > 0.0)))
    return Status::Invalid("navigability: the footprint needs both length and width, or neither");
  if (sensor && !sensor->allFinite())
    return Status::Invalid("navigability: the sensor position must be finite");
  if (!(beam_spacing > 0.0 && beam_spacing <= 0.2))
    return Status::Invalid("navigability: beam spacing must be in (0, 0.2] rad");
  if (!(max_gap >= 0.0 && max_gap <= 50.0))
    return Status::Invalid("navigability: max gap must be in [0, 50] m");
  if (!(self_radius >= 0.0 && self_radius <= 20.0))
    return Status::Invalid("navigability: self radius must be in [0, 20] m");
  if (!(blind_radius >= 0.0 && blind_radius <= 100.0))
    return Status::Invalid("navigability: blind radius must be in [0, 100] m");
  return Status::Ok();
}

std::size_t NavigabilityGrid::count(Traversability t) const {
  return static_cast<std::size_t>(std::count(state_.data().begin(), state_.data().end(), t));
}

namespace {

/// The ground of every column of occupied voxels (cell (i, j) is voxel column (i, j) + v0): the
/// top of the lowest thin run of voxels with `body` empty voxels above it; kObstacle where a
/// column has none. `ground_voxel`: the voxel z index of each cell's ground. `self_columns`: the
/// columns near the sensor with nothing at or above its height, which may be the vehicle that
/// carries it (cleared if the scan proves to be a sweep).
void ground_from_columns(const OccupancyMap& map, const VoxelIndex& v0,
                         const NavigabilityOptions& opt, Grid2D<Traversability>& state,
                         Grid2D<float>& ground, std::vector<int>& ground_voxel,
                         std::vector<std::size_t>& self_columns) {
  const auto& occ = map.occupied();
  const GridGeometry& geo = state.geometry();
  const double r = map.resolution();
  const int body = static_cast<int>(std::ceil(opt.vehicle_height / r));
  // Ground is a thin horizontal layer; a thick run of voxels is a wall or a solid seen from
  // the side, and its top is not where the vehicle drives.
  const int max_run = std::max(2, static_cast<int>(std::ceil(opt.max_ground_thickness / r)));
  const double self_reach = opt.sensor ? opt.self_radius : 0.0;
  // Columns are contiguous in the sorted keys; inside a column z rises.
  for (std::size_t a = 0; a < occ.size();) {
    const VoxelIndex first = unpack(occ[a]);
    std::size_t e = a;
    while (e < occ.size() && (occ[e] >> 21) == (occ[a] >> 21)) ++e;
    const int i = first.x - v0.x, j = first.y - v0.y;
    if (self_reach > 0.0 && geo.contains(i, j) &&
        (geo.center(i, j) - opt.sensor->head<2>()).norm() < self_reach &&
        map.center_of(unpack(occ[e - 1])).z() < opt.sensor->z())
      self_columns.push_back(geo.index(i, j));
    if (geo.contains(i, j)) {
      // Runs of contiguous voxels; the ground is the top of the lowest run with `body` empty
      // voxels above it.
      for (std::size_t q = a; q < e;) {
        std::size_t t = q;
        while (t + 1 < e && unpack(occ[t + 1]).z == unpack(occ[t]).z + 1) ++t;
        const int ztop = unpack(occ[t]).z;
        const bool clear = t + 1 >= e || unpack(occ[t + 1]).z - ztop > body;
        const bool thin = ztop - unpack(occ[q]).z + 1 <= max_run;
        if (clear && thin) {
          ground(i, j) = static_cast<float>((ztop + 1) * r);
          state(i, j) = Traversability::kFree;
          ground_voxel[geo.index(i, j)] = ztop;
          break;
        }
        q = t + 1;
      }
      if (state(i, j) == Traversability::kUnknown) state(i, j) = Traversability::kObstacle;
    }
    a = e;
  }
}

/// With points, the ground lies at the highest point in the ground voxel (between voxel
/// faces): one pass over the points with a flat grid, O(points + cells).
void ground_from_points(const OccupancyMap& map, std::span<const Vec3f> points,
                        const VoxelIndex& v0, const std::vector<int>& ground_voxel,
                        Grid2D<float>& ground) {
  const GridGeometry& geo = ground.geometry();
  std::vector<float> top(geo.size(), -kInf);
  for (const Vec3f& p : points) {
    const VoxelIndex v = map.voxel_of(p.cast<double>());
    const int i = v.x - v0.x, j = v.y - v0.y;
    if (!geo.contains(i, j)) continue;
    const std::size_t k = geo.index(i, j);
    if (ground_voxel[k] == v.z) top[k] = std::max(top[k], p.z());
  }
  for (std::size_t k = 0; k < geo.size(); ++k)
    if (top[k] > -kInf) ground[k] = top[k];
}

/// Fills the empty columns that ground surrounds within fill_radius (ground in all four
/// quadrants, heights within a step plus `quantum`) with the mean height there. Returns how many.
std::size_t fill_surrounded(Grid2D<Traversability>& state, Grid2D<float>& ground,
                            const NavigabilityOptions& opt, double quantum) {
  const GridGeometry& geo = state.geometry();
  const int k = std::max(1, static_cast<int>(std::lround(opt.fill_radius / geo.resolution)));
  std::vector<std::pair<std::size_t, float>> fills;
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i) {
      if (state(i, j) != Traversability::kUnknown) continue;
      int quadrants = 0, n = 0;
      float sum = 0.0f, lo = kInf, hi = -kInf;
      for (int dj = -k; dj <= k; ++dj)
        for (int di = -k; di <= k; ++di) {
          if (di * di + dj * dj > k * k || !geo.contains(i + di, j + dj)) continue;
          if (state(i + di, j + dj) != Traversability::kFree) continue;
          const float z = ground(i + di, j + dj);
          ++n;
          sum += z;
          lo = std::min(lo, z);
          hi = std::max(hi, z);
          quadrants |= (di >= 0 && dj > 0)   ? 1
                       : (di > 0 && dj <= 0) ? 2
                       : (di <= 0 && dj < 0) ? 4
                                             : 8;
        }
      if (quadrants == 15 && hi - lo <= opt.max_step + quantum)
        fills.emplace_back(geo.index(i, j), sum / static_cast<float>(n));
    }
  for (auto [idx, z] : fills) {
    state[idx] = Traversability::kFree;
    ground[idx] = z;
  }
  return fills.size();
}

/// Ground must be a surface, not a line: a cell keeps its ground only if at least
/// `min_neighbours` of its 8 neighbours have ground at most `tol` away in height. This drops
/// the tops of thin walls and stray voxels beside them.
void drop_lines(Grid2D<Traversability>& state, Grid2D<float>& ground, int min_neighbours,
                double tol) {
  const GridGeometry& geo = state.geometry();
  std::vector<std::size_t> drop;
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i) {
      if (state(i, j) != Traversability::kFree) continue;
      int n = 0;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di)
          if ((di || dj) && geo.contains(i + di, j + dj) &&
              state(i + di, j + dj) == Traversability::kFree &&
              std::abs(ground(i + di, j + dj) - ground(i, j)) <= tol)
            ++n;
      if (n < min_neighbours) drop.push_back(geo.index(i, j));
    }
  for (std::size_t k : drop) {
    state[k] = Traversability::kObstacle;  // a line, not a surface: not drivable
    ground[k] = std::numeric_limits<float>::quiet_NaN();
  }
}

/// Marks as obstacles the free cells with a neighbour more than `step_tol` higher or lower, or
/// with a slope over `max_grad` measured `base` cells to each side.
void mark_steps_and_slopes(Grid2D<Traversability>& state, const Grid2D<float>& ground, int base,
                           double step_tol, double max_grad) {
  const GridGeometry& geo = state.geometry();
  const double r = geo.resolution;
  std::vector<char> obstacle(geo.size(), 0);
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i) {
      if (state(i, j) != Traversability::kFree) continue;
      const float z = ground(i, j);
      bool bad = false;
      for (int dj = -1; dj <= 1 && !bad; ++dj)
        for (int di = -1; di <= 1 && !bad; ++di)
          if ((di || dj) && geo.contains(i + di, j + dj) &&
              state(i + di, j + dj) == Traversability::kFree)
            bad = std::abs(ground(i + di, j + dj) - z) > step_tol;
      auto grad = [&](int di, int dj) -> double {
        const int ia = i - di * base, ja = j - dj * base, ib = i + di * base, jb = j + dj * base;
        if (!geo.contains(ia, ja) || !geo.contains(ib, jb)) return 0.0;
        if (state(ia, ja) != Traversability::kFree || state(ib, jb) != Traversability::kFree)
          return 0.0;
        return (ground(ib, jb) - ground(ia, ja)) / (2.0 * base * r);
      };
      if (!bad && std::hypot(grad(1, 0), grad(0, 1)) > max_grad) bad = true;
      obstacle[geo.index(i, j)] = bad;
    }
  for (std::size_t k = 0; k < geo.size(); ++k)
    if (obstacle[k]) state[k] = Traversability::kObstacle;
}

/// Zones: their utility multiplies the cells' inside them; a zone of utility 0 or less keeps
/// the vehicle out.
void apply_zones(const std::vector<Zone>& zones, Grid2D<Traversability>& state,
                 Grid2D<float>& utility) {
  const GridGeometry& geo = state.geometry();
  for (const Zone& z : zones) {
    Box3d zb;
    for (const Vec2d& c : z.polygon) zb.extend(Vec3d(c.x(), c.y(), 0));
    for (int j = 0; j < geo.height; ++j)
      for (int i = 0; i < geo.width; ++i) {
        const Vec2d c = geo.center(i, j);
        if (c.x() < zb.min.x() || c.x() > zb.max.x() || c.y() < zb.min.y() || c.y() > zb.max.y())
          continue;
        if (!inside_polygon(z.polygon, c)) continue;
        utility(i, j) *= static_cast<float>(z.utility);
        if (z.utility <= 0.0 && state(i, j) == Traversability::kFree)
          state(i, j) = Traversability::kObstacle;
      }
  }
}

/// Clearance: distance to the nearest non-free cell or the grid's edge (from centre to centre
/// less half a cell: to the blocked cell's face); 0 on non-free cells.
Grid2D<float> clearance_of(const Grid2D<Traversability>& state) {
  const GridGeometry& geo = state.geometry();
  const double r = geo.resolution;
  std::vector<char> site(geo.size());
  for (std::size_t k = 0; k < geo.size(); ++k) site[k] = state[k] != Traversability::kFree;
  std::vector<float> dist = distance_transform(site, geo.width, geo.height);
  Grid2D<float> clearance(geo, 0.0f);
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i) {
      const float edge =
          static_cast<float>(std::min({i + 1, j + 1, geo.width - i, geo.height - j}));
      const float d = std::min(dist[geo.index(i, j)], edge);
      clearance(i, j) = site[geo.index(i, j)] ? 0.0f : static_cast<float>((d - 0.5f) * r);
    }
  return clearance;
}

/// Standing: the footprint fits in some heading (see the header).
Grid2D<std::uint8_t> standable_cells(const Grid2D<Traversability>& state,
                                     const Grid2D<float>& clearance,
                                     const NavigabilityOptions& opt) {
  const GridGeometry& geo = state.geometry();
  Grid2D<std::uint8_t> standable(geo, 0);
  const bool footprint = opt.vehicle_length > 0.0;
  const int discs =
      footprint
          ? std::max(1, static_cast<int>(std::ceil(4.0 * opt.vehicle_length / opt.vehicle_width)))
          : 0;
  const double spacing = footprint ? opt.vehicle_length / discs : 0.0;
  const double disc_radius = std::hypot(0.5 * opt.vehicle_width, 0.5 * spacing);
  // Clearance at a point: the cell's, less the point's offset from the cell's centre.
  auto clearance_at = [&](const Vec2d& q) {
    const auto c = geo.cell_of(q.x(), q.y());
    if (!c || state(c->first, c->second) != Traversability::kFree) return -1.0;
    return clearance(c->first, c->second) - (q - geo.center(c->first, c->second)).norm();
  };
  constexpr int kHeadings = 12;  // every 15 degrees; the footprint is symmetric
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i) {
      if (state(i, j) != Traversability::kFree) continue;
      const double c = clearance(i, j);
      bool stand = c >= opt.stand_radius;
      if (!stand && footprint && c >= opt.pass_radius - 1e-9) {
        const Vec2d centre = geo.center(i, j);
        for (int h = 0; h < kHeadings && !stand; ++h) {
          const double yaw = h * M_PI / kHeadings;
          const Vec2d u(std::cos(yaw), std::sin(yaw));
          stand = true;
          for (int k = 0; k < discs && stand; ++k)
            stand = clearance_at(centre + (-0.5 * opt.vehicle_length + (k + 0.5) * spacing) * u) >=
                    disc_radius;
        }
      }
      standable(i, j) = stand;
    }
  return standable;
}

/// Connected components (8-neighbour) of the passable cells (free, clearance pass_radius);
/// -1 elsewhere.
Grid2D<int> components(const Grid2D<Traversability>& state, const Grid2D<float>& clearance,
                       double pass_radius) {
  const GridGeometry& geo = state.geometry();
  Grid2D<int> component(geo, -1);
  int next = 0;
  std::vector<std::pair<int, int>> stack;
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i) {
      if (component(i, j) >= 0 || state(i, j) != Traversability::kFree ||
          clearance(i, j) < pass_radius)
        continue;
      component(i, j) = next;
      stack.assign(1, {i, j});
      while (!stack.empty()) {
        auto [ci, cj] = stack.back();
        stack.pop_back();
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            const int ni = ci + di, nj = cj + dj;
            if (!geo.contains(ni, nj) || component(ni, nj) >= 0) continue;
            if (state(ni, nj) != Traversability::kFree || clearance(ni, nj) < pass_radius) continue;
            component(ni, nj) = next;
            stack.emplace_back(ni, nj);
          }
      }
      ++next;
    }
  return component;
}

}  // namespace

Result<NavigabilityGrid> NavigabilityGrid::build(const OccupancyMap& map,
                                                 std::span<const Vec3f> points,
                                                 const NavigabilityOptions& opt) {
  if (auto s = opt.validate(); !s.ok()) return s;
  if (map.occupied().empty()) return Status::Invalid("navigability: the occupancy map is empty");
  const double r = map.resolution();
  const Box3d b = map.occupied_bounds();
  GridGeometry geo;
  geo.resolution = r;
  geo.x0 = b.min.x();
  geo.y0 = b.min.y();
  geo.width = static_cast<int>(std::lround(b.size().x() / r));
  geo.height = static_cast<int>(std::lround(b.size().y() / r));
  if (static_cast<double>(geo.width) * geo.height > 4e8)
    return Status::Invalid("navigability: the grid would have " +
                           std::to_string(static_cast<long long>(geo.width) * geo.height) +
                           " cells; crop the scan or use a coarser resolution");
  // A sweep's sensor saw its scan around it: one far outside would size the ring-gap tables
  // (1 m range bins) by its distance, not by the scan (1e7 m took 2.4 GB).
  if (opt.sensor && !opt.require_blind_circle) {
    const double dx = std::max({b.min.x() - opt.sensor->x(), opt.sensor->x() - b.max.x(), 0.0});
    const double dy = std::max({b.min.y() - opt.sensor->y(), opt.sensor->y() - b.max.y(), 0.0});
    if (!(std::hypot(dx, dy) <= kMaxSensorOffset))
      return Status::Invalid(
          "map.sensor_origin: the sweep's sensor lies " + fmt(std::hypot(dx, dy)) +
          " m from the scan's extent (" + fmt(b.size().x()) + " x " + fmt(b.size().y()) +
          " m); with map.ground sweep it must lie within " + fmt(kMaxSensorOffset) + " m of it");
  }
  const VoxelIndex v0 = map.voxel_of(Vec3d(b.min.x() + r / 2, b.min.y() + r / 2, 0));
  // Without points the ground is quantised to voxel faces: heights are a voxel less exact.
  const double quantum = points.empty() ? r : 0.0;

  NavigabilityGrid g;
  g.options_ = opt;
  g.state_ = Grid2D<Traversability>(geo, Traversability::kUnknown);
  g.ground_ = Grid2D<float>(geo, std::numeric_limits<float>::quiet_NaN());
  g.utility_ = Grid2D<float>(geo, 1.0f);
  constexpr int kNoGround = std::numeric_limits<int>::min();
  std::vector<int> ground_voxel(geo.size(), kNoGround);
  std::vector<std::size_t> self_columns;
  ground_from_columns(map, v0, opt, g.state_, g.ground_, ground_voxel, self_columns);
  if (!points.empty()) ground_from_points(map, points, v0, ground_voxel, g.ground_);
  if (opt.fill_radius > 0.0) g.filled_ = fill_surrounded(g.state_, g.ground_, opt, quantum);
  if (opt.sensor) sweep_fill(g, opt, quantum, self_columns);
  const double support_tol = opt.max_step + quantum + 1e-6;
  drop_lines(g.state_, g.ground_, opt.min_ground_neighbours, support_tol);

  // Steps and slopes. Without points, allow one voxel more per step and measure slopes over a
  // longer base (4 cells each side). In a sweep, the ring cells' heights carry the sensor's
  // range noise (a few cm), which over one cell is a slope: measure over at least 0.3 m each
  // side there.
  int base = points.empty() ? 4 : 1;
  if (g.swept_) base = std::max(base, static_cast<int>(std::ceil(0.3 / r - 1e-9)));
  mark_steps_and_slopes(g.state_, g.ground_, base, support_tol, std::tan(opt.max_slope));
  apply_zones(opt.zones, g.state_, g.utility_);
  g.clearance_ = clearance_of(g.state_);
  g.standable_ = standable_cells(g.state_, g.clearance_, opt);
  g.component_ = components(g.state_, g.clearance_, opt.pass_radius);
  return g;
}

Result<NavigabilityGrid> NavigabilityGrid::stitch(const GridGeometry& geo,
                                                  const std::vector<Part>& parts) {
  if (parts.empty()) return Status::Invalid("navigability: no part to stitch");
  const double r = geo.resolution;
  NavigabilityGrid g;
  g.options_ = parts.front().grid->options_;
  g.state_ = Grid2D<Traversability>(geo, Traversability::kUnknown);
  g.ground_ = Grid2D<float>(geo, std::numeric_limits<float>::quiet_NaN());
  g.clearance_ = Grid2D<float>(geo, 0.0f);
  g.utility_ = Grid2D<float>(geo, 1.0f);
  g.standable_ = Grid2D<std::uint8_t>(geo, 0);
  for (const Part& part : parts) {
    const NavigabilityGrid& p = *part.grid;
    const GridGeometry& pg = p.geometry();
    const double di = (pg.x0 - geo.x0) / r, dj = (pg.y0 - geo.y0) / r;
    if (pg.resolution != r || std::abs(di - std::round(di)) > 1e-6 ||
        std::abs(dj - std::round(dj)) > 1e-6)
      return Status::Invalid(
          "navigability: a part's resolution or cell lattice differs from "
          "the stitched grid's");
    const int oi = static_cast<int>(std::lround(di)), oj = static_cast<int>(std::lround(dj));
    for (int j = 0; j < pg.height; ++j)
      for (int i = 0; i < pg.width; ++i) {
        const Vec2d c = pg.center(i, j);
        if (c.x() < part.x0 || c.x() >= part.x1 || c.y() < part.y0 || c.y() >= part.y1) continue;
        const int gi = i + oi, gj = j + oj;
        if (!geo.contains(gi, gj) || g.state_(gi, gj) != Traversability::kUnknown) continue;
        g.state_(gi, gj) = p.state_(i, j);
        g.ground_(gi, gj) = p.ground_(i, j);
        g.clearance_(gi, gj) = p.clearance_(i, j);
        g.utility_(gi, gj) = p.utility_(i, j);
        g.standable_(gi, gj) = p.standable_(i, j);
      }
    g.filled_ += p.filled_;
    g.gap_filled_ += p.gap_filled_;
    g.blind_filled_ += p.blind_filled_;
    g.self_cleared_ += p.self_cleared_;
  }
  g.component_ = components(g.state_, g.clearance_, g.options_.pass_radius);
  return g;
}

}  // namespace scantour::density
