// The EKF-SLAM filter: its configuration, the unicycle model, prediction, the (iterated) Joseph
// update, landmark initialisation and data association. The simulated world and drive are in
// slam_world.cpp, NEES and the covariance-shape checks in slam_consistency.cpp.
#include "scantour/revisit/ekf_slam.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "slam_detail.hpp"

namespace scantour::revisit {

Status SlamConfig::validate() const {
  for (auto [n, v] : {std::pair{"dt", dt},
                      {"speed", speed},
                      {"max_turn_rate", max_turn_rate},
                      {"max_range", max_range},
                      {"min_range", min_range},
                      {"sigma_speed", sigma_speed},
                      {"sigma_turn", sigma_turn},
                      {"sigma_range", sigma_range},
                      {"sigma_bearing", sigma_bearing},
                      {"gate_associate", gate_associate},
                      {"gate_new", gate_new},
                      {"filter_noise_scale", filter_noise_scale}})
    if (Status s = detail::positive_finite("SLAM config", n, v); !s.ok()) return s;
  if (observe_every < 1 || observe_every > 100000)
    return Status::Invalid("SLAM config: observe_every = " + std::to_string(observe_every) +
                           " must be in [1, 100000]");
  if (update_iterations < 1 || update_iterations > 100)
    return Status::Invalid("SLAM config: update_iterations = " + std::to_string(update_iterations) +
                           " must be in [1, 100]");
  if (min_range >= max_range)
    return Status::Invalid("SLAM config: min_range = " + std::to_string(min_range) +
                           " must be below max_range = " + std::to_string(max_range));
  if (gate_new < gate_associate)
    return Status::Invalid("SLAM config: gate_new = " + std::to_string(gate_new) +
                           " must not be below gate_associate = " + std::to_string(gate_associate));
  return Status::Ok();
}

Eigen::Vector3d unicycle(const Eigen::Vector3d& p, double v, double w, double dt) {
  return {p.x() + v * dt * std::cos(p.z()), p.y() + v * dt * std::sin(p.z()),
          detail::wrap_angle_shifted(p.z() + w * dt)};
}

EkfSlam::EkfSlam(const SlamConfig& config, const Eigen::Vector3d& pose,
                 const Eigen::Matrix3d& pose_cov)
    : cfg_(config), x_(pose), P_(pose_cov) {}

void EkfSlam::predict(double v, double w, double dt) {
  const double th = x_(2);
  const double c = std::cos(th), s = std::sin(th);
  const Eigen::Vector3d next = unicycle(x_.head<3>(), v, w, dt);
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F(0, 2) = -v * dt * s;
  F(1, 2) = v * dt * c;
  Eigen::Matrix<double, 3, 2> G;
  G << dt * c, 0.0, dt * s, 0.0, 0.0, dt;
  Eigen::Matrix2d U = Eigen::Matrix2d::Zero();
  const double k2 = cfg_.filter_noise_scale * cfg_.filter_noise_scale;
  U(0, 0) = k2 * cfg_.sigma_speed * cfg_.sigma_speed;
  U(1, 1) = k2 * cfg_.sigma_turn * cfg_.sigma_turn;
  x_.head<3>() = next;
  const Eigen::Index n = x_.size();
  const Eigen::Matrix3d Prr = P_.topLeftCorner<3, 3>();
  P_.topLeftCorner<3, 3>() = F * Prr * F.transpose() + G * U * G.transpose();
  if (n > 3) {
    const Eigen::MatrixXd Prl = F * P_.topRightCorner(3, n - 3);
    P_.topRightCorner(3, n - 3) = Prl;
    P_.bottomLeftCorner(n - 3, 3) = Prl.transpose();
  }
}

void EkfSlam::joseph_update(int k, const Eigen::Vector2d& z) {
  const Eigen::Index n = x_.size();
  const Eigen::Index li = 3 + 2 * k;
  Eigen::Matrix2d R = Eigen::Matrix2d::Zero();
  R(0, 0) = cfg_.sigma_range * cfg_.sigma_range;
  R(1, 1) = cfg_.sigma_bearing * cfg_.sigma_bearing;
  // The robot and landmark k are all that the range-bearing model sees: y = [x, y, yaw, lx, ly].
  using Vec5 = Eigen::Matrix<double, 5, 1>;
  using Mat25 = Eigen::Matrix<double, 2, 5>;
  using Mat5 = Eigen::Matrix<double, 5, 5>;
  Vec5 y0;
  y0 << x_.head<3>(), x_.segment<2>(li);
  // h(y) and its Jacobian; the innovation z - h(y) with the bearing wrapped.
  const auto linearise = [&z](const Vec5& y, Mat25* H) {
    const double dx = y(3) - y(0), dy = y(4) - y(1);
    const double q = dx * dx + dy * dy, r = std::sqrt(q);
    *H << -dx / r, -dy / r, 0.0, dx / r, dy / r, dy / q, -dx / q, -1.0, -dy / q, dx / q;
    return Eigen::Vector2d(z(0) - r,
                           detail::wrap_angle_shifted(z(1) - (std::atan2(dy, dx) - y(2))));
  };
  const auto minus = [](const Vec5& a, const Vec5& b) {  // a - b, yaw wrapped
    Vec5 d = a - b;
    d(2) = detail::wrap_angle_shifted(d(2));
    return d;
  };
  // The linearised innovation at y: z - h(y) - H (y0 - y).
  const auto innovation = [&](const Vec5& y, Mat25* H) {
    const Eigen::Vector2d nu = linearise(y, H);
    return Eigen::Vector2d(nu - *H * minus(y0, y));
  };
  Mat25 H;
  Vec5 y = y0;
  if (cfg_.update_iterations > 1) {
    // The iterated EKF: Gauss-Newton on J(y) = |y - y0|^2_{P5^-1} + |z - h(y)|^2_{R^-1} in the
    // five coordinates (the rest of the state follows linearly), with step halving so that J
    // never grows. The final update below relinearises at the last iterate.
    Mat5 P5;
    P5 << P_.topLeftCorner<3, 3>(), P_.block<3, 2>(0, li), P_.block<2, 3>(li, 0),
        P_.block<2, 2>(li, li);
    const Eigen::LDLT<Mat5> P5f(P5);
    const Eigen::Matrix2d Rinv = R.inverse();
    const auto J = [&](const Vec5& v) {
      Mat25 Hv;
      const Eigen::Vector2d nu = linearise(v, &Hv);
      const Vec5 d = minus(v, y0);
      return d.dot(P5f.solve(d)) + nu.dot(Rinv * nu);
    };
    double Jy = J(y);
    for (int it = 1; it < cfg_.update_iterations; ++it) {
      const Eigen::Vector2d nu = innovation(y, &H);
      const Eigen::Matrix2d S = H * P5 * H.transpose() + R;
      const Vec5 step = minus(y0 + P5 * H.transpose() * S.ldlt().solve(nu), y);
      double alpha = 1.0, Jn = J(y + step);
      while (Jn > Jy && alpha > 1.0 / 64.0) {
        alpha *= 0.5;
        Jn = J(y + alpha * step);
      }
      if (Jn > Jy) break;
      y += alpha * step;
      y(2) = detail::wrap_angle_shifted(y(2));
      const bool converged = Jy - Jn <= 1e-12 * (1.0 + Jy);
      Jy = Jn;
      if (converged) break;
    }
  }
  const Eigen::Vector2d nu = innovation(y, &H);
  const Eigen::Matrix<double, 2, 3> Hr = H.leftCols<3>();
  const Eigen::Matrix2d Hl = H.rightCols<2>();
  // PHt = P H^T, using the sparsity of H (only the robot and landmark k columns).
  Eigen::MatrixXd PHt = P_.leftCols<3>() * Hr.transpose();
  PHt.noalias() += P_.middleCols(li, 2) * Hl.transpose();
  const Eigen::Matrix2d S = Hr * PHt.topRows<3>() + Hl * PHt.middleRows(li, 2) + R;
  const Eigen::MatrixXd K = PHt * S.inverse();
  x_.noalias() += K * nu;
  x_(2) = detail::wrap_angle_shifted(x_(2));
  // Joseph form: P+ = (I - K H) P (I - K H)^T + K R K^T, applied as
  // A = P - K (H P); P+ = A - (A H^T) K^T + K R K^T.
  P_.noalias() -= K * PHt.transpose();  // A (H P = PHt^T since P is symmetric)
  Eigen::MatrixXd AHt = P_.leftCols<3>() * Hr.transpose();
  AHt.noalias() += P_.middleCols(li, 2) * Hl.transpose();
  P_.noalias() -= AHt * K.transpose();
  P_.noalias() += (K * R) * K.transpose();
  // Remove round-off asymmetry.
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i + 1; j < n; ++j) {
      const double m = 0.5 * (P_(i, j) + P_(j, i));
      P_(i, j) = m;
      P_(j, i) = m;
    }
}

void EkfSlam::add_landmark(const Observation& o) {
  const Eigen::Index n = x_.size();
  const double a = detail::wrap_angle_shifted(o.bearing + x_(2));
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix<double, 2, 3> Gx;
  Gx << 1.0, 0.0, -o.range * s, 0.0, 1.0, o.range * c;
  Eigen::Matrix2d Gz;
  Gz << c, -o.range * s, s, o.range * c;
  Eigen::Matrix2d R = Eigen::Matrix2d::Zero();
  R(0, 0) = cfg_.sigma_range * cfg_.sigma_range;
  R(1, 1) = cfg_.sigma_bearing * cfg_.sigma_bearing;
  x_.conservativeResize(n + 2);
  x_(n) = x_(0) + o.range * c;
  x_(n + 1) = x_(1) + o.range * s;
  P_.conservativeResize(n + 2, n + 2);
  const Eigen::MatrixXd row = Gx * P_.topLeftCorner(3, n);  // 2 x n
  P_.block(n, 0, 2, n) = row;
  P_.block(0, n, n, 2) = row.transpose();
  P_.block<2, 2>(n, n) = Gx * P_.topLeftCorner<3, 3>() * Gx.transpose() + Gz * R * Gz.transpose();
  truth_.push_back(o.truth);
  if (o.truth >= 0) {
    if (by_truth_.size() <= static_cast<std::size_t>(o.truth))
      by_truth_.resize(static_cast<std::size_t>(o.truth) + 1, -1);
    if (by_truth_[static_cast<std::size_t>(o.truth)] < 0)
      by_truth_[static_cast<std::size_t>(o.truth)] = num_landmarks() - 1;
  }
}

std::pair<int, double> EkfSlam::nearest(const Eigen::Vector2d& z) const {
  Eigen::Matrix2d R = Eigen::Matrix2d::Zero();
  R(0, 0) = cfg_.sigma_range * cfg_.sigma_range;
  R(1, 1) = cfg_.sigma_bearing * cfg_.sigma_bearing;
  double best = std::numeric_limits<double>::infinity();
  int best_k = -1;
  const double reach = cfg_.max_range + 3.0;
  for (int k = 0; k < num_landmarks(); ++k) {
    const Eigen::Index li = 3 + 2 * k;
    const double dx = x_(li) - x_(0), dy = x_(li + 1) - x_(1);
    const double q = dx * dx + dy * dy;
    if (q > reach * reach || q < 1e-12) continue;
    const double r = std::sqrt(q);
    Eigen::Matrix<double, 2, 5> H;
    H << -dx / r, -dy / r, 0.0, dx / r, dy / r, dy / q, -dx / q, -1.0, -dy / q, dx / q;
    Eigen::Matrix<double, 5, 5> Pl;
    Pl.topLeftCorner<3, 3>() = P_.topLeftCorner<3, 3>();
    Pl.topRightCorner<3, 2>() = P_.block<3, 2>(0, li);
    Pl.bottomLeftCorner<2, 3>() = P_.block<2, 3>(li, 0);
    Pl.bottomRightCorner<2, 2>() = P_.block<2, 2>(li, li);
    const Eigen::Matrix2d S = H * Pl * H.transpose() + R;
    const Eigen::Vector2d nu(z(0) - r,
                             detail::wrap_angle_shifted(z(1) - (std::atan2(dy, dx) - x_(2))));
    const double d2 = nu.dot(S.ldlt().solve(nu));
    if (d2 < best) best = d2, best_k = k;
  }
  return {best_k, best};
}

UpdateStats EkfSlam::update(const std::vector<Observation>& obs, bool allow_new) {
  UpdateStats st;
  if (cfg_.known_association) {
    for (const Observation& o : obs) {
      const int k = (o.truth >= 0 && static_cast<std::size_t>(o.truth) < by_truth_.size())
                        ? by_truth_[static_cast<std::size_t>(o.truth)]
                        : -1;
      if (k >= 0) {
        joseph_update(k, Eigen::Vector2d(o.range, o.bearing));
        ++st.associated;
      } else if (allow_new) {
        add_landmark(o);
        ++st.added;
      } else {
        ++st.rejected;
      }
    }
    return st;
  }
  // Mahalanobis gating in rounds: each round associates every remaining observation whose
  // smallest NIS is below gate_associate (updating at once, so later NIS see the corrected
  // state); observations left when a round associates nothing start a landmark when every NIS
  // exceeds gate_new, and are dropped otherwise. Rounds matter: after the first updates correct
  // the robot pose, an observation first outside the gate often falls inside it.
  std::vector<std::size_t> pending;
  for (std::size_t i = 0; i < obs.size(); ++i) pending.push_back(i);
  std::vector<double> best_nis(obs.size());
  for (;;) {
    std::vector<std::size_t> left;
    bool any = false;
    for (std::size_t i : pending) {
      const Eigen::Vector2d z(obs[i].range, obs[i].bearing);
      const auto [k, d2] = nearest(z);
      best_nis[i] = d2;
      if (k >= 0 && d2 < cfg_.gate_associate) {
        joseph_update(k, z);
        ++st.associated;
        any = true;
      } else {
        left.push_back(i);
      }
    }
    pending = std::move(left);
    if (!any || pending.empty()) break;
  }
  for (std::size_t i : pending) {
    if (best_nis[i] > cfg_.gate_new && allow_new) {
      add_landmark(obs[i]);
      ++st.added;
    } else {
      ++st.rejected;
    }
  }
  return st;
}

double EkfSlam::min_eigenvalue() const {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(P_, Eigen::EigenvaluesOnly);
  return es.eigenvalues()(0);
}

double EkfSlam::max_asymmetry() const {
  return (P_ - P_.transpose()).cwiseAbs().maxCoeff();
}

}  // namespace scantour::revisit
