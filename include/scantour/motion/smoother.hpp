#pragma once
// Smoothing of a car-like drive after the hybrid A*: the search's poses lie on a lattice of
// heading bins and motion primitives, which leaves S-bends on straight stretches. The smoother
// moves poses towards the straight line through their neighbours (the discrete smoothness term
// of Dolgov et al. 2010, minimised by local steps), from coarse to fine: a window of 2h - 1
// poses moves as a tent towards the midpoint of the poses h either side of its centre, for
// h = 16, 8, 4, 2, 1 (long bends go at the coarse levels, short ones at the fine). A move is kept
// only if, for every pose and segment it touches:
//   - the footprint is collision-free at the pose and halfway to each neighbour,
//   - the discrete curvature |heading change| / chord stays within 1.02 / turning radius (or
//     within what it was before, where sampling already made it larger),
//   - the pose is no nearer to obstacles than before where it was near them (clearance as
//     interpolated_clearance() measures it): its clearance stays at least min(its original
//     clearance, max(the gear stretch's smallest original clearance, `comfort_clearance`)), so
//     the stretch's closest approach never gets closer,
//   - it stays within `max_shift` of its original position,
// and the summed heading change over the touched segments does not grow. Every kept move keeps
// the rules, so the result does (the search's own poses do). The ends of the drive, each cusp
// (gear change) and the poses next to them do not move, so the start pose, the arrival heading
// and every reversal stay as planned. Headings of moved poses follow the tangent (turned by pi
// on reverse stretches). With vehicle.max_reverse set, a reverse stretch that the smoothing made
// longer than the limit (and than it was planned) gets its planned poses back, so the smoothed
// drive keeps the limit wherever the search's did.
//
// Time: O(levels x rounds x poses x h) footprint checks at most (passes end once nothing
// moves); memory: O(poses).

#include <cstddef>
#include <vector>

#include "scantour/core/arc_planner.hpp"
#include "scantour/core/status.hpp"
#include "scantour/motion/vehicle.hpp"

namespace scantour::motion {

struct SmootherOptions {
  bool enabled = true;
  int rounds = 20;  ///< passes per window size (each ends early once nothing moves)
  /// m: a move shorter than this is not tried (a pass with none left ends the window size).
  double min_step = 0.001;
  double smooth_step = 0.5;  ///< in (0, 1]: the share of the way to the neighbours' midpoint
  double pull_back = 0.0;    ///< in [0, 0.5): the share of the way back to the search's pose
  double max_shift = 1.0;    ///< m a pose may move from where the search put it
  /// m: where a pose has at least this much clearance, it may come nearer to obstacles as long
  /// as it keeps this much (and the stretch's smallest original clearance).
  double comfort_clearance = 1.0;
  Status validate() const;
};

struct SmoothingStats {
  std::size_t poses = 0, moved = 0;
  double length_before = 0.0, length_after = 0.0;  ///< m
  /// Sum of |heading change| between consecutive poses (rad).
  double heading_change_before = 0.0, heading_change_after = 0.0;
  /// The largest discrete curvature over the path (1/m) and the smallest clearance of a pose (m).
  double max_curvature_before = 0.0, max_curvature_after = 0.0;
  double min_clearance_before = 0.0, min_clearance_after = 0.0;
  SmoothingStats& operator+=(const SmoothingStats& o);
};

/// Smooths `path` in place (see the file comment); the turning radius is the vehicle's.
SmoothingStats smooth_path(std::vector<PathPose>& path, const FootprintChecker& checker,
                           const SmootherOptions& options = {});

/// The clearance (m) at a point as the smoother measures it: bilinear between the clearances of
/// the four nearest cell centres (0 at cells that are not free), -1 on a cell that is not free.
/// Unlike FootprintChecker::clearance_at it grows smoothly towards the middle of a street.
double interpolated_clearance(const density::NavigabilityGrid& grid, double x, double y);

/// Summed |heading change|, length and largest discrete curvature of a path (the measures the
/// smoother reports).
double heading_change(const std::vector<PathPose>& path);
double path_length(const std::vector<PathPose>& path);
double max_curvature(const std::vector<PathPose>& path);

}  // namespace scantour::motion
