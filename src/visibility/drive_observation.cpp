#include "scantour/visibility/drive_observation.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "scantour/visibility/viewpoints.hpp"

namespace scantour::visibility {

DriveObservationOptions DriveObservationOptions::from_scenario(const Scenario& s) {
  DriveObservationOptions o;
  static_cast<SensorReach&>(o) = SensorReach::from_scenario(s);
  o.sample_spacing = s.sensor.sample_spacing;
  o.line_rate = s.sensor.line_rate;
  o.speed = s.vehicle.speed;
  return o;
}

Status DriveObservationOptions::validate() const {
  Scenario s;
  s.sensor.height = sensor_height;
  s.sensor.max_range = max_range;
  s.sensor.min_elevation = min_elevation;
  s.sensor.max_elevation = max_elevation;
  s.sensor.sample_spacing = sample_spacing;
  s.sensor.max_incidence = max_incidence;
  s.sensor.max_point_spacing = max_point_spacing;
  s.sensor.angular_resolution = angular_resolution;
  s.sensor.line_rate = line_rate;
  s.sensor.surface_tolerance = surface_tolerance;
  s.vehicle.speed = speed;
  if (auto st = s.sensor.validate(); !st.ok()) return st.with_context("drive observation");
  if (auto st = s.vehicle.validate(); !st.ok()) return st.with_context("drive observation");
  if (min_samples < 1 || min_samples > 1000)
    return Status::Invalid("drive observation: min_samples must be 1 to 1000");
  return Status::Ok();
}

std::optional<Vec3d> estimate_normal(const density::OccupancyMap& map, const Vec3d& point,
                                     double radius) {
  if (!point.allFinite() || !(radius > 0.0)) return std::nullopt;
  const double r = map.resolution();
  const int k = std::max(1, static_cast<int>(std::ceil(radius / r)));
  const density::VoxelIndex c = map.voxel_of(point);
  std::vector<Vec3d> pts;
  for (int dz = -k; dz <= k; ++dz)
    for (int dy = -k; dy <= k; ++dy)
      for (int dx = -k; dx <= k; ++dx) {
        if (dx * dx + dy * dy + dz * dz > k * k) continue;
        const density::VoxelIndex v{c.x + dx, c.y + dy, c.z + dz};
        if (map.is_occupied(v)) pts.push_back(map.center_of(v));
      }
  if (pts.size() < 6) return std::nullopt;
  Vec3d mean = Vec3d::Zero();
  for (const Vec3d& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Vec3d& p : pts) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  if (es.info() != Eigen::Success) return std::nullopt;
  const Vec3d ev = es.eigenvalues();  // ascending
  if (!(ev(0) < 0.2 * ev(1))) return std::nullopt;
  return Vec3d(es.eigenvectors().col(0).normalized());
}

DriveObserver::DriveObserver(const density::NavigabilityGrid& grid,
                             const density::OccupancyMap& map, const OcclusionQuery& occlusion,
                             std::span<const Vec3d> pois,
                             std::span<const std::optional<Vec3d>> normals,
                             const DriveObservationOptions& options)
    : grid_(&grid),
      map_(&map),
      occlusion_(&occlusion),
      pois_(pois.begin(), pois.end()),
      opt_(options) {
  poi_occupied_.resize(pois_.size());
  normals_.resize(pois_.size());
  for (std::size_t p = 0; p < pois_.size(); ++p) {
    poi_occupied_[p] = pois_[p].allFinite() && map.is_occupied(map.voxel_of(pois_[p]));
    normals_[p] = poi_normal(map, pois_[p], p < normals.size() ? normals[p] : std::nullopt);
  }
  cell_ = std::max(opt_.max_range, 1.0);
  Box3d b;
  for (const Vec3d& p : pois_)
    if (p.allFinite()) b.extend(p);
  if (b.empty()) {
    buckets_.assign(1, {});
    return;
  }
  x0_ = b.min.x();
  y0_ = b.min.y();
  nx_ = std::clamp(static_cast<int>(std::floor(b.size().x() / cell_)) + 1, 1, 4096);
  ny_ = std::clamp(static_cast<int>(std::floor(b.size().y() / cell_)) + 1, 1, 4096);
  buckets_.assign(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_), {});
  for (std::size_t p = 0; p < pois_.size(); ++p) {
    if (!pois_[p].allFinite()) continue;
    const int i = std::clamp(static_cast<int>((pois_[p].x() - x0_) / cell_), 0, nx_ - 1);
    const int j = std::clamp(static_cast<int>((pois_[p].y() - y0_) / cell_), 0, ny_ - 1);
    buckets_[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) +
             static_cast<std::size_t>(i)]
        .push_back(p);
  }
}

void DriveObserver::candidates(const Vec2d& at, std::vector<std::size_t>& out) const {
  out.clear();
  const double fi = std::floor((at.x() - x0_) / cell_), fj = std::floor((at.y() - y0_) / cell_);
  if (!std::isfinite(fi) || !std::isfinite(fj)) return;
  for (double j = fj - 1; j <= fj + 1; ++j)
    for (double i = fi - 1; i <= fi + 1; ++i) {
      if (i < 0 || j < 0 || i >= nx_ || j >= ny_) continue;
      const auto& b = buckets_[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) +
                               static_cast<std::size_t>(i)];
      out.insert(out.end(), b.begin(), b.end());
    }
  std::sort(out.begin(), out.end());
}

std::optional<Vec3d> DriveObserver::eye_at(const Vec2d& at) const {
  const auto c = grid_->geometry().cell_of(at.x(), at.y());
  if (!c) return std::nullopt;
  const float g = grid_->ground(c->first, c->second);
  if (!std::isfinite(g)) return std::nullopt;
  return Vec3d(at.x(), at.y(), static_cast<double>(g) + opt_.sensor_height);
}

bool DriveObserver::geometry_ok(const Vec3d& eye, std::size_t p, bool moving,
                                PoiObservation& o) const {
  const Vec3d d = pois_[p] - eye;
  const double range = d.norm();
  if (!(range <= opt_.max_range)) return false;
  const double elev = std::atan2(d.z(), d.head<2>().norm());
  if ((opt_.min_elevation && elev < *opt_.min_elevation) ||
      (opt_.max_elevation && elev > *opt_.max_elevation))
    return false;
  o.poi = PoiId(p);
  o.eye = eye;
  o.range = range;
  const ViewQuality q = opt_.quality(d, normals_[p], moving ? opt_.speed / opt_.line_rate : 0.0);
  o.incidence = q.incidence;
  o.spacing = q.spacing;
  return opt_.within_limits(q);
}

bool DriveObserver::observes(const Vec2d& at, double yaw, PoiId poi, bool moving,
                             PoiObservation* out) const {
  const std::size_t p = poi.index();
  if (p >= pois_.size()) return false;
  const auto eye = eye_at(at);
  if (!eye) return false;
  PoiObservation o;
  o.yaw = yaw;
  if (!geometry_ok(*eye, p, moving, o)) return false;
  Segment segs[2];
  const int ns = sight_lines(*eye, pois_[p], map_->resolution(), poi_occupied_[p] != 0,
                             opt_.tolerance(map_->resolution()), segs);
  std::uint8_t occ[2] = {1, 1};
  occlusion_->occluded(std::span<const Segment>(segs, static_cast<std::size_t>(ns)),
                       std::span<std::uint8_t>(occ, static_cast<std::size_t>(ns)));
  rays_ += static_cast<std::size_t>(ns);
  if (!(occ[0] == 0 || (ns > 1 && occ[1] == 0))) return false;
  if (out) *out = o;
  return true;
}

std::vector<PoiObservation> DriveObserver::along_path(std::span<const PathPose> path,
                                                      std::span<const char> only) const {
  std::vector<PoiObservation> result;
  if (path.empty() || pois_.empty()) return result;
  std::vector<char> seen(pois_.size(), 0);
  // The sample index at which each POI was last in view (a credit needs `min_samples` in a row).
  std::vector<std::size_t> last(pois_.size(), SIZE_MAX);
  std::vector<double> run_from(pois_.size(), 0.0);  // where the current run in view began (m)
  const double stretch = (opt_.min_samples - 1) * opt_.sample_spacing - 1e-9;
  // Sample poses: every sample_spacing m along the polyline, and the last pose.
  struct Sample {
    Vec2d at;
    double yaw, along;
  };
  std::vector<Sample> samples;
  double along = 0.0, next = 0.0;
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (i > 0) {
      const Vec2d a(path[i - 1].x, path[i - 1].y), b(path[i].x, path[i].y);
      const double len = (b - a).norm();
      while (next <= along + len && len > 0.0) {
        const double t = (next - along) / len;
        samples.push_back({a + t * (b - a), path[i].yaw, next});
        next += opt_.sample_spacing;
      }
      along += len;
    } else {
      samples.push_back({Vec2d(path[0].x, path[0].y), path[0].yaw, 0.0});
      next = opt_.sample_spacing;
    }
  }
  if (samples.back().along < along - 1e-9)
    samples.push_back({Vec2d(path.back().x, path.back().y), path.back().yaw, along});

  std::vector<std::size_t> cand;
  std::vector<Segment> segs;
  std::vector<std::pair<std::size_t, PoiObservation>> pending;  // (first segment, observation)
  std::vector<std::uint8_t> occ;
  for (std::size_t si = 0; si < samples.size(); ++si) {
    const Sample& s = samples[si];
    const auto eye = eye_at(s.at);
    if (!eye) continue;
    candidates(s.at, cand);
    segs.clear();
    pending.clear();
    for (std::size_t p : cand) {
      if (seen[p] || (!only.empty() && !only[p])) continue;
      PoiObservation o;
      o.yaw = s.yaw;
      o.along = s.along;
      if (!geometry_ok(*eye, p, true, o)) continue;
      Segment two[2];
      const int ns = sight_lines(*eye, pois_[p], map_->resolution(), poi_occupied_[p] != 0,
                                 opt_.tolerance(map_->resolution()), two);
      pending.emplace_back(segs.size(), o);
      for (int k = 0; k < 2; ++k) segs.push_back(two[k < ns ? k : 0]);
    }
    if (segs.empty()) continue;
    occ.assign(segs.size(), 1);
    occlusion_->occluded(segs, occ);
    rays_ += segs.size();
    for (const auto& [first, o] : pending) {
      if (occ[first] && occ[first + 1]) continue;
      const std::size_t p = o.poi.index();
      if (last[p] == SIZE_MAX || last[p] + 1 != si) run_from[p] = o.along;
      last[p] = si;
      if (o.along - run_from[p] < stretch) continue;
      seen[p] = 1;
      result.push_back(o);
    }
  }
  std::sort(result.begin(), result.end(), [](const PoiObservation& a, const PoiObservation& b) {
    return a.along != b.along ? a.along < b.along : a.poi.index() < b.poi.index();
  });
  return result;
}

std::vector<PoiId> DriveObserver::seen_passing(const Vec2d& at) const {
  std::vector<PoiId> out;
  const auto eye = eye_at(at);
  if (!eye) return out;
  const GridGeometry& geo = grid_->geometry();
  const double r = std::max(1, opt_.min_samples - 1) * opt_.sample_spacing;
  // The circle's points and whether the vehicle can pass there.
  std::vector<Vec2d> ring;
  char passable[8] = {};
  for (int k = 0; k < 8; ++k) {
    const double a = k * std::numbers::pi / 4.0;
    const Vec2d q = at + r * Vec2d(std::cos(a), std::sin(a));
    const auto c = geo.cell_of(q.x(), q.y());
    passable[k] = c && grid_->passable(c->first, c->second) &&
                  std::isfinite(grid_->ground(c->first, c->second));
    if (passable[k]) ring.push_back(q);
  }
  bool through = false;
  for (int k = 0; k < 4; ++k) through = through || (passable[k] && passable[k + 4]);
  if (!through) return out;
  std::vector<std::size_t> cand;
  candidates(at, cand);
  for (std::size_t p : cand) {
    const PoiId q(p);
    if (!observes(at, 0.0, q, true, nullptr)) continue;
    bool all = true;
    for (const Vec2d& v : ring) {
      if (!observes(v, 0.0, q, true, nullptr)) {
        all = false;
        break;
      }
    }
    if (all) out.push_back(q);
  }
  return out;
}

std::vector<Viewpoint> pass_by_viewpoints(const density::NavigabilityGrid& grid,
                                          const DriveObserver& observer, const Vec2d& start,
                                          double spacing) {
  std::vector<Viewpoint> out;
  const GridGeometry& geo = grid.geometry();
  const auto sc = geo.cell_of(start.x(), start.y());
  if (!sc || !grid.passable(sc->first, sc->second) || !(spacing > 0.0)) return out;
  const int comp = grid.component(sc->first, sc->second);
  const int b = std::max(1, static_cast<int>(std::lround(spacing / geo.resolution)));
  const int nbx = (geo.width + b - 1) / b, nby = (geo.height + b - 1) / b;
  // Per block: the index into `out` of its candidate, or -1.
  std::vector<int> of_block(static_cast<std::size_t>(nbx) * static_cast<std::size_t>(nby), -1);
  for (int bj = 0; bj < nby; ++bj)
    for (int bi = 0; bi < nbx; ++bi) {
      int best_i = -1, best_j = -1;
      float best = -1.0f;
      for (int j = bj * b; j < std::min(geo.height, (bj + 1) * b); ++j)
        for (int i = bi * b; i < std::min(geo.width, (bi + 1) * b); ++i) {
          if (!grid.standable(i, j) || grid.component(i, j) != comp) continue;
          if (grid.clearance(i, j) > best) best = grid.clearance(i, j), best_i = i, best_j = j;
        }
      if (best_i < 0) continue;
      const Vec2d c = geo.center(best_i, best_j);
      std::vector<PoiId> sees = observer.seen_passing(c);
      if (sees.empty()) continue;
      Viewpoint v;
      v.kind = ViewpointKind::kPassBy;
      v.cell_i = best_i;
      v.cell_j = best_j;
      v.sensor =
          Vec3d(c.x(), c.y(), grid.ground(best_i, best_j) + observer.options().sensor_height);
      v.clearance = best;
      v.sees = std::move(sees);
      of_block[static_cast<std::size_t>(bj) * static_cast<std::size_t>(nbx) +
               static_cast<std::size_t>(bi)] = static_cast<int>(out.size());
      out.push_back(std::move(v));
    }
  // A candidate another one next to it does better than (sees more, or the same from a wider
  // place) is left out.
  std::vector<char> keep(out.size(), 1);
  auto better = [&](const Viewpoint& a, const Viewpoint& o) {  // o makes a redundant
    if (!std::includes(o.sees.begin(), o.sees.end(), a.sees.begin(), a.sees.end())) return false;
    if (o.sees.size() > a.sees.size()) return true;
    return o.clearance > a.clearance ||
           (o.clearance == a.clearance &&
            geo.index(o.cell_i, o.cell_j) < geo.index(a.cell_i, a.cell_j));
  };
  for (int bj = 0; bj < nby; ++bj)
    for (int bi = 0; bi < nbx; ++bi) {
      const int a = of_block[static_cast<std::size_t>(bj) * static_cast<std::size_t>(nbx) +
                             static_cast<std::size_t>(bi)];
      if (a < 0) continue;
      for (int dj = -1; dj <= 1 && keep[static_cast<std::size_t>(a)]; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const int oi = bi + di, oj = bj + dj;
          if ((di == 0 && dj == 0) || oi < 0 || oj < 0 || oi >= nbx || oj >= nby) continue;
          const int o = of_block[static_cast<std::size_t>(oj) * static_cast<std::size_t>(nbx) +
                                 static_cast<std::size_t>(oi)];
          if (o >= 0 &&
              better(out[static_cast<std::size_t>(a)], out[static_cast<std::size_t>(o)])) {
            keep[static_cast<std::size_t>(a)] = 0;
            break;
          }
        }
    }
  std::vector<Viewpoint> kept;
  for (std::size_t k = 0; k < out.size(); ++k)
    if (keep[k]) kept.push_back(std::move(out[k]));
  return kept;
}

}  // namespace scantour::visibility
