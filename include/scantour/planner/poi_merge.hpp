#pragma once
// Colocated and near-duplicate POIs merged into one (issue 28): POIs at the same place (within
// kPoiMergeFraction of the map's voxel edge) with the same normal (both unset, or both set and
// within kPoiMergeNormalAngle of each other) are one POI for the visibility stage, the tour and
// the pictures: one column of the visibility matrix, one POI the tour must cover, one disc in
// plan.png. The plan lists every original POI: each member of a merged set takes its
// representative's place in the stops' `observes` and `sees`, the observations and the
// unobserved list (expand_plan). The representative is the set's first POI in the scenario's
// order; every member lies within the tolerance of it (no chains). O(n) expected time: a hash of
// the positions quantised to the tolerance, each POI compared with the representatives of the
// 27 cells around its own (docs/algorithms.md, "Colocated POIs").

#include <cstddef>
#include <string>
#include <vector>

#include "scantour/core/scenario.hpp"
#include "scantour/planner/plan.hpp"

namespace scantour::planner {

/// POIs closer than this fraction of the voxel edge (map.resolution) are one place.
inline constexpr double kPoiMergeFraction = 0.01;
/// rad: normals closer in direction than this are one normal.
inline constexpr double kPoiMergeNormalAngle = 0.01;

struct PoiMerge {
  /// The scenario with one POI per set (the representatives, in the scenario's order); equal to
  /// the given one when nothing merges.
  Scenario merged;
  /// Per POI of `merged`: the indices of the given scenario's POIs it stands for, the
  /// representative first, then the others in the scenario's order.
  std::vector<std::vector<std::size_t>> members;
  double tolerance = 0.0;  ///< m
  /// Some set holds more than one POI.
  bool any() const { return merged.pois.size() != original_pois; }
  std::size_t original_pois = 0;
};

/// Merges the POIs of `scenario` (checked: finite positions and normals) on a map of voxels of
/// edge `resolution` (m).
PoiMerge merge_pois(const Scenario& scenario, double resolution);

/// The plan of the merged scenario as a plan of the given one: every merged POI's id followed by
/// its members' in the stops' observes and sees, the observations and the unobserved POIs (each
/// member with its representative's status, observation and reason); Plan::pois the given
/// count; Plan::merged_pois the sets of more than one POI. `original`: the given scenario.
void expand_plan(const PoiMerge& merge, const Scenario& original, Plan& plan);

}  // namespace scantour::planner
