#pragma once
// Reeds-Shepp and Dubins curves (OMPL underneath): the shortest paths of a car with a minimum
// turning radius, with and without reversing, ignoring obstacles.

#include <array>
#include <functional>
#include <vector>

#include "scantour/core/arc_planner.hpp"
#include "scantour/core/grid2d.hpp"
#include "scantour/core/status.hpp"

namespace scantour::motion {

/// The farthest a pose may lie from the local origin, in turning radii, for shortest_curve:
/// OMPL's Reeds-Shepp and Dubins solvers work in units of the radius and fail their own
/// assertions (SIGABRT) from about 1e9 radii on (measured: 3e8 is fine), so 1e8 leaves room.
inline constexpr double kMaxCurveRadii = 1e8;

/// Whether a vehicle of turning radius `radius` (m) can drive curves on `grid` (local frame):
/// every point of the grid within kMaxCurveRadii radii of the local origin, and the radius at
/// most the grid's diagonal (else the vehicle cannot turn anywhere on the map). An input error
/// naming vehicle.min_turning_radius and the radius that would fit; else ok.
Status check_turning_radius(double radius, const GridGeometry& grid);

/// A curve as up to five segments: 'L' left arc, 'S' straight, 'R' right arc; signed lengths in
/// metres (negative = reverse).
struct Curve {
  std::array<char, 5> type{};
  std::array<double, 5> length{};
  int segments = 0;
  double total = 0.0;  ///< sum of |length|
};

/// Shortest Reeds-Shepp curve (reversing allowed) or Dubins curve (forward only). Beyond
/// kMaxCurveRadii radii from the origin it is solved from `a` (the same curve, moved); a curve
/// longer than that is not computed (no segments, total infinity): never an abort.
Curve shortest_curve(const Pose2& a, const Pose2& b, double radius, bool reverse);

/// The longest stretch (m) the curve drives in reverse in one go: consecutive reverse segments
/// summed, the first of them lengthened by `lead` (the reverse stretch the vehicle is on when the
/// curve begins) if the curve begins in reverse. 0 when it never reverses (and `lead` is ignored).
double longest_reverse(const Curve& c, double lead = 0.0);

/// The longest stretch (m) a path drives in reverse in one go: the summed chords between
/// consecutive poses of each run of poses marked `reverse` (a pose's gear is that of the step
/// ending at it), the first pose's mark not counted (it has no step before it).
double longest_reverse(const std::vector<PathPose>& path);

/// Poses along the curve every `step` metres (and at its end), starting after `a`.
void sample_curve(const Pose2& a, const Curve& c, double radius, double step,
                  std::vector<PathPose>& out);
/// The same poses, handed to `visit` one by one; stops at once (returning false) when `visit`
/// returns false, as a collision check does at the first hit.
bool walk_curve(const Pose2& a, const Curve& c, double radius, double step,
                const std::function<bool(const PathPose&)>& visit);

/// Moves a pose along an arc (curvature kappa, 1/m; 0 = straight) by signed length s.
Pose2 advance(const Pose2& p, double kappa, double s);

/// Obstacle-free curves as an ArcPlanner: a lower bound of the hybrid A*'s length and cost.
/// With a free arrival heading, the shortest curve over `heading_bins` arrival headings.
class CurveArcPlanner final : public ArcPlanner {
 public:
  CurveArcPlanner(double radius, bool reverse, int heading_bins = 72);
  ArcResult plan(const ArcQuery& query, const StopCondition& stop) const override;
  std::string name() const override { return reverse_ ? "reeds-shepp" : "dubins"; }

 private:
  double radius_;
  bool reverse_;
  int bins_;
};

}  // namespace scantour::motion
