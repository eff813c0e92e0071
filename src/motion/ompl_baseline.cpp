#include "scantour/motion/ompl_baseline.hpp"

#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <chrono>
#include <cmath>
#include <mutex>

#include "scantour/motion/vehicle.hpp"

namespace scantour::motion {
namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

/// The goal position with any heading.
class PositionGoal : public ob::GoalSampleableRegion {
 public:
  PositionGoal(const ob::SpaceInformationPtr& si, Vec2d at, const FootprintChecker& checker)
      : ob::GoalSampleableRegion(si), at_(at), checker_(checker) {
    setThreshold(0.05);
  }
  double distanceGoal(const ob::State* s) const override {
    const auto* p = s->as<ob::SE2StateSpace::StateType>();
    return std::hypot(p->getX() - at_.x(), p->getY() - at_.y());
  }
  void sampleGoal(ob::State* s) const override {
    auto* p = s->as<ob::SE2StateSpace::StateType>();
    for (int k = 0; k < 64; ++k) {
      const double yaw = rng_.uniformReal(-M_PI, M_PI);
      if (checker_.free(at_.x(), at_.y(), yaw) || k == 63) {
        p->setXY(at_.x(), at_.y());
        p->setYaw(yaw);
        return;
      }
    }
  }
  unsigned int maxSampleCount() const override { return 1000000; }

 private:
  Vec2d at_;
  const FootprintChecker& checker_;
  mutable ompl::RNG rng_;
};

}  // namespace

ArcResult plan_with_ompl(const density::NavigabilityGrid& grid, const VehicleParams& vehicle,
                         const ArcQuery& q, double time_limit, std::uint64_t seed) {
  static std::once_flag once;
  std::call_once(once, [&] {
    ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(seed));
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  });
  const auto t0 = std::chrono::steady_clock::now();
  ArcResult res;
  const FootprintChecker checker(grid, vehicle);
  auto space = std::make_shared<ob::ReedsSheppStateSpace>(vehicle.min_turning_radius);
  const GridGeometry& g = grid.geometry();
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, g.x0);
  bounds.setHigh(0, g.x0 + g.width * g.resolution);
  bounds.setLow(1, g.y0);
  bounds.setHigh(1, g.y0 + g.height * g.resolution);
  space->setBounds(bounds);
  og::SimpleSetup ss(space);
  ss.setStateValidityChecker([&](const ob::State* s) {
    const auto* p = s->as<ob::SE2StateSpace::StateType>();
    return checker.free(p->getX(), p->getY(), p->getYaw());
  });
  // OMPL's resolution is a fraction of the space's extent, too coarse for Reeds-Shepp curves:
  // set half a cell in metres.
  ss.getSpaceInformation()->setStateValidityCheckingResolution(0.5 * g.resolution /
                                                               space->getMaximumExtent());
  ob::ScopedState<> start(space);
  start->as<ob::SE2StateSpace::StateType>()->setXY(q.from.x, q.from.y);
  start->as<ob::SE2StateSpace::StateType>()->setYaw(q.from.yaw);
  ss.setStartState(start);
  ss.setGoal(std::make_shared<PositionGoal>(ss.getSpaceInformation(), q.to, checker));
  ss.setPlanner(std::make_shared<og::RRTstar>(ss.getSpaceInformation()));
  const auto solved = ss.solve(time_limit);
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!solved || !ss.haveExactSolutionPath()) {
    res.status = ArcStatus::kBudgetSpent;
    res.message = "RRT* found no exact solution within the time limit";
    return res;
  }
  ss.simplifySolution();
  og::PathGeometric path = ss.getSolutionPath();
  res.length = path.length();
  res.cost = res.length;
  path.interpolate(static_cast<unsigned>(std::max(2.0, res.length / (0.5 * g.resolution))));
  for (unsigned i = 0; i < static_cast<unsigned>(path.getStateCount()); ++i) {
    const auto* p = path.getState(i)->as<ob::SE2StateSpace::StateType>();
    res.path.push_back({p->getX(), p->getY(), p->getYaw(), false});
  }
  res.arrival = {res.path.back().x, res.path.back().y, res.path.back().yaw};
  res.status = ArcStatus::kFound;
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace scantour::motion
