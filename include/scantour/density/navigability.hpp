#pragma once
// NavigabilityGrid: where on the ground the vehicle can be (the paper's navigable-areas
// density), with the clearance to the nearest non-drivable cell and a utility density.
//
// A column with occupied voxels but no ground is an obstacle; a column with none is unknown.
// A cell is free when its column holds ground (the top of a thin run of occupied voxels with
// `vehicle_height` of empty space above it), the ground is flat (slope under `max_slope`, steps
// to neighbours under `max_step`), and no keep-out zone covers it. Cells without observed
// ground are unknown, and unknown is not free. Clearance is the Euclidean distance from a cell
// centre to the nearest cell that is not free (or the grid's edge).

#include <optional>
#include <span>
#include <vector>

#include "scantour/core/grid2d.hpp"
#include "scantour/core/scenario.hpp"
#include "scantour/core/status.hpp"
#include "scantour/density/occupancy_map.hpp"

namespace scantour::density {

enum class Traversability : std::uint8_t { kUnknown = 0, kFree = 1, kObstacle = 2 };

struct NavigabilityOptions {
  double vehicle_height = 1.6;  ///< m of empty space needed above the ground
  double max_slope = 0.26;      ///< rad
  double max_step = 0.1;        ///< m between neighbouring cells
  /// The thickest run of occupied voxels that still counts as ground (m); a thicker one is a
  /// wall or a solid seen from the side.
  double max_ground_thickness = 0.3;
  /// Clearance a vehicle centre needs to pass in some heading (m): half the vehicle's width.
  double pass_radius = 0.4;
  /// Clearance a viewpoint needs so that the vehicle can stand there in any heading (m): half
  /// the vehicle's diagonal.
  double stand_radius = 0.72;
  /// An empty column (no voxel at all) is given ground when ground lies within this radius (m)
  /// in all four quadrants around it, at heights within a step: sparse floors and the gaps
  /// between a spinning LiDAR's rings. 0 turns filling off.
  double fill_radius = 0.25;
  /// Ground needs this many of 8 neighbours with ground a step away (a surface, not a line).
  int min_ground_neighbours = 4;
  /// Zones in the local frame (the caller shifts them by the origin); utility 0 = keep out.
  std::vector<Zone> zones;

  /// From a scenario's vehicle and map parameters and zones (shifted to the local frame).
  static NavigabilityOptions from_scenario(const Scenario& s, const Vec3d& origin);
  Status validate() const;
};

class NavigabilityGrid {
 public:
  const GridGeometry& geometry() const { return state_.geometry(); }
  Traversability state(int i, int j) const { return state_(i, j); }
  /// Height of the ground (local frame); NaN where unknown.
  float ground(int i, int j) const { return ground_(i, j); }
  float clearance(int i, int j) const { return clearance_(i, j); }
  float utility(int i, int j) const { return utility_(i, j); }
  /// Connected component of the cells a vehicle can pass (clearance >= pass_radius); -1 else.
  int component(int i, int j) const { return component_(i, j); }
  /// A vehicle can pass through the cell in some heading.
  bool passable(int i, int j) const { return component_(i, j) >= 0; }
  /// A vehicle can stand on the cell in any heading (candidate viewpoint).
  bool standable(int i, int j) const {
    return state_(i, j) == Traversability::kFree && clearance_(i, j) >= options_.stand_radius;
  }
  const NavigabilityOptions& options() const { return options_; }

  std::size_t count(Traversability t) const;
  std::size_t num_filled() const { return filled_; }

  const Grid2D<Traversability>& state_grid() const { return state_; }
  const Grid2D<float>& clearance_grid() const { return clearance_; }

  /// Builds the grid at the map's resolution over the occupied bounds. `points` (local frame,
  /// may be empty) refine ground heights beyond voxel steps.
  static Result<NavigabilityGrid> build(const OccupancyMap& map, std::span<const Vec3f> points,
                                        const NavigabilityOptions& options);

 private:
  NavigabilityOptions options_;
  Grid2D<Traversability> state_;
  Grid2D<float> ground_;
  Grid2D<float> clearance_;
  Grid2D<float> utility_;
  Grid2D<int> component_;
  std::size_t filled_ = 0;
};

/// Exact Euclidean distance transform (Felzenszwalb and Huttenlocher): for every cell, the
/// distance in cells to the nearest cell where `site` is true (infinity if there is none).
std::vector<float> distance_transform(const std::vector<char>& site, int width, int height);

}  // namespace scantour::density
