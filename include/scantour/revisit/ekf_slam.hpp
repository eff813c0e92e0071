#pragma once
// Landmark EKF-SLAM in the plane, and the small world it runs in: point landmarks on a jittered
// grid, a differential-drive (unicycle) robot steered through waypoints, a 360-degree
// range-bearing sensor with a maximum range, noisy odometry (speed and turn rate) and noisy
// measurements. The filter associates by Mahalanobis gating (or by the true identity, when the
// known-association switch is on) and updates in Joseph form.
//
// State: [x, y, yaw, l1x, l1y, l2x, l2y, ...]; yaw 0 = +x, counter-clockwise; metres, radians.
// Every noise value and its reason is in docs/revisit.md.

#include <Eigen/Core>
#include <cstdint>
#include <utility>
#include <vector>

#include "scantour/core/random.hpp"
#include "scantour/core/status.hpp"

namespace scantour::revisit {

struct WorldOptions {
  double half_size = 25.0;  ///< landmarks fill [-half_size, half_size]^2
  double spacing = 5.0;     ///< grid pitch, m
  double jitter = 1.2;      ///< each landmark moves uniformly by up to +-jitter in x and y, m
  std::uint64_t seed = 7;   ///< the world's own seed (the same world for every SLAM state)
  Status validate() const;
};

struct World {
  std::vector<Eigen::Vector2d> landmarks;  ///< true positions
};
Result<World> make_world(const WorldOptions& options);

struct SlamConfig {
  /// s per control step (Bailey's simulator: 0.025 s; the paper's 3972 steps for 98 m at 1 m/s).
  double dt = 0.025;
  /// The sensor reads after every observe_every-th control step (Bailey: 8, so every 0.2 s),
  /// counted over the whole simulation, and once at t = 0 when observe_at_start is set.
  int observe_every = 8;
  bool observe_at_start = true;
  double speed = 1.0;            ///< m/s when driving straight
  double max_turn_rate = 1.0;    ///< rad/s
  double max_range = 7.0;        ///< sensor range, m (360-degree field of view)
  double min_range = 1.0;        ///< no returns closer than this, m (see docs/revisit.md)
  double sigma_speed = 0.14;     ///< odometry speed noise, m/s (std. dev. per control step)
  double sigma_turn = 0.013;     ///< odometry turn-rate noise, rad/s (std. dev. per control step)
  double sigma_range = 0.3;      ///< range noise, m
  double sigma_bearing = 0.06;   ///< bearing noise, rad
  double gate_associate = 16.0;  ///< associate when the smallest NIS is below this (see docs)
  double gate_new = 25.0;        ///< new landmark when every NIS is above this
  /// The filter's odometry noise is the true noise times this (stabilising noise against the
  /// linearisation overconfidence of EKF-SLAM; 1 = the true noise). See docs/revisit.md.
  double filter_noise_scale = 1.5;
  /// Gauss-Newton iterations of each observation's update (1 = the plain EKF; more = the
  /// iterated EKF, relinearising the range-bearing model at the updated robot and landmark).
  int update_iterations = 5;
  bool known_association = false;
  Status validate() const;
};

struct Observation {
  double range = 0.0, bearing = 0.0;  ///< bearing relative to the robot's heading
  int truth = -1;                     ///< index of the true landmark (simulation only)
};

struct UpdateStats {
  int associated = 0, added = 0, rejected = 0;
};

class EkfSlam {
 public:
  EkfSlam() = default;
  EkfSlam(const SlamConfig& config, const Eigen::Vector3d& pose, const Eigen::Matrix3d& pose_cov);

  /// Unicycle prediction with the measured speed and turn rate over dt.
  void predict(double speed, double turn_rate, double dt);
  /// Sequential updates, one observation at a time. With allow_new off, observations that would
  /// start a landmark are dropped (counted as rejected).
  UpdateStats update(const std::vector<Observation>& obs, bool allow_new);

  int num_landmarks() const { return static_cast<int>(truth_.size()); }
  int dim() const { return static_cast<int>(x_.size()); }
  Eigen::Vector3d pose() const { return x_.head<3>(); }
  Eigen::Matrix3d pose_cov() const { return P_.topLeftCorner<3, 3>(); }
  Eigen::Vector2d landmark(int k) const { return x_.segment<2>(3 + 2 * k); }
  Eigen::Matrix2d landmark_cov(int k) const { return P_.block<2, 2>(3 + 2 * k, 3 + 2 * k); }
  double landmark_trace(int k) const { return P_(3 + 2 * k, 3 + 2 * k) + P_(4 + 2 * k, 4 + 2 * k); }
  /// The true landmark whose observation started landmark k (for NEES in simulation).
  int landmark_truth(int k) const { return truth_[static_cast<std::size_t>(k)]; }
  const Eigen::VectorXd& state() const { return x_; }
  const Eigen::MatrixXd& cov() const { return P_; }
  /// Smallest eigenvalue of the whole covariance (O(n^3): for checkpoints only).
  double min_eigenvalue() const;
  /// Largest |P - P^T| entry.
  double max_asymmetry() const;
  const SlamConfig& config() const { return cfg_; }
  /// A copy with the same state, covariance and landmarks and another configuration (for
  /// what-if costs; the configuration is not validated here).
  EkfSlam reconfigured(const SlamConfig& config) const {
    EkfSlam f = *this;
    f.cfg_ = config;
    return f;
  }

 private:
  void joseph_update(int k, const Eigen::Vector2d& z);
  void add_landmark(const Observation& o);
  /// The landmark with the smallest NIS for measurement z, and that NIS (-1, inf if none).
  std::pair<int, double> nearest(const Eigen::Vector2d& z) const;

  SlamConfig cfg_;
  Eigen::VectorXd x_;
  Eigen::MatrixXd P_;
  std::vector<int> truth_;
  std::vector<int> by_truth_;  ///< truth index -> landmark, -1 (known association)
};

/// How much of a landmark covariance is a rigid motion of the whole map. With N landmarks at
/// means m_k and centroid c, the three rigid-motion directions of the 2N landmark coordinates are
/// t_x = (1, 0, 1, 0, ...), t_y = (0, 1, 0, 1, ...) and the rotation about the centroid
/// u = (-(m_1y - c_y), m_1x - c_x, ...); they are mutually orthogonal and span the same space as
/// the rotation about the origin with the two translations. Each share is the trace of the
/// covariance projected onto its directions, over trace(P): translation = (sum of all xx
/// entries + sum of all yy entries) / (N trace P), rotation = u'Pu / (|u|^2 trace P), and rigid
/// = their sum = trace(Pi P) / trace(P) with Pi the projector onto the three directions. An
/// independent isotropic covariance gives 3 / (2N); a pure rigid motion gives 1. O(N^2).
struct RigidShare {
  double trace = 0.0;        ///< trace of the landmark covariance (the trace sum), m^2
  double translation = 0.0;  ///< share of the trace that is a translation of the whole map
  double rotation = 0.0;     ///< share that is a rotation of the whole map about its centroid
  double rigid = 0.0;        ///< translation + rotation
};
/// P: the joint 2N x 2N covariance of the landmarks, in the order of `means`. All zero for N = 0
/// or trace 0; rotation 0 when every mean sits at the centroid.
RigidShare rigid_motion_share(const Eigen::MatrixXd& P, const std::vector<Eigen::Vector2d>& means);
/// The same for the filter's landmarks 0..count-1 at their current means.
RigidShare rigid_motion_share(const EkfSlam& f, int count);

/// Unicycle step (the same model in truth and in the filter).
Eigen::Vector3d unicycle(const Eigen::Vector3d& pose, double speed, double turn_rate, double dt);

/// One step of the recorded series.
struct StepRecord {
  int step = 0;
  double max_trace = 0.0;          ///< largest landmark trace among all registered landmarks
  double planned_trace_sum = 0.0;  ///< trace sum of the first `tracked` landmarks
  double robot_trace = 0.0;        ///< trace of the robot's 3x3 pose covariance
  int landmarks = 0;
};

/// The truth, the filter and the noise source, stepped together. Copyable: a copy is a branch
/// of the same simulation (reseed it for independent noise).
class Simulation {
 public:
  Simulation(const World& world, const SlamConfig& config, std::uint64_t noise_seed);

  /// Drives through `waypoints` (steered on the true pose: turn in place when the heading error
  /// exceeds 0.5 rad, else drive at the set speed while turning), predicting every control step
  /// and updating after every observe_every-th one (and at t = 0, before the first step, when
  /// observe_at_start is set). Records each step (and the t = 0 observation, as step 0) when
  /// `record` is given; `tracked` landmarks enter the trace sum.
  void drive(const std::vector<Eigen::Vector2d>& waypoints, bool allow_new, int tracked,
             std::vector<StepRecord>* record);
  void reseed(std::uint64_t seed) { rng_ = Rng(seed); }

  const EkfSlam& filter() const { return ekf_; }
  const Eigen::Vector3d& true_pose() const { return truth_; }
  const World& world() const { return *world_; }
  int steps() const { return steps_; }
  double distance() const { return distance_; }
  /// True positions after every step (the first entry is the initial pose).
  const std::vector<Eigen::Vector2d>& trajectory() const { return trajectory_; }
  UpdateStats totals() const { return totals_; }
  StepRecord snapshot(int tracked) const;

 private:
  std::vector<Observation> sense();

  const World* world_;
  SlamConfig cfg_;
  Rng rng_;
  EkfSlam ekf_;
  Eigen::Vector3d truth_ = Eigen::Vector3d::Zero();
  void observe(bool allow_new);

  int steps_ = 0;
  bool observed_at_start_ = false;
  double distance_ = 0.0;
  std::vector<Eigen::Vector2d> trajectory_;
  UpdateStats totals_;
};

/// NEES of the robot pose (3 dof).
double robot_nees(const EkfSlam& f, const Eigen::Vector3d& truth);
/// Joint NEES of landmarks 0..count-1 against their true positions (2 count dof).
double landmark_nees(const EkfSlam& f, const World& w, int count);

/// Chi-square quantile (Wilson-Hilferty; within 1e-3 relative for dof >= 3).
double chi2_quantile(double p, double dof);

}  // namespace scantour::revisit
