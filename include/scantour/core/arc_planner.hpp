#pragma once
// ArcPlanner: the drive from a pose to a position, as the tour layer needs it. Arcs are asked for
// lazily and depend on the heading the vehicle arrives with. Implementations: the hybrid A*
// (motion/), Reeds-Shepp curves without obstacles (motion/), straight lines (here), and cost
// matrices (tour/). The cheaper ones are lower bounds of the dearer ones.

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "scantour/core/geometry.hpp"
#include "scantour/core/ids.hpp"
#include "scantour/core/stop_condition.hpp"

namespace scantour {

/// A pose on a path; `reverse` is the gear of the segment that ends at this pose.
struct PathPose {
  double x = 0.0, y = 0.0, yaw = 0.0;
  bool reverse = false;
};

enum class ArcStatus {
  kFound,
  kStartInCollision,  ///< no path: the start pose is not collision-free
  kGoalInCollision,   ///< no path: no collision-free pose at the goal
  kExhausted,         ///< no path: the whole reachable search space was searched
  kBudgetSpent,       ///< the stop condition ended the search before a path was found
};
const char* to_string(ArcStatus s);

struct ArcResult {
  ArcStatus status = ArcStatus::kExhausted;
  std::string message;
  std::vector<PathPose> path;  ///< from the start to the arrival pose, sampled (empty if none)
  double length = 0.0;         ///< m driven, forward and reverse
  double cost = 0.0;           ///< penalised cost (reverse, turning, gear changes, utility)
  Pose2 arrival;               ///< the pose the vehicle arrives with
  std::size_t expansions = 0;
  double seconds = 0.0;
  int gear_changes = 0;
  bool found() const { return status == ArcStatus::kFound; }
};

struct ArcQuery {
  Pose2 from;
  Vec2d to = Vec2d::Zero();
  std::optional<double> to_yaw;  ///< unset: any arrival heading
};

/// Contract: plan() never runs past `stop`; it returns kBudgetSpent when stopped before a
/// result, and never the same status for a spent budget as for a proved absence of a path.
/// It must be safe to call plan() from several threads at once on one object.
class ArcPlanner {
 public:
  virtual ~ArcPlanner() = default;
  virtual ArcResult plan(const ArcQuery& query, const StopCondition& stop) const = 0;
  virtual std::string name() const = 0;
  /// A lower bound of plan({from, any heading}, to).cost, for pruning in the tour solvers;
  /// infinity when no arc can exist. Contract: never above the cost of an arc plan() finds, for
  /// any start heading; thread-safe. The default is the straight-line distance, valid for every
  /// planner whose cost is at least the length driven.
  virtual double lower_bound(const Vec2d& from, const Vec2d& to) const {
    return (to - from).norm();
  }
  /// out[k] = lower_bound(from, targets[k]) for every k, the same numbers as one call per target
  /// (so results never depend on which form was asked); planners with a cheaper batch (one search
  /// from `from`) override it. Throws std::invalid_argument when the spans differ in size.
  virtual void lower_bounds(const Vec2d& from, std::span<const Vec2d> targets,
                            std::span<double> out) const;
};

/// Straight lines: length = Euclidean distance, arrival heading = the line's bearing (or the
/// requested one). A lower bound of every other planner's length and cost.
class EuclideanArcPlanner final : public ArcPlanner {
 public:
  ArcResult plan(const ArcQuery& query, const StopCondition& stop) const override;
  std::string name() const override { return "euclidean"; }
};

}  // namespace scantour
