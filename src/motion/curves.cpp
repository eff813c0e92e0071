// The only translation unit of scantour that includes OMPL's state spaces for curves.

#include "scantour/motion/curves.hpp"

#include <ompl/base/spaces/DubinsStateSpace.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <numbers>
#include <sstream>

namespace scantour::motion {
namespace ob = ompl::base;

namespace {

/// OMPL's state objects are not free to allocate in a hot loop; keep two per thread.
struct States {
  explicit States(const ob::StateSpace& space)
      : space_(space), a(space.allocState()), b(space.allocState()) {}
  ~States() {
    space_.freeState(a);
    space_.freeState(b);
  }
  States(const States&) = delete;
  States& operator=(const States&) = delete;
  const ob::StateSpace& space_;
  ob::State* a;
  ob::State* b;
};

void set(ob::State* s, const Pose2& p) {
  auto* se2 = s->as<ob::SE2StateSpace::StateType>();
  se2->setXY(p.x, p.y);
  se2->setYaw(p.yaw);
}

char letter(int t) {
  return t == 1 ? 'L' : t == 2 ? 'S' : t == 3 ? 'R' : 0;
}

}  // namespace

Pose2 advance(const Pose2& p, double kappa, double s) {
  if (std::abs(kappa) < 1e-12) return {p.x + s * std::cos(p.yaw), p.y + s * std::sin(p.yaw), p.yaw};
  const double yaw = p.yaw + kappa * s;
  return {p.x + (std::sin(yaw) - std::sin(p.yaw)) / kappa,
          p.y - (std::cos(yaw) - std::cos(p.yaw)) / kappa, wrap_angle(yaw)};
}

Status check_turning_radius(double radius, const GridGeometry& g) {
  const double w = g.width * g.resolution, h = g.height * g.resolution;
  const double diagonal = std::hypot(w, h);
  auto m = [](double v) {
    std::ostringstream s;
    s << std::setprecision(6) << v;
    return s.str();
  };
  if (radius > diagonal)
    return Status::Invalid("vehicle.min_turning_radius " + m(radius) +
                           " m: the vehicle cannot turn within the map (" + m(w) + " x " + m(h) +
                           " m, " + m(diagonal) + " m across); it must be at most " + m(diagonal) +
                           " m here");
  const double reach =
      std::max({std::abs(g.x0), std::abs(g.y0), std::abs(g.x0 + w), std::abs(g.y0 + h)});
  if (reach > kMaxCurveRadii * radius)
    return Status::Invalid(
        "vehicle.min_turning_radius " + m(radius) + " m is too small for a map " + m(reach) +
        " m from its local origin: the drive's curves (OMPL's " +
        "Reeds-Shepp and Dubins) are computed to " + m(kMaxCurveRadii) +
        " turning radii; it must be at least " + m(reach / kMaxCurveRadii) + " m here");
  return Status::Ok();
}

Curve shortest_curve(const Pose2& a0, const Pose2& b0, double radius, bool reverse) {
  Curve c;
  Pose2 a = a0, b = b0;
  if (!std::isfinite(a.x + a.y + a.yaw + b.x + b.y + b.yaw + radius) || !(radius > 0.0)) {
    c.total = INFINITY;
    return c;
  }
  const double limit = kMaxCurveRadii * radius;
  if (std::max({std::abs(a.x), std::abs(a.y), std::abs(b.x), std::abs(b.y)}) > limit) {
    // Far from the origin: the same curve from `a` (translation does not change it).
    b = {b.x - a.x, b.y - a.y, b.yaw};
    a = {0.0, 0.0, a.yaw};
    if (!(std::max(std::abs(b.x), std::abs(b.y)) <= limit)) {
      c.total = INFINITY;
      return c;
    }
  }
  if (reverse) {
    thread_local const ob::ReedsSheppStateSpace space(1.0);
    thread_local States st(space);
    // Solve in units of the radius, as OMPL does inside distance().
    set(st.a, {a.x / radius, a.y / radius, a.yaw});
    set(st.b, {b.x / radius, b.y / radius, b.yaw});
    const auto path = space.reedsShepp(st.a, st.b);
    for (int k = 0; k < 5; ++k) {
      if (path.type_[k] == ob::ReedsSheppStateSpace::RS_NOP) continue;
      c.type[c.segments] = letter(path.type_[k]);
      c.length[c.segments] = path.length_[k] * radius;
      ++c.segments;
    }
  } else {
    thread_local const ob::DubinsStateSpace space(1.0);
    thread_local States st(space);
    set(st.a, {a.x / radius, a.y / radius, a.yaw});
    set(st.b, {b.x / radius, b.y / radius, b.yaw});
    const auto path = space.dubins(st.a, st.b);
    for (int k = 0; k < 3; ++k) {
      const auto t = path.type_[k];
      c.type[c.segments] = t == ob::DubinsStateSpace::DUBINS_LEFT    ? 'L'
                           : t == ob::DubinsStateSpace::DUBINS_RIGHT ? 'R'
                                                                     : 'S';
      c.length[c.segments] = path.length_[k] * radius;
      ++c.segments;
    }
  }
  for (int k = 0; k < c.segments; ++k) c.total += std::abs(c.length[k]);
  return c;
}

bool walk_curve(const Pose2& a, const Curve& c, double radius, double step,
                const std::function<bool(const PathPose&)>& visit) {
  Pose2 p = a;
  for (int k = 0; k < c.segments; ++k) {
    const double len = c.length[k];
    if (std::abs(len) < 1e-9) continue;
    const double kappa = c.type[k] == 'L' ? 1.0 / radius : c.type[k] == 'R' ? -1.0 / radius : 0.0;
    const int n = std::max(1, static_cast<int>(std::ceil(std::abs(len) / step)));
    // Headings by rotation (one sine and cosine per segment); each segment ends exactly.
    const double c0 = std::cos(p.yaw), s0 = std::sin(p.yaw);
    const double dth = kappa * len / n, cd = std::cos(dth), sd = std::sin(dth);
    double ci = c0, si = s0;
    for (int i = 1; i < n; ++i) {
      const double cn = ci * cd - si * sd;
      si = si * cd + ci * sd;
      ci = cn;
      const double yaw = wrap_angle(p.yaw + dth * i);
      const PathPose q =
          kappa == 0.0 ? PathPose{p.x + c0 * len * i / n, p.y + s0 * len * i / n, yaw, len < 0}
                       : PathPose{p.x + (si - s0) / kappa, p.y - (ci - c0) / kappa, yaw, len < 0};
      if (!visit(q)) return false;
    }
    p = advance(p, kappa, len);
    if (!visit({p.x, p.y, p.yaw, len < 0})) return false;
  }
  return true;
}

double longest_reverse(const Curve& c, double lead) {
  double longest = 0.0, run = 0.0;
  bool started = false;  // a segment of some length seen (lead joins only the first)
  for (int k = 0; k < c.segments; ++k) {
    const double len = c.length[k];
    if (std::abs(len) < 1e-9) continue;  // walk_curve() drives no pose on it
    if (len < 0) {
      if (!started) run = lead;
      run += -len;
      longest = std::max(longest, run);
    } else {
      run = 0.0;
    }
    started = true;
  }
  return longest;
}

double longest_reverse(const std::vector<PathPose>& path) {
  double longest = 0.0, run = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    if (!path[i].reverse) {
      run = 0.0;
      continue;
    }
    run += std::hypot(path[i].x - path[i - 1].x, path[i].y - path[i - 1].y);
    longest = std::max(longest, run);
  }
  return longest;
}

void sample_curve(const Pose2& a, const Curve& c, double radius, double step,
                  std::vector<PathPose>& out) {
  walk_curve(a, c, radius, step, [&](const PathPose& q) {
    out.push_back(q);
    return true;
  });
}

CurveArcPlanner::CurveArcPlanner(double radius, bool reverse, int heading_bins)
    : radius_(radius), reverse_(reverse), bins_(std::max(1, heading_bins)) {}

ArcResult CurveArcPlanner::plan(const ArcQuery& q, const StopCondition&) const {
  ArcResult r;
  r.status = ArcStatus::kFound;
  Curve best;
  best.total = INFINITY;
  Pose2 goal{q.to.x(), q.to.y(), q.to_yaw.value_or(0.0)};
  if (q.to_yaw) {
    best = shortest_curve(q.from, goal, radius_, reverse_);
  } else {
    for (int b = 0; b < bins_; ++b) {
      const Pose2 g{q.to.x(), q.to.y(),
                    wrap_angle(b * 2 * std::numbers::pi / bins_ - std::numbers::pi)};
      const Curve c = shortest_curve(q.from, g, radius_, reverse_);
      if (c.total < best.total) {
        best = c;
        goal = g;
      }
    }
  }
  r.length = r.cost = best.total;
  r.arrival = goal;
  r.path.push_back({q.from.x, q.from.y, q.from.yaw, false});
  sample_curve(q.from, best, radius_, 0.1, r.path);
  for (std::size_t i = 1; i < r.path.size(); ++i)
    r.gear_changes += r.path[i].reverse != r.path[i - 1].reverse && i > 1;
  return r;
}

}  // namespace scantour::motion
