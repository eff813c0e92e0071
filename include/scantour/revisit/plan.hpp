#pragma once
// Planning a revisit: the revisit positions of Ryu (2019), Algorithm 1, on the VLU map, and the
// covariance cost matrix of its Section 3.2 (each leg simulated with the robot starting from
// zero covariance and the landmarks as registered at planning time).

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "scantour/core/status.hpp"
#include "scantour/revisit/ekf_slam.hpp"
#include "scantour/revisit/vlu.hpp"

namespace scantour::revisit {

struct RevisitSelection {
  std::vector<int> landmarks;              ///< selected landmarks (Eq. 5), in state order
  std::vector<std::pair<int, int>> cells;  ///< the cell chosen for each selected landmark
  std::vector<Eigen::Vector2d> positions;  ///< its centre
  double mean_trace = 0.0;                 ///< the threshold of Eq. 5
  std::vector<int> without_cell;           ///< selected landmarks that got no free cell
};

/// Algorithm 1: select the landmarks with trace(P_k) below the mean trace (Eq. 5, strict); in
/// state order, give each the highest-VLU cell whose centre is strictly within max_range of the
/// landmark's mean (Eq. 2) and not already chosen (ties: the lowest cell index). Cells are those
/// of the map; a landmark with no free visible cell is listed in without_cell.
Result<RevisitSelection> select_revisit_positions(const VluMap& map,
                                                  const std::vector<LandmarkEstimate>& lms,
                                                  double max_range);

/// The landmarks of a filter as VLU inputs (means and 2x2 marginal covariances).
std::vector<LandmarkEstimate> landmark_estimates(const EkfSlam& f);

struct CostMatrixOptions {
  /// Landmarks farther than max_range + margin from a leg are left out of its simulation (their
  /// block cannot reach the robot's marginal), m.
  double margin = 0.5;
  int threads = 2;  ///< legs in parallel; the matrix does not depend on it
  Status validate() const;
};

/// The covariance trace of the robot after driving the straight leg a -> b at the filter's
/// control step (speed * dt, every step shortened alike so the leg ends at b), heading along
/// the leg, predicting every control step with the filter's process noise (the true odometry
/// noise times filter_noise_scale, as EkfSlam::predict) and, after every observe_every-th step
/// counted from a, updating (covariance only, no noise) from every landmark whose planning-time
/// mean lies between min_range and max_range of the nominal position; the robot starts with
/// zero covariance and no cross terms. O(steps + readings m^2) for m nearby landmarks.
double leg_cost(const EkfSlam& planning, const std::vector<int>& nearby, const Eigen::Vector2d& a,
                const Eigen::Vector2d& b);

/// c[i][j] = leg_cost(nodes[i] -> nodes[j]); the diagonal is 0. Node 0 is usually the start.
Result<std::vector<std::vector<double>>> covariance_cost_matrix(
    const EkfSlam& planning, const std::vector<Eigen::Vector2d>& nodes,
    const CostMatrixOptions& options);

/// Euclidean distances between nodes (the control ordering and the paper's Fig. 7a).
std::vector<std::vector<double>> euclidean_matrix(const std::vector<Eigen::Vector2d>& nodes);

/// The backtracking stops: the stored trajectory walked back from its end to its start, a stop
/// every `spacing` metres of path (and the start itself last).
std::vector<Eigen::Vector2d> backtrack_stops(const std::vector<Eigen::Vector2d>& trajectory,
                                             double spacing);

}  // namespace scantour::revisit
