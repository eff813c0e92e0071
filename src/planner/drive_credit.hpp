#pragma once
// Drive-by credit (`observe: drive`), internal to the planner. Given the tour of the search
// (viewpoints and pass-by candidates in order, each seeing its POIs at a stop), it credits every
// POI the scanner sees along the legs (visibility::DriveObserver), keeps as stops only the nodes
// still needed for the rest (a greedy set cover over the tour's nodes), and then drops nodes
// that are not stops from the route when the drive without them is no longer and every POI
// stays observed. Nodes kept but not stopped at are pass-by points: the vehicle drives through
// them.
//
// The tries judge a leg on its planned poses; the result is judged on the smoothed poses the
// vehicle drives: the last route taken whose smoothed drive still lets a cover of stops be
// found is returned (its stops from that drive). Smoothing each tried leg would cost more than
// the tries themselves.
//
// Why the result is never worse than the tour it starts from: every step keeps each POI the
// tour observes observed (by a stop that sees it, or by a leg's credited observation), a drop is
// taken only when the whole drive gets no longer, and the tour itself, stopping everywhere,
// always passes.
//
// Cost: the legs are the arc cache's (arcs cached by their start heading bin). A drop try plans
// the new leg and the legs after it until one starts in the heading bin it started in before
// (then the rest of the chain is unchanged); a try that needs more than three is not taken.
// A leg is credited once per pose kind (observations are kept per arc). Tries end at the stop
// condition or once `max_new_arcs` arcs are new (a count, so the result does not depend on the
// machine).

#include <functional>
#include <memory>
#include <vector>

#include "scantour/core/arc_planner.hpp"
#include "scantour/core/ids.hpp"
#include "scantour/core/stop_condition.hpp"
#include "scantour/visibility/drive_observation.hpp"

namespace scantour::planner::detail {

/// The arc from tour node `from` (0: the start) with heading `yaw` to node `to`.
using ArcFn = std::function<std::shared_ptr<const ArcResult>(int from, double yaw, int to)>;
/// The poses the vehicle drives for an arc (smoothed), the same for the same arc; the reference
/// stays valid while the caller keeps the arc (the planner keeps them memoised per arc).
using PathFn = std::function<const std::vector<PathPose>&(const ArcResult& arc)>;

struct DriveCredit {
  std::vector<int> route;  ///< tour nodes (>= 1) in driving order
  std::vector<char> stop;  ///< per route entry: the vehicle stops there
  /// Per leg (route.size() + 1, the last back to the start): the arc.
  std::vector<std::shared_ptr<const ArcResult>> arcs;
  /// Per leg: the first observation of each POI credited to it (along = m from the leg's start).
  std::vector<std::vector<visibility::Observation>> observations;
  std::vector<char> drive_covered;  ///< per POI: seen along some leg
  double length = 0.0;              ///< m, the planned arcs' lengths summed
  double cost = 0.0;
  std::size_t drops = 0, tries = 0;
  bool stopped_early = false;  ///< the stop condition ended the drop tries
};

/// What the drop tries may spend, and how they rank.
struct CreditLimits {
  std::function<std::size_t()> arcs_planned;    ///< arcs planned so far (the cache's)
  std::size_t max_new_arcs = 0;                 ///< tries end once this many are new
  std::function<double(int, int)> lower_bound;  ///< of the arc between two tour nodes
};

/// `sees[v]`: the POIs node v + 1 sees at a stop; `needed`: per POI, observed by the stop tour;
/// `same_bin(a, b)`: arcs from headings a and b are the same arc (the cache's heading bins).
DriveCredit credit_drive(const std::vector<int>& tour, double start_yaw,
                         const std::vector<std::vector<PoiId>>& sees,
                         const std::vector<char>& needed, const ArcFn& arc, const PathFn& path,
                         const std::function<bool(double, double)>& same_bin,
                         const CreditLimits& limits, const visibility::DriveObserver& observer,
                         const StopCondition& stop);

}  // namespace scantour::planner::detail
