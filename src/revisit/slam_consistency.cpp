// Consistency of the filter: NEES of the robot and of the landmarks against the truth, the
// chi-square quantiles for their bounds, and the rigid-motion share of the landmark covariance.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "scantour/revisit/ekf_slam.hpp"
#include "slam_detail.hpp"

namespace scantour::revisit {

RigidShare rigid_motion_share(const Eigen::MatrixXd& P, const std::vector<Eigen::Vector2d>& m) {
  RigidShare r;
  const Eigen::Index N = static_cast<Eigen::Index>(m.size());
  if (N == 0 || P.rows() != 2 * N || P.cols() != 2 * N) return r;
  r.trace = P.trace();
  if (!(r.trace > 0.0)) return r;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& p : m) c += p / static_cast<double>(N);
  Eigen::VectorXd u(2 * N);
  for (Eigen::Index k = 0; k < N; ++k) {
    const Eigen::Vector2d d = m[static_cast<std::size_t>(k)] - c;
    u(2 * k) = -d.y();
    u(2 * k + 1) = d.x();
  }
  double sxx = 0.0, syy = 0.0;
  for (Eigen::Index i = 0; i < N; ++i)
    for (Eigen::Index j = 0; j < N; ++j) {
      sxx += P(2 * i, 2 * j);
      syy += P(2 * i + 1, 2 * j + 1);
    }
  r.translation = (sxx + syy) / (static_cast<double>(N) * r.trace);
  const double uu = u.squaredNorm();
  if (uu > 1e-18 * static_cast<double>(N)) r.rotation = u.dot(P * u) / (uu * r.trace);
  r.rigid = r.translation + r.rotation;
  return r;
}

RigidShare rigid_motion_share(const EkfSlam& f, int count) {
  count = std::clamp(count, 0, f.num_landmarks());
  std::vector<Eigen::Vector2d> means;
  for (int k = 0; k < count; ++k) means.push_back(f.landmark(k));
  return rigid_motion_share(f.cov().block(3, 3, 2 * count, 2 * count), means);
}

double robot_nees(const EkfSlam& f, const Eigen::Vector3d& truth) {
  Eigen::Vector3d e = truth - f.pose();
  e(2) = detail::wrap_angle_shifted(e(2));
  return e.dot(f.pose_cov().ldlt().solve(e));
}

double landmark_nees(const EkfSlam& f, const World& w, int count) {
  if (count <= 0) return 0.0;
  const Eigen::Index m = 2 * count;
  Eigen::VectorXd e(m);
  for (int k = 0; k < count; ++k)
    e.segment<2>(2 * k) =
        w.landmarks[static_cast<std::size_t>(f.landmark_truth(k))] - f.landmark(k);
  const Eigen::MatrixXd P = f.cov().block(3, 3, m, m);
  return e.dot(P.ldlt().solve(e));
}

double chi2_quantile(double p, double dof) {
  // Wilson-Hilferty on the standard normal quantile.
  const double z = detail::normal_quantile(p);
  const double a = 2.0 / (9.0 * dof);
  const double t = 1.0 - a + z * std::sqrt(a);
  return dof * t * t * t;
}

}  // namespace scantour::revisit
