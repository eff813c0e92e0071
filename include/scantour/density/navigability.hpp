#pragma once
// NavigabilityGrid: where on the ground the vehicle can be (the paper's navigable-areas
// density), with the clearance to the nearest non-drivable cell and a utility density.
//
// A column with occupied voxels but no ground is an obstacle; a column with none is unknown.
// A cell is free when its column holds ground (the top of a thin run of occupied voxels with
// `vehicle_height` of empty space above it) or is an empty column that a fill gave ground (see
// below), the ground is flat (slope under `max_slope`, steps to neighbours under `max_step`),
// and no keep-out zone covers it. Cells without ground are unknown, and unknown is not free.
// Clearance is the Euclidean distance from a cell centre to the nearest cell that is not free
// (or the grid's edge).
//
// Fills (only empty columns, never across an occupied one): `fill_radius` fills a column that
// ground surrounds in all four quadrants. With a `sensor` (one sweep of a spinning LiDAR, see
// docs/algorithms.md, "Ground on sparse sweeps"), an empty column also gets ground when the
// ray from the sensor through it meets ground on both sides (no obstacle column between) and
// the gap is no wider than the rings explain (the beam model's spacing at that range, or twice
// the median gap seen there), the height interpolated along the ray; and the blind circle
// around the sensor (the empty columns connected to the sensor's column) gets the plane of the
// ground ring around it. The sensor's own vehicle (columns within `self_radius` with nothing at
// or above the sensor) is cleared first. In a sweep, slopes are measured over at least 0.3 m
// each side (the rings' heights carry the sensor's range noise).
//
// Standing: a vehicle stands on a free cell when its oriented footprint (covered by
// ceil(4 length / width) discs along its long axis) fits on free cells in at least one of 12
// headings (every 15 degrees); the heading is left to the drive, which checks the footprint
// exactly at its goal. Without a footprint (`vehicle_length` 0) it needs `stand_radius` of
// clearance (any heading).
//
// Time O(cells + voxels + points) plus, with a sensor, the ray marches across gaps: each empty
// column within the scanned range marches at most `max_gap` (m) each way, O(cells * max_gap /
// resolution) at worst, in practice the gaps' widths. Memory: about 30 bytes per cell.

#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "scantour/core/grid2d.hpp"
#include "scantour/core/scenario.hpp"
#include "scantour/core/status.hpp"
#include "scantour/density/occupancy_map.hpp"

namespace scantour::density {

enum class Traversability : std::uint8_t { kUnknown = 0, kFree = 1, kObstacle = 2 };

/// m: how far a sweep's sensor (NavigabilityOptions::sensor, map.sensor_origin) may lie from
/// the scan's horizontal extent when the scan must be a sweep (require_blind_circle false);
/// the ring-gap tables grow with its distance. Farther is an error; with require_blind_circle
/// such a sensor has no blind circle and the scan is not taken for a sweep.
inline constexpr double kMaxSensorOffset = 1000.0;

struct NavigabilityOptions {
  double vehicle_height = 1.6;  ///< m of empty space needed above the ground
  double max_slope = 0.26;      ///< rad
  double max_step = 0.1;        ///< m between neighbouring cells
  /// The thickest run of occupied voxels that still counts as ground (m); a thicker one is a
  /// wall or a solid seen from the side.
  double max_ground_thickness = 0.3;
  /// Clearance a vehicle centre needs to pass in some heading (m): half the vehicle's width.
  double pass_radius = 0.4;
  /// Clearance with which the vehicle stands in any heading (m): half the vehicle's diagonal.
  /// Without a footprint (vehicle_length 0) a viewpoint needs it.
  double stand_radius = 0.72;
  /// The vehicle's footprint (m) for the stand rule: it stands where it fits in some heading.
  /// 0: no footprint, the stand rule is `stand_radius` in every heading.
  double vehicle_length = 0.0, vehicle_width = 0.0;
  /// An empty column (no voxel at all) is given ground when ground lies within this radius (m)
  /// in all four quadrants around it, at heights within a step: sparse floors and the gaps
  /// between a spinning LiDAR's rings. 0 turns filling off.
  double fill_radius = 0.25;
  /// Ground needs this many of 8 neighbours with ground a step away (a surface, not a line).
  int min_ground_neighbours = 4;
  /// One sweep of a spinning LiDAR: the sensor's position (local frame). Unset: no sweep fills
  /// (merged scans, voxel maps: today's ground).
  std::optional<Vec3d> sensor;
  /// rad, the angle between neighbouring beams that reach the ground. A ring gap on flat
  /// ground at range d from a sensor h above it is about (d^2 + h^2) beam_spacing / h; a gap up
  /// to that, or up to twice the median gap seen at that range, and at most `max_gap`, is filled.
  double beam_spacing = 0.01745;
  double max_gap = 6.0;  ///< m
  /// m, how far from the sensor its blind circle may reach.
  double blind_radius = 8.0;
  /// Take the scan for a sweep only if the sensor's column is empty and ringed by ground (its
  /// blind circle): merged scans have ground there and keep today's ground (map.ground auto).
  bool require_blind_circle = false;
  /// m: in a sweep, the columns this close to the sensor (horizontally) with nothing at or above
  /// its height are the vehicle that carries it and are cleared before the fills. A parked car
  /// that close would be cleared too. from_scenario: map.self_radius.
  double self_radius = 0.0;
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
  /// The vehicle can stand on the cell in some heading (candidate viewpoint): see the header's
  /// comment.
  bool standable(int i, int j) const { return standable_(i, j) != 0; }
  const NavigabilityOptions& options() const { return options_; }

  std::size_t count(Traversability t) const;
  /// Empty columns given ground: by `fill_radius`, by the ring-gap fill, in the blind circle.
  std::size_t num_filled() const { return filled_; }
  std::size_t num_gap_filled() const { return gap_filled_; }
  std::size_t num_blind_filled() const { return blind_filled_; }
  /// With a sensor: its height above the ground it saw nearby (m), as the gap rule used it;
  /// NaN without.
  double sensor_height() const { return sensor_height_; }
  /// The sweep fills ran (a sensor was given and, if required, its blind circle was found).
  bool swept() const { return swept_; }
  /// Columns cleared as the sensor's own vehicle.
  std::size_t num_self_cleared() const { return self_cleared_; }

  const Grid2D<Traversability>& state_grid() const { return state_; }
  const Grid2D<float>& clearance_grid() const { return clearance_; }

  /// Builds the grid at the map's resolution over the occupied bounds. `points` (local frame,
  /// may be empty) refine ground heights beyond voxel steps.
  static Result<NavigabilityGrid> build(const OccupancyMap& map, std::span<const Vec3f> points,
                                        const NavigabilityOptions& options);

  /// A part of a grid assembled from tiles: a tile's grid and the zone (local frame,
  /// [x0, x1) x [y0, y1)) whose cells it gives.
  struct Part {
    const NavigabilityGrid* grid = nullptr;
    double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;
  };
  /// One grid of geometry `geo` from tiles of one scan on one lattice (a campaign's): each
  /// cell is the cell of the part whose zone holds its centre (the first such part), unknown
  /// where no part has it; the components are found anew over the whole grid, and the fill
  /// counters are the parts' sums. Fails when a part's resolution or lattice differs from
  /// `geo`'s. O(cells) time and memory.
  static Result<NavigabilityGrid> stitch(const GridGeometry& geo, const std::vector<Part>& parts);

  /// The grid as bytes, every field bit for bit ("scantour-grid/1", docs/formats.md: a stored
  /// map stage), and back; `what` names the input in messages. O(cells) time and memory.
  std::string serialize() const;
  static Result<NavigabilityGrid> deserialize(std::string_view bytes, const std::string& what);

 private:
  /// The fills of a sweep (ring gaps, blind circle); `quantum`: r without points, else 0.
  /// `self_columns`: the columns within self_radius with nothing at or above the sensor.
  static void sweep_fill(NavigabilityGrid& g, const NavigabilityOptions& opt, double quantum,
                         const std::vector<std::size_t>& self_columns);
  NavigabilityOptions options_;
  Grid2D<Traversability> state_;
  Grid2D<float> ground_;
  Grid2D<float> clearance_;
  Grid2D<float> utility_;
  Grid2D<int> component_;
  Grid2D<std::uint8_t> standable_;
  std::size_t filled_ = 0, gap_filled_ = 0, blind_filled_ = 0;
  double sensor_height_ = std::numeric_limits<double>::quiet_NaN();
  bool swept_ = false;
  std::size_t self_cleared_ = 0;
};

/// Exact Euclidean distance transform (Felzenszwalb and Huttenlocher): for every cell, the
/// distance in cells to the nearest cell where `site` is true (infinity if there is none).
std::vector<float> distance_transform(const std::vector<char>& site, int width, int height);

}  // namespace scantour::density
