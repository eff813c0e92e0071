#pragma once
// Hybrid A* (Dolgov et al.; Kurzer 2016) for a car-like vehicle on the NavigabilityGrid.
//
// States are continuous poses; they are pruned per (grid cell, heading bin). Each expansion
// drives one step forward or (if allowed) backward at full left, straight or full right steer.
// The goal is reached only by an analytic expansion: a Reeds-Shepp curve (Dubins without
// reversing) from the expanded pose to the exact goal, checked for collision. The heuristic is
// the larger of the obstacle-free curve length (Euclidean distance when the arrival heading is
// free) and a 2-D obstacle-aware distance (Dijkstra on the grid from the goal, kept per goal).
//
// Cost of a step of length d: d * f_d * f_o * (2 - utility), f_d when reversing, f_o when
// steering, utility sampled under the vehicle (1 = full); plus `gear_change_cost` each time the
// vehicle switches between forward and reverse.

#include <memory>
#include <mutex>
#include <unordered_map>

#include "scantour/core/arc_planner.hpp"
#include "scantour/motion/vehicle.hpp"

namespace scantour::motion {

struct HybridAStarOptions {
  int heading_bins = 72;
  double step = 0.0;              ///< m per expansion; 0: 1.5 cell diagonals, at least 0.2 m
  double reverse_factor = 2.0;    ///< f_d > 1
  double steer_factor = 1.1;      ///< f_o > 1
  double gear_change_cost = 3.0;  ///< m-equivalent per switch between forward and reverse
  double sample_step = 0.0;       ///< m between collision checks on curves; 0: one cell
  /// Try the analytic expansion every n-th expansion far from the goal, every one when the
  /// heuristic is below `analytic_near` metres.
  int analytic_every = 10;
  double analytic_near = 2.0;
  /// Weight on the heuristic (weighted A*): 1 keeps it admissible up to the discretisation;
  /// larger values expand fewer nodes for a cost at most this factor above the search's best.
  double heuristic_weight = 1.5;
  std::size_t max_nodes = 4'000'000;  ///< memory bound, on top of the caller's stop condition

  Status validate() const;
};

class HybridAStar final : public ArcPlanner {
 public:
  HybridAStar(const density::NavigabilityGrid& grid, const VehicleParams& vehicle,
              const HybridAStarOptions& options = {});
  ~HybridAStar() override;

  ArcResult plan(const ArcQuery& query, const StopCondition& stop) const override;
  std::string name() const override { return "hybrid-a*"; }
  /// The shortest way over passable cells (the goal's Dijkstra field, shared with the search's
  /// heuristic), shrunk by the 8-connected grid's worst excess over a straight line (a factor
  /// of sqrt(4 - 2 sqrt 2) = 1.0824) and by two cell diagonals for the ends' offsets from their
  /// cell centres; never below the straight line. Infinity when the two lie in different
  /// components of passable ground (plan() then finds no path either).
  double lower_bound(const Vec2d& from, const Vec2d& to) const override;
  const FootprintChecker& checker() const { return checker_; }

 private:
  struct Heuristic2D;
  std::shared_ptr<const Heuristic2D> heuristic_for(const Vec2d& goal) const;

  const density::NavigabilityGrid* grid_;
  VehicleParams vehicle_;
  HybridAStarOptions opt_;
  FootprintChecker checker_;
  mutable std::mutex mutex_;
  mutable std::unordered_map<std::size_t, std::shared_ptr<const Heuristic2D>> heuristics_;
};

}  // namespace scantour::motion
