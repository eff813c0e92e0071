#include "scantour/motion/smoother.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "scantour/core/geometry.hpp"

namespace scantour::motion {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// |heading change| / chord of the segment a -> b: its discrete curvature.
double segment_curvature(const PathPose& a, const PathPose& b) {
  const double chord = std::hypot(b.x - a.x, b.y - a.y);
  const double turn = std::abs(wrap_angle(b.yaw - a.yaw));
  if (chord < 1e-9) return turn < 1e-9 ? 0.0 : kInf;
  return turn / chord;
}

/// The heading at interior pose i from its neighbours' positions, in its gear.
double tangent_yaw(const std::vector<PathPose>& p, std::size_t i) {
  const double dx = p[i + 1].x - p[i - 1].x, dy = p[i + 1].y - p[i - 1].y;
  const double a = std::atan2(dy, dx);
  return wrap_angle(p[i].reverse ? a + M_PI : a);
}

double mid_yaw(double a, double b) {
  return wrap_angle(a + 0.5 * wrap_angle(b - a));
}

}  // namespace

double interpolated_clearance(const density::NavigabilityGrid& grid, double x, double y) {
  const GridGeometry& g = grid.geometry();
  const double fx = (x - g.x0) / g.resolution - 0.5, fy = (y - g.y0) / g.resolution - 0.5;
  if (!std::isfinite(fx) || !std::isfinite(fy)) return -1.0;
  const auto cell = g.cell_of(x, y);
  if (!cell || grid.state(cell->first, cell->second) != density::Traversability::kFree) return -1.0;
  const int i0 = static_cast<int>(std::floor(fx)), j0 = static_cast<int>(std::floor(fy));
  const double tx = fx - i0, ty = fy - j0;
  auto c = [&](int i, int j) -> double { return g.contains(i, j) ? grid.clearance(i, j) : 0.0; };
  return (1 - ty) * ((1 - tx) * c(i0, j0) + tx * c(i0 + 1, j0)) +
         ty * ((1 - tx) * c(i0, j0 + 1) + tx * c(i0 + 1, j0 + 1));
}

Status SmootherOptions::validate() const {
  if (rounds < 1 || rounds > 10000) return Status::Invalid("smoother: rounds must be 1 to 10000");
  if (!(smooth_step > 0.0 && smooth_step <= 1.0))
    return Status::Invalid("smoother: smooth step must be in (0, 1]");
  if (!(min_step > 0.0) || !std::isfinite(min_step))
    return Status::Invalid("smoother: min step must be > 0 m");
  if (!(pull_back >= 0.0 && pull_back < 0.5))
    return Status::Invalid("smoother: pull back must be in [0, 0.5)");
  if (!(max_shift >= 0.0) || !std::isfinite(max_shift))
    return Status::Invalid("smoother: max shift must be >= 0 m");
  if (!(comfort_clearance >= 0.0) || !std::isfinite(comfort_clearance))
    return Status::Invalid("smoother: comfort clearance must be >= 0 m");
  return Status::Ok();
}

SmoothingStats& SmoothingStats::operator+=(const SmoothingStats& o) {
  const bool first = poses == 0;
  poses += o.poses;
  moved += o.moved;
  length_before += o.length_before;
  length_after += o.length_after;
  heading_change_before += o.heading_change_before;
  heading_change_after += o.heading_change_after;
  max_curvature_before = std::max(max_curvature_before, o.max_curvature_before);
  max_curvature_after = std::max(max_curvature_after, o.max_curvature_after);
  min_clearance_before =
      first ? o.min_clearance_before : std::min(min_clearance_before, o.min_clearance_before);
  min_clearance_after =
      first ? o.min_clearance_after : std::min(min_clearance_after, o.min_clearance_after);
  return *this;
}

double heading_change(const std::vector<PathPose>& path) {
  double s = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i)
    s += std::abs(wrap_angle(path[i].yaw - path[i - 1].yaw));
  return s;
}

double path_length(const std::vector<PathPose>& path) {
  double s = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i)
    s += std::hypot(path[i].x - path[i - 1].x, path[i].y - path[i - 1].y);
  return s;
}

double max_curvature(const std::vector<PathPose>& path) {
  double k = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i)
    k = std::max(k, segment_curvature(path[i - 1], path[i]));
  return k;
}

namespace {

/// Puts back the planned poses of every reverse stretch the smoothing made longer than
/// `max_reverse` (m) when it was not so before. A stretch runs between cusps or ends, whose poses
/// and their neighbours the smoother does not move, so the stretch's segments come back as
/// planned, and nothing else changes.
void keep_reverse_limit(std::vector<PathPose>& path, const std::vector<PathPose>& orig,
                        double max_reverse) {
  const std::size_t n = path.size();
  for (std::size_t a = 1; a < n;) {
    if (!path[a].reverse) {
      ++a;
      continue;
    }
    std::size_t b = a;
    double now = 0.0, before = 0.0;
    for (; b < n && path[b].reverse; ++b) {
      now += std::hypot(path[b].x - path[b - 1].x, path[b].y - path[b - 1].y);
      before += std::hypot(orig[b].x - orig[b - 1].x, orig[b].y - orig[b - 1].y);
    }
    if (now > std::max(max_reverse, before))
      std::copy(orig.begin() + static_cast<std::ptrdiff_t>(a - 1),
                orig.begin() + static_cast<std::ptrdiff_t>(b),
                path.begin() + static_cast<std::ptrdiff_t>(a - 1));
    a = b;
  }
}

}  // namespace

SmoothingStats smooth_path(std::vector<PathPose>& path, const FootprintChecker& checker,
                           const SmootherOptions& opt) {
  SmoothingStats st;
  const std::size_t n = path.size();
  st.poses = n;
  st.length_before = path_length(path);
  st.heading_change_before = heading_change(path);
  st.max_curvature_before = max_curvature(path);
  auto min_clearance = [&](const std::vector<PathPose>& p) {
    double c = kInf;
    for (const PathPose& q : p) c = std::min(c, interpolated_clearance(checker.grid(), q.x, q.y));
    return n == 0 ? 0.0 : c;
  };
  st.min_clearance_before = min_clearance(path);
  auto finish = [&] {
    st.length_after = path_length(path);
    st.heading_change_after = heading_change(path);
    st.max_curvature_after = max_curvature(path);
    st.min_clearance_after = min_clearance(path);
    return st;
  };
  if (n < 7 || !opt.enabled || !opt.validate().ok()) return finish();

  const double kappa_max = 1.0 / checker.vehicle().min_turning_radius;
  // Sampled arcs at full steer: the chord is shorter than the arc, so allow a little over 1/R.
  const double kappa_tol = kappa_max * 1.02 + 1e-9;
  const std::vector<PathPose> orig = path;
  std::vector<double> seg_kappa(n, 0.0);  // seg_kappa[i]: segment i-1 -> i, original
  for (std::size_t i = 1; i < n; ++i) seg_kappa[i] = segment_curvature(orig[i - 1], orig[i]);
  std::vector<double> clear0(n);
  for (std::size_t i = 0; i < n; ++i)
    clear0[i] = interpolated_clearance(checker.grid(), orig[i].x, orig[i].y);

  // Fixed poses: the ends, each cusp, and the poses next to them.
  std::vector<char> fixed(n, 0);
  fixed[0] = fixed[1] = fixed[n - 2] = fixed[n - 1] = 1;
  for (std::size_t i = 1; i + 1 < n; ++i)
    if (path[i].reverse != path[i + 1].reverse) fixed[i - 1] = fixed[i] = fixed[i + 1] = 1;
  // The clearance floor of each pose: its stretch's smallest original clearance (stretches
  // split at cusps), raised to the comfort clearance, capped by the pose's own.
  std::vector<double> floor_clear(n);
  for (std::size_t a = 0; a < n;) {
    std::size_t b = a;
    while (b + 1 < n && !(b > a && path[b].reverse != path[b + 1].reverse)) ++b;
    double m = kInf;
    for (std::size_t i = a; i <= b; ++i) m = std::min(m, clear0[i]);
    for (std::size_t i = a; i <= b; ++i)
      floor_clear[i] = std::min(clear0[i], std::max(m, opt.comfort_clearance));
    a = b + 1;
  }

  auto moved_pose = [&](std::size_t i) {
    return path[i].x != orig[i].x || path[i].y != orig[i].y || path[i].yaw != orig[i].yaw;
  };
  // The rules of the file comment at pose i where it stands ...
  auto place_ok = [&](std::size_t i) {
    const PathPose& q = path[i];
    if (std::hypot(q.x - orig[i].x, q.y - orig[i].y) > opt.max_shift + 1e-9) return false;
    if (interpolated_clearance(checker.grid(), q.x, q.y) < floor_clear[i]) return false;
    return checker.free(q.x, q.y, q.yaw);
  };
  // ... and on the segment s-1 -> s.
  auto segment_ok = [&](std::size_t s) {
    const PathPose &a = path[s - 1], &b = path[s];
    if (segment_curvature(a, b) > std::max(kappa_tol, seg_kappa[s] + 1e-9)) return false;
    return checker.free(0.5 * (a.x + b.x), 0.5 * (a.y + b.y), mid_yaw(a.yaw, b.yaw));
  };
  // Passes from coarse to fine: a window of 2h - 1 poses centred on i moves as a tent (the full
  // step at i, less towards the window's ends) towards the midpoint of the poses h either side;
  // the move is kept only if every pose and segment it touches keeps the rules and the summed
  // heading change over them does not grow (so the drive's never does). Coarse windows
  // take out long bends, fine ones what is left.
  std::vector<PathPose> keep;
  for (int h : {16, 8, 4, 2, 1}) {
    for (int pass = 0; pass < opt.rounds; ++pass) {
      bool any = false;
      for (std::size_t i = static_cast<std::size_t>(h) + 1; i + h + 1 < n; ++i) {
        const std::size_t lo = i - h + 1, hi = i + h - 1;
        bool blocked = false;
        for (std::size_t j = lo; j <= hi && !blocked; ++j) blocked = fixed[j];
        if (blocked) continue;
        const double dx = 0.5 * (path[i - h].x + path[i + h].x) - path[i].x;
        const double dy = 0.5 * (path[i - h].y + path[i + h].y) - path[i].y;
        const double gx = opt.smooth_step * dx + opt.pull_back * (orig[i].x - path[i].x);
        const double gy = opt.smooth_step * dy + opt.pull_back * (orig[i].y - path[i].y);
        if (std::hypot(gx, gy) < opt.min_step) continue;
        keep.assign(path.begin() + static_cast<std::ptrdiff_t>(lo - 1),
                    path.begin() + static_cast<std::ptrdiff_t>(hi + 2));
        auto turning = [&] {  // summed |heading change| over the segments the move touches
          double t = 0.0;
          for (std::size_t s = lo - 1; s <= hi + 2; ++s)
            t += std::abs(wrap_angle(path[s].yaw - path[s - 1].yaw));
          return t;
        };
        const double turning_before = turning();
        for (std::size_t j = lo; j <= hi; ++j) {
          const double f = 1.0 - std::abs(static_cast<double>(j) - static_cast<double>(i)) / h;
          path[j].x += f * gx;
          path[j].y += f * gy;
        }
        for (std::size_t j = lo - 1; j <= hi + 1; ++j)
          if (!fixed[j]) path[j].yaw = tangent_yaw(path, j);
        bool ok = true;
        for (std::size_t j = lo - 1; j <= hi + 1 && ok; ++j) ok = fixed[j] || place_ok(j);
        for (std::size_t s = lo - 1; s <= hi + 2 && ok; ++s) ok = segment_ok(s);
        ok = ok && turning() <= turning_before;
        if (ok) {
          any = true;
        } else {
          std::copy(keep.begin(), keep.end(), path.begin() + static_cast<std::ptrdiff_t>(lo - 1));
        }
      }
      if (!any) break;
    }
  }
  if (const auto& limit = checker.vehicle().max_reverse) keep_reverse_limit(path, orig, *limit);
  for (std::size_t i = 0; i < n; ++i) st.moved += moved_pose(i) ? 1 : 0;
  return finish();
}

}  // namespace scantour::motion
