#include "scantour/density/navigability.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace scantour::density {
namespace {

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

/// Walks the grid from point p in direction u (unit) through the cells the ray crosses
/// (Amanatides and Woo), starting with the cell after p's. Returns the first cell whose state is
/// not unknown and the ray parameter at which the ray enters it, or -1 when none is met within
/// `limit` metres or the ray leaves the grid.
std::pair<std::ptrdiff_t, double> march(const Grid2D<Traversability>& state, const Vec2d& p,
                                        const Vec2d& u, double limit) {
  const GridGeometry& g = state.geometry();
  const double r = g.resolution;
  auto c = g.cell_of(p.x(), p.y());
  if (!c) return {-1, 0.0};
  int i = c->first, j = c->second;
  const int si = u.x() > 0 ? 1 : -1, sj = u.y() > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  const double dx = std::abs(u.x()) > 1e-12 ? r / std::abs(u.x()) : inf;
  const double dy = std::abs(u.y()) > 1e-12 ? r / std::abs(u.y()) : inf;
  const double bx = g.x0 + (i + (si > 0 ? 1 : 0)) * r, by = g.y0 + (j + (sj > 0 ? 1 : 0)) * r;
  double tx = dx == inf ? inf : (bx - p.x()) / u.x();
  double ty = dy == inf ? inf : (by - p.y()) / u.y();
  while (true) {
    double t;
    if (tx < ty) {
      t = tx;
      tx += dx;
      i += si;
    } else {
      t = ty;
      ty += dy;
      j += sj;
    }
    if (t > limit || !g.contains(i, j)) return {-1, 0.0};
    if (state(i, j) != Traversability::kUnknown)
      return {static_cast<std::ptrdiff_t>(g.index(i, j)), t};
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

void NavigabilityGrid::sweep_fill(NavigabilityGrid& g, const NavigabilityOptions& opt,
                                  double quantum, const std::vector<std::size_t>& self_columns) {
  const GridGeometry& geo = g.state_.geometry();
  const double r = geo.resolution;
  const Vec2d s = opt.sensor->head<2>();
  const double step_tol = opt.max_step + quantum + 1e-6;
  const double max_grad = std::tan(opt.max_slope);

  // The blind circle: the empty columns 4-connected to the sensor's within blind_radius, when
  // scanned columns enclose them, a fifth of them ground at least 0.3 m below the sensor; they
  // get the plane fitted to that
  // ground (least squares from the median height, outliers over a step off dropped, no
  // steeper than max_slope). Returns whether
  // there is one; fills it when `apply`.
  auto blind = [&](bool apply) -> bool {
    const auto sc = geo.cell_of(s.x(), s.y());
    if (!sc || g.state_(sc->first, sc->second) != Traversability::kUnknown) return false;
    std::vector<char> mark(geo.size(), 0);  // 1 flooded, 2 border
    std::vector<std::pair<int, int>> stack{*sc}, flooded;
    mark[geo.index(sc->first, sc->second)] = 1;
    std::size_t n_ground = 0, n_obstacle = 0, n_open = 0;
    std::vector<Vec3d> ring;
    while (!stack.empty()) {
      auto [ci, cj] = stack.back();
      stack.pop_back();
      flooded.emplace_back(ci, cj);
      constexpr int kDi[4] = {1, -1, 0, 0}, kDj[4] = {0, 0, 1, -1};
      for (int q = 0; q < 4; ++q) {
        const int ni = ci + kDi[q], nj = cj + kDj[q];
        if (!geo.contains(ni, nj)) {
          ++n_open;
          continue;
        }
        char& m = mark[geo.index(ni, nj)];
        if (m) continue;
        const auto st = g.state_(ni, nj);
        if (st == Traversability::kUnknown) {
          if ((geo.center(ni, nj) - s).norm() > opt.blind_radius) {
            ++n_open;
            continue;
          }
          m = 1;
          stack.emplace_back(ni, nj);
        } else {
          m = 2;
          // Ground the sensor looks down on (tops of objects at its height are not).
          if (st == Traversability::kFree && g.ground_(ni, nj) < opt.sensor->z() - 0.3) {
            ++n_ground;
            const Vec2d c = geo.center(ni, nj);
            ring.emplace_back(c.x(), c.y(), g.ground_(ni, nj));
          } else {
            ++n_obstacle;
          }
        }
      }
    }
    // Enclosed (at most half of the border open, the 8 m limit or the grid's edge) and at
    // least a fifth of the border ground (the rest obstacles: a wall, a parked car, targets).
    const std::size_t border = n_ground + n_obstacle + n_open;
    if (n_ground < 8 || 5 * n_ground < border || 2 * n_open > border) return false;
    // Robustly: start flat at the median height (tops of objects in the ring are outliers),
    // then fit to the ring within a step of the current plane, twice.
    std::vector<double> zs;
    for (const Vec3d& q : ring) zs.push_back(q.z());
    std::nth_element(zs.begin(), zs.begin() + static_cast<std::ptrdiff_t>(zs.size() / 2), zs.end());
    Eigen::Vector3d plane(zs[zs.size() / 2], 0.0, 0.0);
    const double tol = std::max(opt.max_step, r);
    for (int round = 0; round < 2; ++round) {
      Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
      Eigen::Vector3d b = Eigen::Vector3d::Zero();
      std::size_t used = 0;
      for (const Vec3d& q : ring) {
        const Eigen::Vector3d x(1.0, q.x() - s.x(), q.y() - s.y());
        if (std::abs(x.dot(plane) - q.z()) > tol) continue;
        A += x * x.transpose();
        b += x * q.z();
        ++used;
      }
      if (used < 8) return false;
      plane = A.ldlt().solve(b);
      if (!plane.allFinite()) return false;
    }
    if (std::hypot(plane[1], plane[2]) > max_grad) return false;
    if (!apply) return true;
    for (auto [ci, cj] : flooded) {
      const Vec2d c = geo.center(ci, cj) - s;
      g.state_(ci, cj) = Traversability::kFree;
      g.ground_(ci, cj) = static_cast<float>(plane[0] + plane[1] * c.x() + plane[2] * c.y());
    }
    g.blind_filled_ = flooded.size();
    g.filled_ += flooded.size();
    return true;
  };
  // map.ground auto: a sweep only if the sensor's column is empty and ringed by ground.
  if (opt.require_blind_circle && !blind(false)) return;
  g.swept_ = true;
  // The vehicle carrying the sensor: its returns (below the sensor, within self_radius) go.
  for (std::size_t k : self_columns) {
    g.state_[k] = Traversability::kUnknown;
    g.ground_[k] = std::numeric_limits<float>::quiet_NaN();
  }
  g.self_cleared_ = self_columns.size();

  // The sensor's height above the ground it saw within 20 m (the median height there).
  {
    std::vector<float> near, all;
    for (int j = 0; j < geo.height; ++j)
      for (int i = 0; i < geo.width; ++i) {
        if (g.state_(i, j) != Traversability::kFree) continue;
        all.push_back(g.ground_(i, j));
        if ((geo.center(i, j) - s).norm() <= 20.0) near.push_back(g.ground_(i, j));
      }
    std::vector<float>& v = near.size() >= 20 ? near : all;
    if (v.empty()) return;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    g.sensor_height_ = opt.sensor->z() - v[v.size() / 2];
  }
  const double h = std::clamp(g.sensor_height_, 0.3, 100.0);
  // The ring spacing of the model at range d (flat ground, beams beam_spacing apart).
  auto allowed = [&](double d) {
    return std::min(opt.max_gap, (d * d + h * h) * opt.beam_spacing / h);
  };

  // The farthest scanned column per azimuth sector: beyond it no ray meets ground again.
  // (Sectors of 0.35 degrees, widened by two on each side: a cell's centre and the ray through
  // it may fall in neighbouring sectors.)
  constexpr int kSectors = 1024;
  std::vector<double> reach(kSectors, 0.0);
  auto sector = [&](const Vec2d& v) {
    const int k = static_cast<int>((std::atan2(v.y(), v.x()) + M_PI) / (2.0 * M_PI) * kSectors);
    return std::clamp(k, 0, kSectors - 1);
  };
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i)
      if (g.state_(i, j) != Traversability::kUnknown) {
        const Vec2d v = geo.center(i, j) - s;
        double& m = reach[static_cast<std::size_t>(sector(v))];
        m = std::max(m, v.norm());
      }
  {
    std::vector<double> wide(reach);
    for (int k = 0; k < kSectors; ++k)
      for (int q = -2; q <= 2; ++q)
        wide[static_cast<std::size_t>(k)] =
            std::max(wide[static_cast<std::size_t>(k)],
                     reach[static_cast<std::size_t>((k + q + kSectors) % kSectors)]);
    reach.swap(wide);
  }

  // Ring gaps: along the ray from the sensor, ground on both sides, no occupied column between,
  // heights a step plus the slope limit apart. First every such gap up to max_gap, then only
  // those the sensor's rings explain: no wider than the model's ring spacing, or than twice the
  // median gap of the gap cells whose far side lies at that range (1 m bins, +-1): a ring may
  // miss a stretch, but a hole of several rings is not a ring gap.
  struct Candidate {
    std::size_t cell;
    float gap, far, z;
  };
  std::vector<Candidate> cands;
  const int gap_bins = static_cast<int>(std::ceil(opt.max_gap / r)) + 1;
  double max_reach = 0.0;
  for (double m : reach) max_reach = std::max(max_reach, m);
  const int range_bins = static_cast<int>(std::ceil(max_reach + opt.max_gap)) + 2;
  std::vector<std::uint32_t> hist(static_cast<std::size_t>(range_bins) * gap_bins, 0);
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i) {
      if (g.state_(i, j) != Traversability::kUnknown) continue;
      const Vec2d p = geo.center(i, j);
      const Vec2d v = p - s;
      const double d = v.norm();
      if (d < r || d > reach[static_cast<std::size_t>(sector(v))] + r) continue;
      const Vec2d u = v / d;
      const double lim = std::min(opt.max_gap, d - r);
      const auto [in, t_in] = march(g.state_, p, -u, lim);
      if (in < 0 || g.state_[static_cast<std::size_t>(in)] != Traversability::kFree) continue;
      const auto [out, t_out] = march(g.state_, p, u, opt.max_gap - t_in);
      if (out < 0 || g.state_[static_cast<std::size_t>(out)] != Traversability::kFree) continue;
      const double gap = t_in + t_out;
      const float z_in = g.ground_[static_cast<std::size_t>(in)];
      const float z_out = g.ground_[static_cast<std::size_t>(out)];
      if (std::abs(z_out - z_in) > step_tol + max_grad * gap) continue;
      const double w = (t_in + 0.5 * r) / (gap + r);
      const double far = d + t_out;
      cands.push_back({geo.index(i, j), static_cast<float>(gap), static_cast<float>(far),
                       static_cast<float>(z_in + w * (z_out - z_in))});
      const int rb = std::min(range_bins - 1, static_cast<int>(far));
      const int gb = std::min(gap_bins - 1, static_cast<int>(gap / r));
      ++hist[static_cast<std::size_t>(rb) * gap_bins + gb];
    }
  std::vector<double> seen_gap(static_cast<std::size_t>(range_bins), 0.0);
  for (int rb = 0; rb < range_bins; ++rb) {
    std::vector<std::uint64_t> sum(static_cast<std::size_t>(gap_bins), 0);
    std::uint64_t total = 0;
    for (int q = std::max(0, rb - 1); q <= std::min(range_bins - 1, rb + 1); ++q)
      for (int gb = 0; gb < gap_bins; ++gb) {
        sum[static_cast<std::size_t>(gb)] += hist[static_cast<std::size_t>(q) * gap_bins + gb];
        total += hist[static_cast<std::size_t>(q) * gap_bins + gb];
      }
    if (total < 20) continue;  // too few to say
    std::uint64_t acc = 0;
    for (int gb = 0; gb < gap_bins; ++gb) {
      acc += sum[static_cast<std::size_t>(gb)];
      if (2 * acc >= total) {
        seen_gap[static_cast<std::size_t>(rb)] = (gb + 1) * r;
        break;
      }
    }
  }
  std::vector<std::pair<std::size_t, float>> fills;
  for (const Candidate& c : cands) {
    const int rb = std::min(range_bins - 1, static_cast<int>(c.far));
    if (c.gap <= std::max(allowed(c.far), 2.0 * seen_gap[static_cast<std::size_t>(rb)]))
      fills.emplace_back(c.cell, c.z);
  }
  for (auto [k, z] : fills) {
    g.state_[k] = Traversability::kFree;
    g.ground_[k] = z;
  }
  g.gap_filled_ = fills.size();
  g.filled_ += fills.size();

  blind(true);
}

Result<NavigabilityGrid> NavigabilityGrid::build(const OccupancyMap& map,
                                                 std::span<const Vec3f> points,
                                                 const NavigabilityOptions& opt) {
  if (auto s = opt.validate(); !s.ok()) return s;
  const auto& occ = map.occupied();
  if (occ.empty()) return Status::Invalid("navigability: the occupancy map is empty");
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
  const VoxelIndex v0 = map.voxel_of(Vec3d(b.min.x() + r / 2, b.min.y() + r / 2, 0));

  NavigabilityGrid g;
  g.options_ = opt;
  g.state_ = Grid2D<Traversability>(geo, Traversability::kUnknown);
  g.ground_ = Grid2D<float>(geo, std::numeric_limits<float>::quiet_NaN());
  g.utility_ = Grid2D<float>(geo, 1.0f);

  const int body = static_cast<int>(std::ceil(opt.vehicle_height / r));
  // The voxel z index of each cell's ground (where the column has ground).
  constexpr int kNoGround = std::numeric_limits<int>::min();
  std::vector<int> ground_voxel(geo.size(), kNoGround);
  // Ground is a thin horizontal layer; a thick run of voxels is a wall or a solid seen from
  // the side, and its top is not where the vehicle drives.
  const int max_run = std::max(2, static_cast<int>(std::ceil(opt.max_ground_thickness / r)));
  const double self_reach = opt.sensor ? opt.self_radius : 0.0;
  std::vector<std::size_t> self_columns;
  // Columns are contiguous in the sorted keys; inside a column z rises.
  for (std::size_t a = 0; a < occ.size();) {
    const VoxelIndex first = unpack(occ[a]);
    std::size_t e = a;
    while (e < occ.size() && (occ[e] >> 21) == (occ[a] >> 21)) ++e;
    const int i = first.x - v0.x, j = first.y - v0.y;
    // A column near the sensor with nothing at or above the sensor's height may be the vehicle
    // that carries it (cleared if the scan proves to be a sweep).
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
          g.ground_(i, j) = static_cast<float>((ztop + 1) * r);
          g.state_(i, j) = Traversability::kFree;
          ground_voxel[geo.index(i, j)] = ztop;
          break;
        }
        q = t + 1;
      }
      if (g.state_(i, j) == Traversability::kUnknown) g.state_(i, j) = Traversability::kObstacle;
    }
    a = e;
  }

  // With points, the ground lies at the highest point in the ground voxel (between voxel
  // faces): one pass over the points with a flat grid, O(points + cells).
  if (!points.empty()) {
    std::vector<float> top(geo.size(), -kInf);
    for (const Vec3f& p : points) {
      const VoxelIndex v = map.voxel_of(p.cast<double>());
      const int i = v.x - v0.x, j = v.y - v0.y;
      if (!geo.contains(i, j)) continue;
      const std::size_t k = geo.index(i, j);
      if (ground_voxel[k] == v.z) top[k] = std::max(top[k], p.z());
    }
    for (std::size_t k = 0; k < geo.size(); ++k)
      if (top[k] > -kInf) g.ground_[k] = top[k];
  }

  // Fill empty columns that ground surrounds.
  if (opt.fill_radius > 0.0) {
    const int k = std::max(1, static_cast<int>(std::lround(opt.fill_radius / r)));
    std::vector<std::pair<std::size_t, float>> fills;
    for (int j = 0; j < geo.height; ++j)
      for (int i = 0; i < geo.width; ++i) {
        if (g.state_(i, j) != Traversability::kUnknown) continue;
        int quadrants = 0, n = 0;
        float sum = 0.0f, lo = kInf, hi = -kInf;
        for (int dj = -k; dj <= k; ++dj)
          for (int di = -k; di <= k; ++di) {
            if (di * di + dj * dj > k * k || !geo.contains(i + di, j + dj)) continue;
            if (g.state_(i + di, j + dj) != Traversability::kFree) continue;
            const float z = g.ground_(i + di, j + dj);
            ++n;
            sum += z;
            lo = std::min(lo, z);
            hi = std::max(hi, z);
            quadrants |= (di >= 0 && dj > 0)   ? 1
                         : (di > 0 && dj <= 0) ? 2
                         : (di <= 0 && dj < 0) ? 4
                                               : 8;
          }
        if (quadrants == 15 && hi - lo <= opt.max_step + (points.empty() ? r : 0.0))
          fills.emplace_back(geo.index(i, j), sum / static_cast<float>(n));
      }
    for (auto [idx, z] : fills) {
      g.state_[idx] = Traversability::kFree;
      g.ground_[idx] = z;
    }
    g.filled_ = fills.size();
  }

  if (opt.sensor) sweep_fill(g, opt, points.empty() ? r : 0.0, self_columns);

  // Ground must be a surface, not a line: a cell keeps its ground only if at least
  // `min_ground_neighbours` of its 8 neighbours have ground at a height a step away. This drops
  // the tops of thin walls and stray voxels beside them.
  const double support_tol = opt.max_step + (points.empty() ? r : 0.0) + 1e-6;
  {
    std::vector<std::size_t> drop;
    for (int j = 0; j < geo.height; ++j)
      for (int i = 0; i < geo.width; ++i) {
        if (g.state_(i, j) != Traversability::kFree) continue;
        int n = 0;
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di)
            if ((di || dj) && geo.contains(i + di, j + dj) &&
                g.state_(i + di, j + dj) == Traversability::kFree &&
                std::abs(g.ground_(i + di, j + dj) - g.ground_(i, j)) <= support_tol)
              ++n;
        if (n < opt.min_ground_neighbours) drop.push_back(geo.index(i, j));
      }
    for (std::size_t k : drop) {
      g.state_[k] = Traversability::kObstacle;  // a line, not a surface: not drivable
      g.ground_[k] = std::numeric_limits<float>::quiet_NaN();
    }
  }

  // Steps and slopes. Without points the ground is quantised to voxel faces: allow one voxel
  // more per step and measure slopes over a longer base (4 cells each side).
  const double step_tol = support_tol;
  // In a sweep, the ring cells' heights carry the sensor's range noise (a few cm), which over
  // one cell is a slope: measure over at least 0.3 m each side there.
  int base = points.empty() ? 4 : 1;
  if (g.swept_) base = std::max(base, static_cast<int>(std::ceil(0.3 / r - 1e-9)));
  const double max_grad = std::tan(opt.max_slope);
  std::vector<char> obstacle(geo.size(), 0);
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i) {
      if (g.state_(i, j) != Traversability::kFree) continue;
      const float z = g.ground_(i, j);
      bool bad = false;
      for (int dj = -1; dj <= 1 && !bad; ++dj)
        for (int di = -1; di <= 1 && !bad; ++di)
          if ((di || dj) && geo.contains(i + di, j + dj) &&
              g.state_(i + di, j + dj) == Traversability::kFree)
            bad = std::abs(g.ground_(i + di, j + dj) - z) > step_tol;
      auto grad = [&](int di, int dj) -> double {
        const int ia = i - di * base, ja = j - dj * base, ib = i + di * base, jb = j + dj * base;
        if (!geo.contains(ia, ja) || !geo.contains(ib, jb)) return 0.0;
        if (g.state_(ia, ja) != Traversability::kFree || g.state_(ib, jb) != Traversability::kFree)
          return 0.0;
        return (g.ground_(ib, jb) - g.ground_(ia, ja)) / (2.0 * base * r);
      };
      if (!bad && std::hypot(grad(1, 0), grad(0, 1)) > max_grad) bad = true;
      obstacle[geo.index(i, j)] = bad;
    }
  for (std::size_t k = 0; k < geo.size(); ++k)
    if (obstacle[k]) g.state_[k] = Traversability::kObstacle;

  // Zones: keep-out and utility.
  for (const Zone& z : opt.zones) {
    Box3d zb;
    for (const Vec2d& c : z.polygon) zb.extend(Vec3d(c.x(), c.y(), 0));
    for (int j = 0; j < geo.height; ++j)
      for (int i = 0; i < geo.width; ++i) {
        const Vec2d c = geo.center(i, j);
        if (c.x() < zb.min.x() || c.x() > zb.max.x() || c.y() < zb.min.y() || c.y() > zb.max.y())
          continue;
        if (!inside_polygon(z.polygon, c)) continue;
        g.utility_(i, j) *= static_cast<float>(z.utility);
        if (z.utility <= 0.0 && g.state_(i, j) == Traversability::kFree)
          g.state_(i, j) = Traversability::kObstacle;
      }
  }

  // Clearance: distance to the nearest non-free cell or the grid's edge.
  std::vector<char> site(geo.size());
  for (std::size_t k = 0; k < geo.size(); ++k) site[k] = g.state_[k] != Traversability::kFree;
  std::vector<float> dist = distance_transform(site, geo.width, geo.height);
  g.clearance_ = Grid2D<float>(geo, 0.0f);
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i) {
      const float edge =
          static_cast<float>(std::min({i + 1, j + 1, geo.width - i, geo.height - j}));
      const float d = std::min(dist[geo.index(i, j)], edge);
      // From centre to centre less half a cell: the distance to the blocked cell's face.
      g.clearance_(i, j) = site[geo.index(i, j)] ? 0.0f : static_cast<float>((d - 0.5f) * r);
    }

  // Standing: the footprint fits in some heading (see the header).
  g.standable_ = Grid2D<std::uint8_t>(geo, 0);
  {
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
      if (!c || g.state_(c->first, c->second) != Traversability::kFree) return -1.0;
      return g.clearance_(c->first, c->second) - (q - geo.center(c->first, c->second)).norm();
    };
    constexpr int kHeadings = 12;  // every 15 degrees; the footprint is symmetric
    for (int j = 0; j < geo.height; ++j)
      for (int i = 0; i < geo.width; ++i) {
        if (g.state_(i, j) != Traversability::kFree) continue;
        const double c = g.clearance_(i, j);
        bool stand = c >= opt.stand_radius;
        if (!stand && footprint && c >= opt.pass_radius - 1e-9) {
          const Vec2d centre = geo.center(i, j);
          for (int h = 0; h < kHeadings && !stand; ++h) {
            const double yaw = h * M_PI / kHeadings;
            const Vec2d u(std::cos(yaw), std::sin(yaw));
            stand = true;
            for (int k = 0; k < discs && stand; ++k)
              stand = clearance_at(centre + (-0.5 * opt.vehicle_length + (k + 0.5) * spacing) *
                                                u) >= disc_radius;
          }
        }
        g.standable_(i, j) = stand;
      }
  }

  // Connected components (8-neighbour) of the passable cells.
  g.component_ = Grid2D<int>(geo, -1);
  int next = 0;
  std::vector<std::pair<int, int>> stack;
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i) {
      if (g.component_(i, j) >= 0 || g.state_(i, j) != Traversability::kFree ||
          g.clearance_(i, j) < opt.pass_radius)
        continue;
      g.component_(i, j) = next;
      stack.assign(1, {i, j});
      while (!stack.empty()) {
        auto [ci, cj] = stack.back();
        stack.pop_back();
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            const int ni = ci + di, nj = cj + dj;
            if (!geo.contains(ni, nj) || g.component_(ni, nj) >= 0) continue;
            if (g.state_(ni, nj) != Traversability::kFree || g.clearance_(ni, nj) < opt.pass_radius)
              continue;
            g.component_(ni, nj) = next;
            stack.emplace_back(ni, nj);
          }
      }
      ++next;
    }
  return g;
}

}  // namespace scantour::density
