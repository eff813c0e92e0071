#pragma once
// The fleet's shifts (scenario `vehicles:`, issue 25): the plan's drive, once made, cut into
// shifts by the Split step (tour/split.hpp) with the duration model (core/duration.hpp);
// docs/algorithms.md, "Shifts: the Split step".

#include "scantour/core/geometry.hpp"
#include "scantour/core/scenario.hpp"
#include "scantour/core/status.hpp"
#include "scantour/planner/plan.hpp"

namespace scantour::planner {

/// Fills plan.fleet from the scenario's vehicles and lists the POIs no shift covers in
/// plan.unobserved (UnobservedReason::kNoCapacity). `origin`: the local frame's origin in the scan
/// frame (plan.drive is local). Does nothing without vehicles or without a tour.
///
/// A shift's nodes are consecutive nodes of the drive (stops, and pass-by nodes in a drive-by
/// plan); it drives the tour's legs between them, and from its depot to the first and from the
/// last to its end at transit speed along the straight line (a lower bound of any drive there:
/// depots may lie off the scanned map, where no arc can be planned), except where the depot (or
/// end) is the scenario's start: there the tour's own first (or last) leg, as planned.
Status split_into_shifts(const Scenario& scenario, const Vec3d& origin, Plan& plan);

}  // namespace scantour::planner
