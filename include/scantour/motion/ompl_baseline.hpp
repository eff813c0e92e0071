#pragma once
// A sampling-based baseline for benchmarks: OMPL's RRT* over the same Reeds-Shepp space and the
// same footprint check as the hybrid A*, with a time limit, then OMPL's path simplification.

#include "scantour/core/arc_planner.hpp"
#include "scantour/density/navigability.hpp"

namespace scantour::motion {

/// Plans one arc (free arrival heading: the goal is the position). `seed` seeds OMPL's RNG on
/// the first call of the process only (OMPL allows no re-seeding once planners exist).
ArcResult plan_with_ompl(const density::NavigabilityGrid& grid, const VehicleParams& vehicle,
                         const ArcQuery& query, double time_limit, std::uint64_t seed);

}  // namespace scantour::motion
