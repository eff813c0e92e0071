#pragma once
// The vehicle's footprint on the NavigabilityGrid. The pose (x, y, yaw) is the centre of the
// footprint rectangle; the turning radius applies to that point.

#include "scantour/core/arc_planner.hpp"
#include "scantour/core/scenario.hpp"
#include "scantour/density/navigability.hpp"

namespace scantour::motion {

//// Collision checks of the oriented footprint against the grid. Cheap where the clearance
/// decides (a disc cover of the box); near obstacles, every cell the box can touch must be free
/// (a template per heading bin, grown by the position and heading slack of a cell and a bin:
/// conservative by at most half a cell diagonal plus half a bin's swing).
class FootprintChecker {
 public:
  /// `heading_bins`: the near-obstacle test uses one precomputed cell template per bin.
  FootprintChecker(const density::NavigabilityGrid& grid, const VehicleParams& vehicle,
                   int heading_bins = 72);

  /// True if the footprint at the pose lies on free cells only.
  bool free(double x, double y, double yaw) const;
  /// Clearance (m) at a point: distance to the nearest non-free cell, conservative (less the
  /// offset of the point from its cell's centre); negative outside free space.
  double clearance_at(double x, double y) const;
  double utility_at(double x, double y) const;
  const density::NavigabilityGrid& grid() const { return *grid_; }
  const VehicleParams& vehicle() const { return vehicle_; }

 private:
  bool exact(double x, double y, double yaw) const;
  const density::NavigabilityGrid* grid_;
  static constexpr int kSub = 4;
  /// Per heading bin and sub-cell position (kSub x kSub per cell), the cell offsets (di, dj)
  /// that a footprint centred anywhere in that sub-cell, heading anywhere in the bin, can touch.
  std::vector<std::vector<std::pair<int, int>>> templates_;
  VehicleParams vehicle_;
  int bins_;
  double inner_, outer_;  ///< inscribed and circumscribed radii
  int discs_;
  double disc_radius_, disc_spacing_;
};

}  // namespace scantour::motion
