#include "scantour/revisit/plan.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "scantour/core/parallel.hpp"

namespace scantour::revisit {

Result<RevisitSelection> select_revisit_positions(const VluMap& map,
                                                  const std::vector<LandmarkEstimate>& lms,
                                                  double max_range) {
  if (lms.empty()) return Status::Invalid("revisit selection: there are no landmarks");
  if (!(max_range > 0.0))
    return Status::Invalid("revisit selection: max_range = " + std::to_string(max_range) +
                           " must be positive");
  const GridGeometry& g = map.geometry;
  if (g.size() == 0 || map.vlu.size() != g.size())
    return Status::Invalid("revisit selection: the VLU map is empty");
  RevisitSelection sel;
  double sum = 0.0;
  for (const auto& l : lms) sum += l.cov.trace();
  sel.mean_trace = sum / static_cast<double>(lms.size());
  for (std::size_t k = 0; k < lms.size(); ++k)
    if (lms[k].cov.trace() < sel.mean_trace) sel.landmarks.push_back(static_cast<int>(k));
  std::vector<char> taken(g.size(), 0);
  for (int k : sel.landmarks) {
    const Eigen::Vector2d& m = lms[static_cast<std::size_t>(k)].mean;
    const int h = static_cast<int>(std::ceil(max_range / g.resolution)) + 1;
    const auto home = g.cell_of(m.x(), m.y());
    int ci = home ? home->first : static_cast<int>(std::floor((m.x() - g.x0) / g.resolution));
    int cj = home ? home->second : static_cast<int>(std::floor((m.y() - g.y0) / g.resolution));
    double best = -std::numeric_limits<double>::infinity();
    std::size_t best_idx = g.size();
    int bi = -1, bj = -1;
    for (int j = std::max(0, cj - h); j <= std::min(g.height - 1, cj + h); ++j)
      for (int i = std::max(0, ci - h); i <= std::min(g.width - 1, ci + h); ++i) {
        const std::size_t idx = g.index(i, j);
        if (taken[idx] || (g.center(i, j) - m).norm() >= max_range) continue;
        const double v = map.vlu[idx];
        if (v > best || (v == best && idx < best_idx)) best = v, best_idx = idx, bi = i, bj = j;
      }
    if (best_idx == g.size()) {
      sel.without_cell.push_back(k);
      continue;
    }
    taken[best_idx] = 1;
    sel.cells.emplace_back(bi, bj);
    sel.positions.push_back(g.center(bi, bj));
  }
  // Keep `landmarks` aligned with `cells`: drop the ones without a cell.
  if (!sel.without_cell.empty()) {
    std::vector<int> kept;
    for (int k : sel.landmarks)
      if (std::find(sel.without_cell.begin(), sel.without_cell.end(), k) == sel.without_cell.end())
        kept.push_back(k);
    sel.landmarks = kept;
  }
  return sel;
}

std::vector<LandmarkEstimate> landmark_estimates(const EkfSlam& f) {
  std::vector<LandmarkEstimate> out(static_cast<std::size_t>(f.num_landmarks()));
  for (int k = 0; k < f.num_landmarks(); ++k) {
    out[static_cast<std::size_t>(k)].mean = f.landmark(k);
    out[static_cast<std::size_t>(k)].cov = f.landmark_cov(k);
  }
  return out;
}

Status CostMatrixOptions::validate() const {
  if (!(margin >= 0.0) || !std::isfinite(margin))
    return Status::Invalid("cost matrix options: margin = " + std::to_string(margin) +
                           " must be non-negative");
  if (threads < 1)
    return Status::Invalid("cost matrix options: threads = " + std::to_string(threads) +
                           " must be at least 1");
  return Status::Ok();
}

namespace {

double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                              const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

std::vector<int> near_leg(const EkfSlam& f, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                          double reach) {
  std::vector<int> out;
  for (int k = 0; k < f.num_landmarks(); ++k)
    if (point_segment_distance(f.landmark(k), a, b) < reach) out.push_back(k);
  return out;
}

}  // namespace

double leg_cost(const EkfSlam& planning, const std::vector<int>& nearby, const Eigen::Vector2d& a,
                const Eigen::Vector2d& b) {
  const SlamConfig& cfg = planning.config();
  const Eigen::Index m = static_cast<Eigen::Index>(nearby.size());
  const Eigen::Index n = 3 + 2 * m;
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);
  std::vector<Eigen::Vector2d> L(nearby.size());
  for (Eigen::Index p = 0; p < m; ++p) {
    L[static_cast<std::size_t>(p)] = planning.landmark(nearby[static_cast<std::size_t>(p)]);
    for (Eigen::Index q = 0; q < m; ++q)
      P.block<2, 2>(3 + 2 * p, 3 + 2 * q) = planning.cov().block<2, 2>(
          3 + 2 * nearby[static_cast<std::size_t>(p)], 3 + 2 * nearby[static_cast<std::size_t>(q)]);
  }
  const double len = (b - a).norm();
  if (len < 1e-9) return 0.0;
  const double th = std::atan2(b.y() - a.y(), b.x() - a.x());
  const int steps = static_cast<int>(std::ceil(len / (cfg.speed * cfg.dt) - 1e-9));
  const double v = len / (steps * cfg.dt);
  const double c = std::cos(th), s = std::sin(th);
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F(0, 2) = -v * cfg.dt * s;
  F(1, 2) = v * cfg.dt * c;
  Eigen::Matrix<double, 3, 2> G;
  G << cfg.dt * c, 0.0, cfg.dt * s, 0.0, 0.0, cfg.dt;
  // The filter's process noise, as EkfSlam::predict uses it (filter_noise_scale included).
  const double k2 = cfg.filter_noise_scale * cfg.filter_noise_scale;
  const Eigen::Matrix3d Q =
      G *
      Eigen::Vector2d(k2 * cfg.sigma_speed * cfg.sigma_speed, k2 * cfg.sigma_turn * cfg.sigma_turn)
          .asDiagonal() *
      G.transpose();
  Eigen::Matrix2d R = Eigen::Matrix2d::Zero();
  R(0, 0) = cfg.sigma_range * cfg.sigma_range;
  R(1, 1) = cfg.sigma_bearing * cfg.sigma_bearing;
  Eigen::MatrixXd PHt(n, 2), AHt(n, 2), K(n, 2);
  // The robot-landmark cross terms are only read at a reading, and F is the same at every
  // step of the leg, so the predictions since the last reading are applied to them at once
  // (F^k), keeping each control step O(1).
  Eigen::Matrix3d Fk = Eigen::Matrix3d::Identity();
  for (int t = 1; t <= steps; ++t) {
    const Eigen::Matrix3d Prr = P.topLeftCorner<3, 3>();
    P.topLeftCorner<3, 3>() = F * Prr * F.transpose() + Q;
    Fk = F * Fk;
    if (t % cfg.observe_every != 0) continue;  // the sensor reads every observe_every steps
    if (m > 0) {
      const Eigen::MatrixXd Prl = Fk * P.topRightCorner(3, n - 3);
      P.topRightCorner(3, n - 3) = Prl;
      P.bottomLeftCorner(n - 3, 3) = Prl.transpose();
    }
    Fk.setIdentity();
    const Eigen::Vector2d pos = a + (static_cast<double>(t) / steps) * (b - a);
    for (Eigen::Index p = 0; p < m; ++p) {
      const Eigen::Vector2d d = L[static_cast<std::size_t>(p)] - pos;
      const double q = d.squaredNorm(), r = std::sqrt(q);
      if (r >= cfg.max_range || r < cfg.min_range) continue;
      const Eigen::Index li = 3 + 2 * p;
      Eigen::Matrix<double, 2, 3> Hr;
      Hr << -d.x() / r, -d.y() / r, 0.0, d.y() / q, -d.x() / q, -1.0;
      Eigen::Matrix2d Hl;
      Hl << d.x() / r, d.y() / r, -d.y() / q, d.x() / q;
      PHt.noalias() = P.leftCols<3>() * Hr.transpose();
      PHt.noalias() += P.middleCols(li, 2) * Hl.transpose();
      const Eigen::Matrix2d S = Hr * PHt.topRows<3>() + Hl * PHt.middleRows(li, 2) + R;
      K.noalias() = PHt * S.inverse();
      P.noalias() -= K * PHt.transpose();
      AHt.noalias() = P.leftCols<3>() * Hr.transpose();
      AHt.noalias() += P.middleCols(li, 2) * Hl.transpose();
      P.noalias() -= AHt * K.transpose();
      P.noalias() += (K * R) * K.transpose();
      P = 0.5 * (P + P.transpose()).eval();
    }
  }
  return P.topLeftCorner<3, 3>().trace();
}

Result<std::vector<std::vector<double>>> covariance_cost_matrix(
    const EkfSlam& planning, const std::vector<Eigen::Vector2d>& nodes,
    const CostMatrixOptions& options) {
  if (Status s = options.validate(); !s.ok()) return s;
  if (nodes.empty()) return Status::Invalid("cost matrix: there are no nodes");
  const std::size_t n = nodes.size();
  std::vector<std::vector<double>> c(n, std::vector<double>(n, 0.0));
  const double reach = planning.config().max_range + options.margin;
  // Each leg writes only its own slot, so the matrix does not depend on the thread count.
  parallel_for(n * n, options.threads, [&](std::size_t k) {
    const std::size_t i = k / n, j = k % n;
    if (i == j) return;
    c[i][j] = leg_cost(planning, near_leg(planning, nodes[i], nodes[j], reach), nodes[i], nodes[j]);
  });
  return c;
}

std::vector<std::vector<double>> euclidean_matrix(const std::vector<Eigen::Vector2d>& nodes) {
  std::vector<std::vector<double>> c(nodes.size(), std::vector<double>(nodes.size(), 0.0));
  for (std::size_t i = 0; i < nodes.size(); ++i)
    for (std::size_t j = 0; j < nodes.size(); ++j) c[i][j] = (nodes[i] - nodes[j]).norm();
  return c;
}

std::vector<Eigen::Vector2d> backtrack_stops(const std::vector<Eigen::Vector2d>& traj,
                                             double spacing) {
  std::vector<Eigen::Vector2d> out;
  if (traj.size() < 2) return out;
  double since = 0.0;
  for (std::size_t k = traj.size() - 1; k > 0; --k) {
    const Eigen::Vector2d p = traj[k], q = traj[k - 1];
    double seg = (q - p).norm();
    Eigen::Vector2d from = p;
    while (since + seg >= spacing && seg > 0) {
      const double need = spacing - since;
      from = from + (q - from) * (need / seg);
      out.push_back(from);
      seg -= need;
      since = 0.0;
    }
    since += seg;
  }
  if (out.empty() || (out.back() - traj.front()).norm() > 1e-9) out.push_back(traj.front());
  return out;
}

}  // namespace scantour::revisit
