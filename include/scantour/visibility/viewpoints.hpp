#pragma once
// Viewpoints: from where the POIs can be seen. Candidate positions are the cells of the
// NavigabilityGrid where the vehicle can stand; the sensor sits `sensor_height` above their
// ground. A POI is seen from a position when it lies within the sensor's range (and vertical
// field of view, and quality limits, when set: SensorReach) and a sight line from the sensor
// reaches the POI's voxel (see sight_lines): a POI in free space is seen when the segment to it
// is clear up to the surface tolerance (occupied voxels that close to it are its surface); a
// POI on a surface
// (in an occupied voxel, as a point taken from the scan is) when a segment from the sensor to
// the POI's voxel (to its point nearest the sensor, or along the line to the POI up to the
// voxel) meets no other occupied voxel.
//
// Direct viewpoints (one per POI): among the reachable positions that see the POI from within
// `direct_radius`, the most open one (largest clearance, so the vehicle can manoeuvre there);
// if none is that close, the nearest that sees it. Indirect
// viewpoints: clusters of reachable cells that see two or more POIs, and each cluster's hot spot
// (most POIs seen; ties to the larger clearance, then to the lower cell index).

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "scantour/core/grid2d.hpp"
#include "scantour/core/ids.hpp"
#include "scantour/core/stop_condition.hpp"
#include "scantour/core/visibility_matrix.hpp"
#include "scantour/density/navigability.hpp"
#include "scantour/visibility/occlusion.hpp"

namespace scantour::visibility {

/// How a POI looks from the sensor: the angle between the sight line and the POI's surface
/// normal, and the expected spacing of the scan's points on that surface.
struct ViewQuality {
  double incidence = -1.0;  ///< rad; negative when the POI's normal is not known
  double spacing = 0.0;     ///< m
};

/// Where the sensor sits and what it reaches, shared by the stops (ViewpointOptions) and the
/// drive (DriveObservationOptions): its height above the ground under the vehicle, its range,
/// its vertical field of view, the quality limits of an observation, and the surface tolerance
/// of its sight lines. from_scenario: the scenario's sensor.
struct SensorReach {
  double sensor_height = 1.2;
  double max_range = 30.0;
  std::optional<double> min_elevation, max_elevation;  ///< rad from horizontal
  /// Limits of a good observation, at a stop as along the drive (unset: none): the incidence
  /// (rad) and the expected point spacing (m), see quality().
  std::optional<double> max_incidence, max_point_spacing;
  double angular_resolution = 0.0035;  ///< rad between neighbouring beams
  /// m (sensor.surface_tolerance): see sight_lines; unset: one voxel edge of the map.
  std::optional<double> surface_tolerance;

  static SensorReach from_scenario(const Scenario& s);
  /// The surface tolerance on a map of voxels of edge `resolution`.
  double tolerance(double resolution) const { return surface_tolerance.value_or(resolution); }
  /// The incidence and spacing of a POI seen along `d` (sensor to POI) on a surface of unit
  /// normal `normal` (unset: incidence unknown, spacing taken at incidence 0), the sensor moving
  /// `along` m between two scan lines (0 at a stop): spacing = max(|d| angular_resolution /
  /// cos(incidence), along). The one formula of stops and drive samples.
  ViewQuality quality(const Vec3d& d, const std::optional<Vec3d>& normal, double along) const;
  /// Whether the quality is within max_incidence and max_point_spacing (those set).
  bool within_limits(const ViewQuality& q) const;
  /// Whether a limit is set (the normals and quality are needed at all).
  bool has_limits() const { return max_incidence.has_value() || max_point_spacing.has_value(); }
};

/// The normal the quality limits use for a POI: the given one made unit length, else the one
/// estimate_normal finds in the map around it (2.5 voxels), else unset.
std::optional<Vec3d> poi_normal(const density::OccupancyMap& map, const Vec3d& poi,
                                const std::optional<Vec3d>& given);

struct ViewpointOptions : SensorReach {
  /// Direct viewpoints are chosen among positions this close to their POI (m, sensor to POI).
  double direct_radius = 2.5;
  /// Test every n-th standable cell in x and y (1 = all).
  int stride = 1;
  int threads = 2;
  /// Added to the positions the messages of unobserved POIs name, so that they are in the
  /// user's (scan) frame: the local origin. The positions in UnobservedPoi stay local.
  Vec3d message_origin = Vec3d::Zero();
  /// The reachable cells: the start's component of passable cells (true, a plan's), or every
  /// passable cell (false: a tile of a larger scan, whose start may lie in another tile; which
  /// of them the vehicle reaches is the stitched tour's to find). The start is then not read.
  bool reachable_from_start = true;
  /// m: indirect viewpoints' clusters do not cross the lines of a square lattice of this size
  /// anchored at the local origin, so that each cluster, and its hot spot, depends only on the
  /// cells near it (a tile computes the untiled scan's). 0: clusters are unbounded (a plan's).
  double cluster_block = 0.0;
  /// A drive-by plan's viewpoints (observe: drive): the car need not stand to see, so a POI no
  /// standable reachable cell sees may be seen from reachable passable ground (a viewpoint there;
  /// the drive checks the footprint at it), and no POI is `no_standing_room`.
  bool drive = false;
  /// The POIs' surface normals as given (any length; unset or missing: estimated from the map,
  /// see poi_normal), in POI order; read only when a quality limit is set (has_limits).
  std::vector<std::optional<Vec3d>> normals;
  /// A time limit (or cancel) on the ray step (null: none). The POIs are then sighted in
  /// chunks; once the time the rest would take at the rate so far exceeds what `stop` leaves,
  /// compute_viewpoints fails at once (BudgetSpent, naming the time the step needs) rather than
  /// at the end. Not owned; must outlive the call.
  const StopCondition* stop = nullptr;

  static ViewpointOptions from_scenario(const Scenario& s);
  Status validate() const;
};

/// kPassBy: a place along the drive chosen for what it sees in passing (pass_by_viewpoints).
enum class ViewpointKind { kDirect, kIndirect, kPassBy };
const char* to_string(ViewpointKind k);

struct Viewpoint {
  ViewpointKind kind = ViewpointKind::kDirect;
  int cell_i = 0, cell_j = 0;
  Vec3d sensor = Vec3d::Zero();  ///< local frame
  float clearance = 0.0f;
  std::vector<PoiId> sees;  ///< sorted
  PoiId for_poi;            ///< direct viewpoints: the POI it was chosen for
  int cluster = -1;         ///< indirect viewpoints: its cluster
};

/// Why a POI is seen from no reachable position. Exactly one, tested in this order:
/// - kInsideObstacle: the POI is enclosed: its voxel and its six face neighbours are occupied,
///   so a sight line could only reach the voxel through an edge or a corner (grazing).
/// - kNotReachable: some standable position in range sees it, but none the vehicle can reach
///   from the start (another component of the grid); or standable positions lie in range (none
///   seeing it) and none of them is reachable. The message names the nearest reachable one.
/// - kNoStandingRoom (not in drive mode, ViewpointOptions::drive, where such a POI is
///   occluded or seen): ground the vehicle can reach lies within range, but none of it is
///   standable (the vehicle fits there in no heading with the clearance `stand_radius`).
/// - kOutOfRange: no standable position lies within the sensor's range (and field of view),
///   and no reachable ground either; the message names the nearest reachable position.
/// - kOccluded: reachable standable positions lie within range, and every sight line from them
///   meets an occupied voxel; the message names the first one met from the nearest position.
enum class Unobservable { kInsideObstacle, kOutOfRange, kNotReachable, kOccluded, kNoStandingRoom };
const char* to_string(Unobservable r);

struct UnobservedPoi {
  PoiId poi;
  Unobservable reason;
  std::string message;
  /// Where one exists, the position (local frame, the sensor's) nearest the POI that would see
  /// it (not_reachable: the nearest unreachable one that sees it) or that is nearest
  /// (out_of_range: the nearest standable position; no_standing_room: the nearest reachable
  /// ground in range; occluded: the nearest reachable one in range, whose sight line
  /// `blocked_at` blocks).
  std::optional<Vec3d> nearest_position;
  /// occluded: the first occupied voxel on the sight line from `nearest_position` (its centre).
  std::optional<Vec3d> blocked_at;
  /// inside_obstacle and occluded: the centre of the nearest voxel within 1 m (2 voxels at
  /// least) that a reachable standable position sees (one of the 128 nearest the POI, checked
  /// by the same rule): where the POI could be moved to be observed. Unset: none found.
  std::optional<Vec3d> nudge_to;
};

/// The segments a POI is judged by from a sensor at `eye` (see the file comment), for a map of
/// voxels of edge `resolution`; the POI is seen when one of them is clear.
/// - POI voxel free (`poi_voxel_occupied` false): one segment, eye to POI.
/// - POI voxel occupied: (1) eye to the point of that voxel nearest the eye, and (2) eye
///   towards the POI up to where that line enters the POI's voxel; both stopped 1/64 of a
///   voxel short, so that they end outside the POI's own voxel and meet only the voxels in
///   front of it, on the side facing the eye. (1) reaches a surface voxel seen at a grazing
///   angle, where (2) would cross the surface's neighbouring voxel; (2) is the line to the POI
///   itself. The eye inside the POI's voxel: one zero-length segment at the eye.
/// Returns the number of segments written to `out` (1 or 2).
/// - The surface tolerance (m, SensorReach::tolerance) goes with the segment of a POI in a free
///   voxel (Segment::tolerance): occupied voxels closer than it to the POI do not block it, so
///   that a sight line which reaches the surface the POI stands in front of (a facade POI 0.1 m
///   off a wall at 0.5 m voxels, whose line clips the wall's voxel beside the POI's) sees it.
///   A POI in an occupied voxel already is on its surface: its segments carry none.
int sight_lines(const Vec3d& eye, const Vec3d& poi, double resolution, bool poi_voxel_occupied,
                double surface_tolerance, Segment out[2]);
/// The first of sight_lines' segments.
Segment sight_line(const Vec3d& eye, const Vec3d& poi, double resolution, bool poi_voxel_occupied,
                   double surface_tolerance = 0.0);

/// True when the POI's voxel and its six face neighbours are occupied.
bool poi_enclosed(const density::OccupancyMap& map, const Vec3d& poi);

struct ViewpointSet {
  std::vector<Viewpoint> viewpoints;  ///< direct ones first (in POI order), then indirect ones
  VisibilityMatrix matrix;            ///< rows = viewpoints, columns = POIs
  std::vector<UnobservedPoi> unobserved;
  Grid2D<std::uint16_t> seen_count;  ///< POIs seen from each standable reachable cell
  /// Cells of the grid (indices, sorted, unique) in the start's component that the vehicle
  /// cannot drive into: the poses the shut-in check's exhausted searches reached
  /// (planner::drop_shut_in; map.png shades them). Empty when nothing was shut in.
  std::vector<std::uint32_t> pocket_cells;
  int num_clusters = 0;
  std::size_t rays_cast = 0;
  double ray_seconds = 0.0;  ///< wall time spent casting rays
};

/// `pois` and `start` in the local frame. Fails (Status) when the start is not on passable
/// ground; a POI that cannot be observed is reported in `unobserved`, not as a failure.
Result<ViewpointSet> compute_viewpoints(const density::NavigabilityGrid& grid,
                                        const density::OccupancyMap& map,
                                        const OcclusionQuery& occlusion,
                                        std::span<const Vec3d> pois, const Vec2d& start,
                                        const ViewpointOptions& options);

}  // namespace scantour::visibility
