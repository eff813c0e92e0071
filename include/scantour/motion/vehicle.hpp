#pragma once
// The vehicle's footprint on the NavigabilityGrid. The pose (x, y, yaw) is the centre of the
// footprint rectangle; the turning radius applies to that point.

#include "scantour/core/arc_planner.hpp"
#include "scantour/core/scenario.hpp"
#include "scantour/density/navigability.hpp"

namespace scantour::motion {

/// Collision checks of the oriented footprint against the grid. Cheap where the clearance
/// decides (a disc cover of the box), exact (every cell under the box) near obstacles.
class FootprintChecker {
 public:
  FootprintChecker(const density::NavigabilityGrid& grid, const VehicleParams& vehicle);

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
  VehicleParams vehicle_;
  double inner_, outer_;  ///< inscribed and circumscribed radii
  int discs_;
  double disc_radius_, disc_spacing_;
};

}  // namespace scantour::motion
