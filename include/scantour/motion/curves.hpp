#pragma once
// Reeds-Shepp and Dubins curves (OMPL underneath): the shortest paths of a car with a minimum
// turning radius, with and without reversing, ignoring obstacles.

#include <array>
#include <functional>
#include <vector>

#include "scantour/core/arc_planner.hpp"

namespace scantour::motion {

/// A curve as up to five segments: 'L' left arc, 'S' straight, 'R' right arc; signed lengths in
/// metres (negative = reverse).
struct Curve {
  std::array<char, 5> type{};
  std::array<double, 5> length{};
  int segments = 0;
  double total = 0.0;  ///< sum of |length|
};

/// Shortest Reeds-Shepp curve (reversing allowed) or Dubins curve (forward only).
Curve shortest_curve(const Pose2& a, const Pose2& b, double radius, bool reverse);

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
