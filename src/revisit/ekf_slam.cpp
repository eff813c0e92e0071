#include "scantour/revisit/ekf_slam.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "bearing.hpp"

namespace scantour::revisit {

namespace {

Status positive(const char* what, const char* name, double v) {
  if (!std::isfinite(v) || v <= 0.0)
    return Status::Invalid(std::string(what) + ": " + name + " = " + std::to_string(v) +
                           " must be positive and finite");
  return Status::Ok();
}

}  // namespace

Status WorldOptions::validate() const {
  for (auto [n, v] : {std::pair{"half_size", half_size}, {"spacing", spacing}})
    if (Status s = positive("world options", n, v); !s.ok()) return s;
  if (!std::isfinite(jitter) || jitter < 0.0 || jitter >= spacing / 2)
    return Status::Invalid("world options: jitter = " + std::to_string(jitter) +
                           " must be in [0, spacing / 2)");
  return Status::Ok();
}

Result<World> make_world(const WorldOptions& o) {
  if (Status s = o.validate(); !s.ok()) return s;
  World w;
  Rng rng(o.seed);
  const int per_side = static_cast<int>(std::floor(2.0 * o.half_size / o.spacing + 1e-9)) + 1;
  for (int j = 0; j < per_side; ++j)
    for (int i = 0; i < per_side; ++i) {
      const double x = -o.half_size + i * o.spacing + rng.uniform(-o.jitter, o.jitter);
      const double y = -o.half_size + j * o.spacing + rng.uniform(-o.jitter, o.jitter);
      w.landmarks.emplace_back(x, y);
    }
  return w;
}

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
    if (Status s = positive("SLAM config", n, v); !s.ok()) return s;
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

Simulation::Simulation(const World& world, const SlamConfig& config, std::uint64_t noise_seed)
    : world_(&world),
      cfg_(config),
      rng_(noise_seed),
      ekf_(config, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero()) {
  trajectory_.emplace_back(0.0, 0.0);
}

std::vector<Observation> Simulation::sense() {
  std::vector<Observation> out;
  const auto& L = world_->landmarks;
  for (std::size_t i = 0; i < L.size(); ++i) {
    const double dx = L[i].x() - truth_.x(), dy = L[i].y() - truth_.y();
    const double r = std::hypot(dx, dy);
    if (r >= cfg_.max_range || r < cfg_.min_range) continue;
    Observation o;
    o.range = r + rng_.normal(0.0, cfg_.sigma_range);
    o.bearing = detail::wrap_angle_shifted(std::atan2(dy, dx) - truth_.z() +
                                           rng_.normal(0.0, cfg_.sigma_bearing));
    o.truth = static_cast<int>(i);
    out.push_back(o);
  }
  return out;
}

StepRecord Simulation::snapshot(int tracked) const {
  StepRecord r;
  r.step = steps_;
  r.landmarks = ekf_.num_landmarks();
  const Eigen::Matrix3d Pr = ekf_.pose_cov();
  r.robot_trace = Pr.trace();
  for (int k = 0; k < ekf_.num_landmarks(); ++k) {
    const double t = ekf_.landmark_trace(k);
    r.max_trace = std::max(r.max_trace, t);
    if (k < tracked) r.planned_trace_sum += t;
  }
  return r;
}

void Simulation::observe(bool allow_new) {
  const UpdateStats s = ekf_.update(sense(), allow_new);
  totals_.associated += s.associated;
  totals_.added += s.added;
  totals_.rejected += s.rejected;
}

void Simulation::drive(const std::vector<Eigen::Vector2d>& waypoints, bool allow_new, int tracked,
                       std::vector<StepRecord>* record) {
  if (steps_ == 0 && cfg_.observe_at_start && !observed_at_start_) {
    // Bailey's simulator reads the sensor before the robot moves: the first landmarks are
    // registered with the measurement noise alone (the robot's covariance is still 0).
    observed_at_start_ = true;
    observe(true);
    if (record) record->push_back(snapshot(tracked));
  }
  // Within this distance of a waypoint the robot finishes the stretch in one straight step.
  const double finish = std::min(0.05, 0.5 * cfg_.speed * cfg_.dt);
  for (const Eigen::Vector2d& wp : waypoints) {
    for (int guard = 0; guard < 100000; ++guard) {
      const Eigen::Vector2d d = wp - truth_.head<2>();
      const double dist = d.norm();
      if (dist < 1e-6) break;
      const double err = detail::wrap_angle_shifted(std::atan2(d.y(), d.x()) - truth_.z());
      double w = std::clamp(err / cfg_.dt, -cfg_.max_turn_rate, cfg_.max_turn_rate);
      double v = 0.0;
      if (std::abs(err) < 0.5) v = std::min(cfg_.speed, dist / cfg_.dt);
      if (dist < finish) {  // close enough: finish the stretch straight
        v = dist / cfg_.dt;
        w = 0.0;
      }
      const Eigen::Vector3d before = truth_;
      truth_ = unicycle(truth_, v, w, cfg_.dt);
      if (dist < finish) truth_.head<2>() = wp;
      distance_ += (truth_.head<2>() - before.head<2>()).norm();
      ekf_.predict(v + rng_.normal(0.0, cfg_.sigma_speed), w + rng_.normal(0.0, cfg_.sigma_turn),
                   cfg_.dt);
      ++steps_;
      if (steps_ % cfg_.observe_every == 0) observe(allow_new);
      trajectory_.push_back(truth_.head<2>());
      if (record) record->push_back(snapshot(tracked));
    }
  }
}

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
  // Standard normal quantile by bisection on erfc, then Wilson-Hilferty.
  double lo = -10.0, hi = 10.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (0.5 * std::erfc(-mid / std::numbers::sqrt2) < p)
      lo = mid;
    else
      hi = mid;
  }
  const double z = 0.5 * (lo + hi);
  const double a = 2.0 / (9.0 * dof);
  const double t = 1.0 - a + z * std::sqrt(a);
  return dof * t * t * t;
}

}  // namespace scantour::revisit
