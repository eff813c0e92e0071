// The revisit planner: the VLU map (FFT against brute force and against the direct counts of
// Eq. 1-2), Algorithm 1, the EKF-SLAM filter (Joseph update, symmetric positive definite
// covariance, NEES over Monte Carlo runs), the covariance cost matrix, the ordering benchmark's
// pieces and the study. The ATSP solvers are tested in test_atsp.cpp, the `scantour revisit`
// command in test_cli.cpp.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <Eigen/Dense>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numeric>
#include <set>
#include <string>

#include "scantour/core/geometry.hpp"
#include "scantour/core/random.hpp"
#include "scantour/revisit/ekf_slam.hpp"
#include "scantour/revisit/ordering.hpp"
#include "scantour/revisit/plan.hpp"
#include "scantour/revisit/study.hpp"
#include "scantour/revisit/vlu.hpp"
#include "scantour/tour/atsp.hpp"
#include "test_helpers.hpp"
#include "test_matrices.hpp"

using namespace scantour;
using namespace scantour::revisit;
using namespace scantour::tour;

namespace {

using test::random_asymmetric;

}  // namespace

TEST(Vlu, FftConvolutionMatchesDirect) {
  GridGeometry g;
  g.resolution = 0.5;
  g.width = 23;
  g.height = 17;
  Grid2D<double> layer(g, 0.0);
  Rng rng(2);
  for (std::size_t k = 0; k < layer.size(); ++k) layer[k] = rng.uniform() < 0.2 ? rng.uniform() : 0;
  for (double sigma : {0.0, kSmallErrorKernelSigma, kLargeErrorKernelSigma}) {
    const Grid2D<double> K = sensor_kernel(0.5, 3.0, sigma);
    const Grid2D<double> a = convolve_fft(layer, K), b = convolve_direct(layer, K);
    double worst = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k) worst = std::max(worst, std::abs(a[k] - b[k]));
    EXPECT_LT(worst, 1e-9) << "sigma " << sigma;
  }
}

TEST(Vlu, KernelShape) {
  const Grid2D<double> K = sensor_kernel(0.5, 3.0, 0.5);
  const int h = K.width() / 2;
  EXPECT_EQ(K.width(), K.height());
  EXPECT_DOUBLE_EQ(K(h, h), 1.0);
  EXPECT_DOUBLE_EQ(K(h + 5, h), 1.0);                      // 2.5 m: inside the range
  EXPECT_NEAR(K(h + 7, h), std::exp(-0.25 / 0.5), 1e-12);  // 3.5 m: one sigma out
  EXPECT_DOUBLE_EQ(K(0, 0), 0.0);                          // the corner, beyond 3 sigma
}

TEST(Vlu, VisibleLayerMatchesTheDirectCountsOfEq1And2) {
  // Landmarks at cell centres with tiny covariances and a hard kernel: the convolution is the
  // count of landmarks within the range of each cell centre.
  GridGeometry probe;
  probe.resolution = 0.5;
  std::vector<LandmarkEstimate> lms;
  Rng rng(4);
  for (int k = 0; k < 25; ++k) {
    LandmarkEstimate l;
    l.mean = Eigen::Vector2d(0.25 + 0.5 * static_cast<double>(rng.below(40)),
                             0.25 + 0.5 * static_cast<double>(rng.below(30)));
    l.cov = Eigen::Matrix2d::Identity() * 1e-6;
    lms.push_back(l);
  }
  VluOptions o;
  o.resolution = 0.5;
  o.max_range = 3.1;  // never exactly a distance between two cell centres
  o.kernel_sigma = 0.0;
  auto map = build_vlu_map(lms, o);
  ASSERT_TRUE(map.ok()) << map.status().message();
  const Grid2D<double> direct = visible_count_direct(map->geometry, lms, o.max_range);
  double worst = 0.0;
  for (std::size_t k = 0; k < direct.size(); ++k)
    worst = std::max(worst, std::abs(direct[k] - map->visible[k]));
  EXPECT_LT(worst, 1e-9);
  // Eq. 3 with these counts.
  for (std::size_t k = 0; k < direct.size(); k += 37)
    EXPECT_NEAR(map->vlu[k], (25 - direct[k]) * map->tr_max + map->trace_sum[k], 1e-9);
}

TEST(Vlu, MapMatchesBruteForceWithRealCovariances) {
  std::vector<LandmarkEstimate> lms;
  Rng rng(8);
  for (int k = 0; k < 12; ++k) {
    LandmarkEstimate l;
    l.mean = Eigen::Vector2d(rng.uniform(-8, 8), rng.uniform(-6, 6));
    const double a = rng.uniform(0.01, 0.3), b = rng.uniform(0.01, 0.3), c = rng.uniform(-1, 1);
    l.cov << a, c * std::sqrt(a * b) * 0.5, c * std::sqrt(a * b) * 0.5, b;
    lms.push_back(l);
  }
  VluOptions o;
  o.resolution = 0.5;
  o.max_range = 4.0;
  o.kernel_sigma = kLargeErrorKernelSigma;
  o.margin = 2.0;
  auto map = build_vlu_map(lms, o);
  ASSERT_TRUE(map.ok());
  // Brute force: the layers by direct convolution; the mass of each Gaussian is 1.
  const Grid2D<double> G = gaussian_layer(map->geometry, lms, {});
  EXPECT_NEAR(std::accumulate(G.data().begin(), G.data().end(), 0.0), 12.0, 1e-9);
  std::vector<double> tr;
  for (const auto& l : lms) tr.push_back(l.cov.trace());
  const Grid2D<double> K = sensor_kernel(o.resolution, o.max_range, o.kernel_sigma);
  const Grid2D<double> vis = convolve_direct(G, K);
  const Grid2D<double> ts = convolve_direct(gaussian_layer(map->geometry, lms, tr), K);
  const double trmax = *std::max_element(tr.begin(), tr.end());
  EXPECT_DOUBLE_EQ(map->tr_max, trmax);
  double worst = 0.0;
  for (std::size_t k = 0; k < vis.size(); ++k)
    worst = std::max(worst, std::abs(map->vlu[k] - ((12 - vis[k]) * trmax + ts[k])));
  EXPECT_LT(worst, 1e-9);
}

TEST(Vlu, RejectsBadLandmarks) {
  EXPECT_FALSE(build_vlu_map({}, VluOptions{}).ok());
  LandmarkEstimate l;
  l.cov << 1, 0, 0, -1;
  EXPECT_FALSE(build_vlu_map({l}, VluOptions{}).ok());
  l.cov = Eigen::Matrix2d::Identity();
  l.mean.x() = std::nan("");
  EXPECT_FALSE(build_vlu_map({l}, VluOptions{}).ok());
  VluOptions bad;
  bad.resolution = 0;
  EXPECT_FALSE(bad.validate().ok());
}

// ---------------------------------------------------------------- Algorithm 1

TEST(Selection, DistinctCellsEachSeeingItsLandmark) {
  std::vector<LandmarkEstimate> lms;
  Rng rng(6);
  for (int k = 0; k < 30; ++k) {
    LandmarkEstimate l;
    l.mean = Eigen::Vector2d(rng.uniform(-15, 15), rng.uniform(-15, 15));
    l.cov = Eigen::Matrix2d::Identity() * rng.uniform(0.005, 0.3);
    lms.push_back(l);
  }
  // Two landmarks at the same place and with the same small trace: they compete for one cell.
  lms.push_back(lms[0]);
  lms[0].cov = lms.back().cov = Eigen::Matrix2d::Identity() * 0.001;
  VluOptions o;
  auto map = build_vlu_map(lms, o);
  ASSERT_TRUE(map.ok());
  auto sel = select_revisit_positions(*map, lms, o.max_range);
  ASSERT_TRUE(sel.ok());
  double mean = 0.0;
  for (const auto& l : lms) mean += l.cov.trace() / static_cast<double>(lms.size());
  EXPECT_NEAR(sel->mean_trace, mean, 1e-12);
  ASSERT_FALSE(sel->landmarks.empty());
  ASSERT_EQ(sel->landmarks.size(), sel->cells.size());
  std::set<std::pair<int, int>> cells(sel->cells.begin(), sel->cells.end());
  EXPECT_EQ(cells.size(), sel->cells.size()) << "cells must be distinct";
  for (std::size_t k = 0; k < lms.size(); ++k) {
    const bool selected = std::find(sel->landmarks.begin(), sel->landmarks.end(),
                                    static_cast<int>(k)) != sel->landmarks.end();
    EXPECT_EQ(selected, lms[k].cov.trace() < mean) << "landmark " << k;
  }
  for (std::size_t s = 0; s < sel->cells.size(); ++s) {
    const auto [i, j] = sel->cells[s];
    const Eigen::Vector2d c = map->geometry.center(i, j);
    EXPECT_LT((c - lms[static_cast<std::size_t>(sel->landmarks[s])].mean).norm(), o.max_range);
    // No free visible cell has a higher VLU than the chosen one, except cells chosen earlier.
    for (int jj = 0; jj < map->geometry.height; ++jj)
      for (int ii = 0; ii < map->geometry.width; ++ii) {
        if ((map->geometry.center(ii, jj) - lms[static_cast<std::size_t>(sel->landmarks[s])].mean)
                .norm() >= o.max_range)
          continue;
        const bool earlier =
            std::find(sel->cells.begin(), sel->cells.begin() + static_cast<std::ptrdiff_t>(s),
                      std::pair{ii, jj}) != sel->cells.begin() + static_cast<std::ptrdiff_t>(s);
        if (!earlier) {
          EXPECT_LE(map->vlu(ii, jj), map->vlu(i, j));
        }
      }
  }
}

// ---------------------------------------------------------------- EKF-SLAM

TEST(Ekf, JosephUpdateMatchesTheDenseFormula) {
  SlamConfig c;
  c.known_association = true;
  c.update_iterations = 1;  // the plain EKF: linearised at the prior
  EkfSlam f(c, Eigen::Vector3d(0.0, 0.0, 0.2), Eigen::Vector3d(0.04, 0.03, 0.01).asDiagonal());
  Observation o{4.0, 0.3, 0};
  f.update({o}, true);
  f.predict(1.0, 0.1, 0.2);
  const Eigen::VectorXd x = f.state();
  const Eigen::MatrixXd P = f.cov();
  Observation o2{3.5, 0.35, 0};
  f.update({o2}, true);
  // Dense textbook Joseph form.
  const double dx = x(3) - x(0), dy = x(4) - x(1), q = dx * dx + dy * dy, r = std::sqrt(q);
  Eigen::MatrixXd H(2, 5);
  H << -dx / r, -dy / r, 0, dx / r, dy / r, dy / q, -dx / q, -1, -dy / q, dx / q;
  Eigen::Matrix2d R =
      Eigen::Vector2d(c.sigma_range * c.sigma_range, c.sigma_bearing * c.sigma_bearing)
          .asDiagonal();
  const Eigen::MatrixXd K = P * H.transpose() * (H * P * H.transpose() + R).inverse();
  const Eigen::MatrixXd IKH = Eigen::MatrixXd::Identity(5, 5) - K * H;
  const Eigen::MatrixXd Pj = IKH * P * IKH.transpose() + K * R * K.transpose();
  EXPECT_LT((f.cov() - Pj).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Ekf, IteratedUpdateReachesTheMapEstimate) {
  // One observation of a landmark in a strongly non-linear set-up (large heading and landmark
  // uncertainty, close range). The iterated update converges to the minimiser of
  // J(x) = (x - x0)' P0^-1 (x - x0) + (z - h(x))' R^-1 (z - h(x)), so the gradient of J vanishes
  // there (up to the final relinearised step); the single EKF step leaves a clearly non-zero
  // gradient. Undamped Gauss-Newton cycles on this case.
  auto run = [](int iterations) {
    SlamConfig c;
    c.known_association = true;
    c.update_iterations = iterations;
    EkfSlam f(c, Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(0.3, 0.3, 0.15).asDiagonal());
    f.update({Observation{2.5, 0.4, 0}}, true);
    const Eigen::VectorXd x0 = f.state();
    const Eigen::MatrixXd P0 = f.cov();
    const Eigen::Vector2d z(2.2, 0.6);
    f.update({Observation{z(0), z(1), 0}}, true);
    const Eigen::VectorXd x = f.state();
    const double dx = x(3) - x(0), dy = x(4) - x(1), q = dx * dx + dy * dy, r = std::sqrt(q);
    Eigen::MatrixXd H(2, 5);
    H << -dx / r, -dy / r, 0, dx / r, dy / r, dy / q, -dx / q, -1, -dy / q, dx / q;
    const Eigen::Vector2d nu(z(0) - r, scantour::wrap_angle(z(1) - (std::atan2(dy, dx) - x(2))));
    const Eigen::Matrix2d Rinv = Eigen::Vector2d(1.0 / (c.sigma_range * c.sigma_range),
                                                 1.0 / (c.sigma_bearing * c.sigma_bearing))
                                     .asDiagonal();
    Eigen::VectorXd d = x - x0;
    d(2) = scantour::wrap_angle(d(2));
    const Eigen::VectorXd grad = P0.ldlt().solve(d) - H.transpose() * Rinv * nu;
    return grad.norm() / (H.transpose() * Rinv * nu).norm();
  };
  const double ekf = run(1), iekf = run(50);
  EXPECT_GT(ekf, 1e-2) << "the set-up should be non-linear enough to tell the two apart";
  EXPECT_LT(iekf, 1e-4) << "single step " << ekf;
}

TEST(Ekf, OutboundDriveKeepsCovarianceSymmetricPositiveDefinite) {
  auto w = make_world(WorldOptions{});
  ASSERT_TRUE(w.ok());
  Simulation s(*w, SlamConfig{}, 3);
  s.drive(outbound_waypoints(), true, 1000, nullptr);
  const EkfSlam& f = s.filter();
  EXPECT_GT(f.num_landmarks(), 30);
  EXPECT_LT((s.true_pose().head<2>() - Eigen::Vector2d(-20, -20)).norm(), 1e-6);
  EXPECT_EQ(f.max_asymmetry(), 0.0);
  EXPECT_GT(f.min_eigenvalue(), 0.0);
  double sum = 0.0;
  for (int k = 0; k < f.num_landmarks(); ++k) sum += f.landmark_trace(k);
  // About 4 m^2 at this point with the defaults of issue 16 (docs/revisit.md, "Results").
  EXPECT_GT(sum, 3.0);
  EXPECT_LT(sum, 10.0);
}

TEST(Ekf, NeesWithinChiSquareBoundsOverMonteCarloRuns) {
  auto w = make_world(WorldOptions{});
  ASSERT_TRUE(w.ok());
  const int runs = 24;
  std::vector<double> robot, lm;
  std::vector<int> dofs;
  for (int r = 0; r < runs; ++r) {
    Simulation s(*w, SlamConfig{}, 500 + static_cast<std::uint64_t>(r));
    s.drive(outbound_waypoints(), true, 1000, nullptr);
    robot.push_back(robot_nees(s.filter(), s.true_pose()));
    lm.push_back(landmark_nees(s.filter(), *w, s.filter().num_landmarks()));
    dofs.push_back(2 * s.filter().num_landmarks());
  }
  const NeesSummary rs = nees_bounds(robot, std::vector<int>(runs, 3));
  const NeesSummary ls = nees_bounds(lm, dofs);
  // The robot: not overconfident, and not grossly conservative. The default stabilising noise
  // (x1.5) makes the robot's NEES sit in the lower half of its bounds, and below them on some
  // samples (docs/revisit.md, "Consistency at the issue 16 defaults"); these 24 drives give 1.9
  // against a lower bound of 2.1.
  EXPECT_LE(rs.mean, rs.upper) << rs.mean << " above " << rs.upper;
  EXPECT_GE(rs.mean, 0.5 * 3.0) << rs.mean;
  EXPECT_TRUE(ls.inside()) << ls.mean << " not in [" << ls.lower << ", " << ls.upper << "]";
}

TEST(Ekf, SimulatorObservesAtTimeZeroThenEveryEighthControlStep) {
  auto w = make_world(WorldOptions{});
  ASSERT_TRUE(w.ok());
  const SlamConfig c;
  ASSERT_EQ(c.observe_every, 8);
  ASSERT_DOUBLE_EQ(c.dt, 0.025);
  Simulation s(*w, c, 5);
  std::vector<StepRecord> rec;
  s.drive({{0.1, 0.0}}, true, 1000, &rec);  // 4 control steps of 0.025 m, straight along +x
  ASSERT_EQ(s.steps(), 4);
  ASSERT_EQ(rec.size(), 5u) << "the t = 0 reading is recorded as step 0";
  EXPECT_EQ(rec.front().step, 0);
  const EkfSlam& f = s.filter();
  const int n0 = f.num_landmarks();
  EXPECT_GT(n0, 2) << "the reading at t = 0 registers the landmarks in range";
  EXPECT_EQ(rec.front().landmarks, n0);
  EXPECT_EQ(s.totals().added, n0);
  EXPECT_EQ(s.totals().associated, 0) << "no reading during control steps 1 to 4";
  // Registered at t = 0, with the robot's covariance still 0: each landmark's covariance is the
  // measurement noise mapped to the plane, sigma_r^2 + r^2 sigma_b^2 in trace, uncorrelated with
  // the robot (the predictions since then keep the cross terms at 0) and with the others.
  for (int k = 0; k < n0; ++k) {
    const double r2 = f.landmark(k).squaredNorm();
    EXPECT_NEAR(f.landmark_trace(k),
                c.sigma_range * c.sigma_range + r2 * c.sigma_bearing * c.sigma_bearing, 1e-12);
  }
  EXPECT_EQ(f.cov().block(0, 3, 3, 2 * n0).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT(f.pose_cov().trace(), 0.0);
  // Control steps 5 to 12: one reading, after step 8.
  s.drive({{0.3, 0.0}}, true, 1000, &rec);
  ASSERT_EQ(s.steps(), 12);
  EXPECT_GT(s.totals().associated, 0);
  // Without the reading at t = 0, nothing is known after 4 control steps.
  SlamConfig late = c;
  late.observe_at_start = false;
  Simulation t(*w, late, 5);
  t.drive({{0.1, 0.0}}, true, 1000, nullptr);
  EXPECT_EQ(t.filter().num_landmarks(), 0);
  t.drive({{0.3, 0.0}}, true, 1000, nullptr);
  EXPECT_GT(t.filter().num_landmarks(), 2) << "the reading after step 8";
  // Every control step reads when observe_every is 1.
  SlamConfig each = c;
  each.observe_every = 1;
  each.observe_at_start = false;
  Simulation u(*w, each, 5);
  u.drive({{0.1, 0.0}}, true, 1000, nullptr);
  EXPECT_GT(u.totals().associated, 0);
}

TEST(Ekf, RigidMotionShareOfConstructedCovariances) {
  Rng rng(21);
  std::vector<Eigen::Vector2d> m;
  for (int k = 0; k < 7; ++k) m.emplace_back(rng.uniform(-20, 20), rng.uniform(-20, 20));
  const Eigen::Index N = static_cast<Eigen::Index>(m.size());
  const double n = static_cast<double>(N);
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& p : m) c += p / n;
  Eigen::VectorXd about_origin(2 * N), about_centroid(2 * N), tx(2 * N), ty(2 * N);
  for (Eigen::Index k = 0; k < N; ++k) {
    const Eigen::Vector2d& p = m[static_cast<std::size_t>(k)];
    about_origin.segment<2>(2 * k) << -p.y(), p.x();
    about_centroid.segment<2>(2 * k) << -(p.y() - c.y()), p.x() - c.x();
    tx.segment<2>(2 * k) << 1.0, 0.0;
    ty.segment<2>(2 * k) << 0.0, 1.0;
  }
  // A small rigid rotation of the whole map about the origin (0.01 rad std. dev.): all of the
  // trace is rigid motion, part of it a translation as seen from the centroid.
  const Eigen::MatrixXd rot = 1e-4 * about_origin * about_origin.transpose();
  RigidShare a = rigid_motion_share(rot, m);
  EXPECT_NEAR(a.trace, rot.trace(), 1e-12);
  EXPECT_NEAR(a.rigid, 1.0, 1e-12);
  EXPECT_GT(a.translation, 0.01);
  // About the centroid it is all rotation.
  a = rigid_motion_share(1e-4 * about_centroid * about_centroid.transpose(), m);
  EXPECT_NEAR(a.rotation, 1.0, 1e-12);
  EXPECT_NEAR(a.translation, 0.0, 1e-12);
  // A common translation.
  a = rigid_motion_share(0.3 * tx * tx.transpose() + 0.1 * ty * ty.transpose(), m);
  EXPECT_NEAR(a.translation, 1.0, 1e-12);
  EXPECT_NEAR(a.rotation, 0.0, 1e-12);
  // Independent and isotropic: 3 of the 2N directions, exactly 3 / (2N); rotation 1 / (2N).
  const double s2 = 0.04;
  const Eigen::MatrixXd iso = s2 * Eigen::MatrixXd::Identity(2 * N, 2 * N);
  a = rigid_motion_share(iso, m);
  EXPECT_NEAR(a.rigid, 3.0 / (2.0 * n), 1e-14);
  EXPECT_NEAR(a.rotation, 1.0 / (2.0 * n), 1e-14);
  EXPECT_NEAR(a.translation, 2.0 / (2.0 * n), 1e-14);
  // Both together: the rotation adds s^2 |u|^2 to the trace and to its projection.
  const double r2 = 1e-4, uu = about_centroid.squaredNorm();
  a = rigid_motion_share(iso + r2 * about_centroid * about_centroid.transpose(), m);
  EXPECT_NEAR(a.rigid, (3.0 * s2 + r2 * uu) / (2.0 * n * s2 + r2 * uu), 1e-12);
  // Against the projector onto [t_x, t_y, rotation about the origin] for a random covariance.
  Eigen::MatrixXd A(2 * N, 2 * N);
  for (Eigen::Index i = 0; i < A.size(); ++i) A.data()[i] = rng.normal(0.0, 1.0);
  const Eigen::MatrixXd P = A * A.transpose();
  Eigen::MatrixXd U(2 * N, 3);
  U << tx, ty, about_origin;
  const Eigen::MatrixXd Pi = U * (U.transpose() * U).inverse() * U.transpose();
  a = rigid_motion_share(P, m);
  EXPECT_NEAR(a.rigid, (Pi * P).trace() / P.trace(), 1e-12);
  EXPECT_GT(a.rigid, 0.0);
  EXPECT_LT(a.rigid, 1.0);
  // Degenerate inputs give zeros, not NaN.
  a = rigid_motion_share(Eigen::MatrixXd(), {});
  EXPECT_EQ(a.rigid, 0.0);
  a = rigid_motion_share(Eigen::MatrixXd::Zero(2 * N, 2 * N), m);
  EXPECT_EQ(a.rigid, 0.0);
}

TEST(Ekf, RigidMotionShareOfTheFilterAfterTheOutboundDrive) {
  auto w = make_world(WorldOptions{});
  ASSERT_TRUE(w.ok());
  Simulation s(*w, SlamConfig{}, 3);
  s.drive(outbound_waypoints(), true, 1000, nullptr);
  const EkfSlam& f = s.filter();
  const int n = f.num_landmarks();
  std::vector<Eigen::Vector2d> means;
  for (int k = 0; k < n; ++k) means.push_back(f.landmark(k));
  const RigidShare a = rigid_motion_share(f, n);
  const RigidShare b = rigid_motion_share(f.cov().block(3, 3, 2 * n, 2 * n), means);
  EXPECT_EQ(a.rigid, b.rigid);
  EXPECT_EQ(a.rotation, b.rotation);
  double sum = 0.0;
  for (int k = 0; k < n; ++k) sum += f.landmark_trace(k);
  EXPECT_NEAR(a.trace, sum, 1e-12 * sum);
  // Far more than an independent map's 3 / (2N): the drift is shared by the whole map.
  EXPECT_GT(a.rigid, 10.0 * 3.0 / (2.0 * n));
  EXPECT_LE(a.rigid, 1.0 + 1e-12);
}

TEST(Ekf, ChiSquareQuantile) {
  EXPECT_NEAR(chi2_quantile(0.975, 3), 9.348, 0.05);
  EXPECT_NEAR(chi2_quantile(0.025, 150), 117.98, 0.1);
  EXPECT_NEAR(chi2_quantile(0.975, 150), 185.80, 0.1);
}

TEST(Ekf, ConfigValidates) {
  SlamConfig c;
  EXPECT_TRUE(c.validate().ok());
  c.gate_new = 1.0;
  EXPECT_FALSE(c.validate().ok());
  c = SlamConfig{};
  c.sigma_range = -1;
  EXPECT_NE(c.validate().message().find("sigma_range"), std::string::npos);
  c = SlamConfig{};
  c.update_iterations = 0;
  EXPECT_NE(c.validate().message().find("update_iterations"), std::string::npos);
}

// ---------------------------------------------------------------- cost matrix and study

TEST(CostMatrix, AsymmetricLocalExactAndThreadIndependent) {
  auto w = make_world(WorldOptions{});
  ASSERT_TRUE(w.ok());
  Simulation s(*w, SlamConfig{}, 11);
  s.drive(outbound_waypoints(), true, 1000, nullptr);
  const EkfSlam& f = s.filter();
  const std::vector<Eigen::Vector2d> nodes{f.pose().head<2>(), {-10, 12}, {5, 5}, {15, 8}};
  CostMatrixOptions one, two;
  one.threads = 1;
  two.threads = 2;
  auto a = covariance_cost_matrix(f, nodes, one), b = covariance_cost_matrix(f, nodes, two);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(*a, *b);
  double asym = 0.0;
  for (std::size_t i = 0; i < nodes.size(); ++i)
    for (std::size_t j = 0; j < nodes.size(); ++j) {
      if (i == j) continue;
      EXPECT_GT((*a)[i][j], 0.0);
      asym = std::max(asym, std::abs((*a)[i][j] - (*a)[j][i]));
    }
  EXPECT_GT(asym, 1e-6) << "the covariance cost matrix should be asymmetric";
  // Simulating only the landmarks near the leg gives the robot's marginal exactly.
  std::vector<int> all(static_cast<std::size_t>(f.num_landmarks()));
  std::iota(all.begin(), all.end(), 0);
  std::vector<int> near;
  for (int k = 0; k < f.num_landmarks(); ++k) {
    const Eigen::Vector2d p = f.landmark(k);
    const Eigen::Vector2d A = nodes[1], B = nodes[2];
    const double t = std::clamp((p - A).dot(B - A) / (B - A).squaredNorm(), 0.0, 1.0);
    if ((A + t * (B - A) - p).norm() < f.config().max_range + 0.5) near.push_back(k);
  }
  EXPECT_LT(near.size(), all.size());
  EXPECT_NEAR(leg_cost(f, near, nodes[1], nodes[2]), leg_cost(f, all, nodes[1], nodes[2]), 1e-9);
}

TEST(CostMatrix, UsesTheFiltersNoiseScale) {
  auto w = make_world(WorldOptions{});
  ASSERT_TRUE(w.ok());
  Simulation s(*w, SlamConfig{}, 11);
  s.drive(outbound_waypoints(), true, 1000, nullptr);
  const EkfSlam& f = s.filter();
  const double k0 = f.config().filter_noise_scale;
  ASSERT_NE(k0, 1.0) << "the default filter inflates the odometry noise";
  const auto with_scale = [&f](double k) {
    SlamConfig c = f.config();
    c.filter_noise_scale = k;
    return f.reconfigured(c);
  };
  // With no landmark in reach the leg is prediction only: the cost is exactly the trace the
  // filter's own prediction gives over the same control steps, and it scales with k^2.
  const Eigen::Vector2d a(3.0, -4.0), b(3.6, -3.2);  // 1 m: 40 control steps at 1 m/s
  const double th = std::atan2(b.y() - a.y(), b.x() - a.x());
  for (double k : {1.0, 2.0, 3.0}) {
    const EkfSlam planning = with_scale(k);
    EkfSlam pred(planning.config(), Eigen::Vector3d(a.x(), a.y(), th), Eigen::Matrix3d::Zero());
    for (int t = 0; t < 40; ++t) pred.predict(1.0, 0.0, planning.config().dt);
    const double cost = leg_cost(planning, {}, a, b);
    EXPECT_NEAR(cost, pred.pose_cov().trace(), 1e-12 * cost) << k;
  }
  const double c1 = leg_cost(with_scale(1.0), {}, a, b);
  EXPECT_NEAR(leg_cost(with_scale(2.0), {}, a, b), 4.0 * c1, 1e-12 * c1);
  EXPECT_NEAR(leg_cost(f, {}, a, b), k0 * k0 * c1, 1e-12 * c1) << "the default scale is used";
  // With landmarks: the scale acts exactly as odometry noise k times larger (the landmark and
  // measurement covariances are unchanged), and a larger scale costs more.
  std::vector<int> all(static_cast<std::size_t>(f.num_landmarks()));
  std::iota(all.begin(), all.end(), 0);
  const Eigen::Vector2d p(-10, 12), q(5, 5);
  SlamConfig c = f.config();
  c.filter_noise_scale = 1.0;
  c.sigma_speed *= f.config().filter_noise_scale;
  c.sigma_turn *= f.config().filter_noise_scale;
  const double scaled = leg_cost(f, all, p, q);
  EXPECT_NEAR(scaled, leg_cost(f.reconfigured(c), all, p, q), 1e-12 * scaled);
  EXPECT_GT(scaled, 1.05 * leg_cost(with_scale(1.0), all, p, q));
  // The matrix follows: every off-diagonal entry changes when the scale does.
  const std::vector<Eigen::Vector2d> nodes{f.pose().head<2>(), p, q};
  auto m2 = covariance_cost_matrix(f, nodes, CostMatrixOptions{});
  auto m1 = covariance_cost_matrix(with_scale(1.0), nodes, CostMatrixOptions{});
  ASSERT_TRUE(m1.ok() && m2.ok());
  for (std::size_t i = 0; i < nodes.size(); ++i)
    for (std::size_t j = 0; j < nodes.size(); ++j)
      if (i != j) {
        EXPECT_GT((*m2)[i][j], (*m1)[i][j]) << i << " -> " << j;
      }
}

TEST(Ordering, WorstTourIsTheExactMaximumOnSmallMatricesAndAboveGaOnLarger) {
  Rng rng(41);
  for (int n = 3; n <= 7; ++n) {
    auto m = AtspMatrix::from_rows(random_asymmetric(rng, n));
    ASSERT_TRUE(m.ok());
    std::vector<int> perm(static_cast<std::size_t>(n));
    std::iota(perm.begin(), perm.end(), 0);
    double most = 0.0;
    do {
      most = std::max(most, route_cost(*m, perm, RouteShape::kClosed));
    } while (std::next_permutation(perm.begin() + 1, perm.end()));
    auto w = worst_closed_tour(*m, 5);
    ASSERT_TRUE(w.ok()) << w.status().message();
    EXPECT_TRUE(is_valid_route(w->order, n));
    EXPECT_NEAR(w->cost, most, 1e-9) << n;
    EXPECT_NEAR(w->cost, route_cost(*m, w->order, RouteShape::kClosed), 1e-12);
  }
  // Too large for Held-Karp: local search and GA on K - c; above the GA's cheapest tour and above
  // every one of 200 random tours.
  auto m = AtspMatrix::from_rows(random_asymmetric(rng, 24));
  ASSERT_TRUE(m.ok());
  auto w = worst_closed_tour(*m, 5);
  ASSERT_TRUE(w.ok());
  ASSERT_TRUE(is_valid_route(w->order, 24));
  GaOptions ga;
  ga.generations = 300;
  auto best = solve_ga(*m, RouteShape::kClosed, ga, StopCondition::after_seconds(10));
  ASSERT_TRUE(best.ok());
  EXPECT_GT(w->cost, best->cost);
  std::vector<int> order(24);
  std::iota(order.begin(), order.end(), 0);
  for (int k = 0; k < 200; ++k) {
    for (std::size_t i = order.size(); i > 2; --i)
      std::swap(order[i - 1], order[1 + rng.below(i - 1)]);
    EXPECT_GE(w->cost, route_cost(*m, order, RouteShape::kClosed));
  }
}

TEST(Ordering, LineFitAndStudentQuantile) {
  EXPECT_NEAR(t_quantile(0.975, 10), 2.2281, 2e-3);
  EXPECT_NEAR(t_quantile(0.975, 30), 2.0423, 1e-3);
  EXPECT_NEAR(t_quantile(0.975, 300), 1.9679, 1e-3);
  // An exact line: slope 3, R^2 1, a zero-width interval.
  auto exact = fit_line({0, 1, 2, 3}, {2, 5, 8, 11});
  ASSERT_TRUE(exact.ok());
  EXPECT_NEAR(exact->slope, 3.0, 1e-12);
  EXPECT_NEAR(exact->intercept, 2.0, 1e-12);
  EXPECT_NEAR(exact->r2, 1.0, 1e-12);
  EXPECT_NEAR(exact->slope_upper - exact->slope_lower, 0.0, 1e-6);
  // By hand: x = 1..5, y = 2 4 5 4 5: slope 0.6, intercept 2.2, residual sum of squares 2.4,
  // R^2 0.6, standard error sqrt(2.4 / 3 / 10).
  auto f = fit_line({1, 2, 3, 4, 5}, {2, 4, 5, 4, 5});
  ASSERT_TRUE(f.ok());
  EXPECT_NEAR(f->slope, 0.6, 1e-12);
  EXPECT_NEAR(f->intercept, 2.2, 1e-12);
  EXPECT_NEAR(f->r2, 0.6, 1e-12);
  EXPECT_NEAR(f->slope_se, std::sqrt(0.08), 1e-12);
  EXPECT_NEAR(f->slope_upper, 0.6 + t_quantile(0.975, 3) * std::sqrt(0.08), 1e-12);
  // Fixed effects removed beforehand cost degrees of freedom: a wider interval.
  auto g = fit_line({1, 2, 3, 4, 5}, {2, 4, 5, 4, 5}, 1);
  ASSERT_TRUE(g.ok());
  EXPECT_GT(g->slope_upper, f->slope_upper);
  EXPECT_FALSE(fit_line({1, 1, 1}, {1, 2, 3}).ok()) << "no spread in x";
  EXPECT_FALSE(fit_line({1, 2}, {1, 2}).ok()) << "no degree of freedom";
  EXPECT_FALSE(fit_line({1, 2, 3}, {1, 2}).ok()) << "sizes differ";
}

TEST(Ordering, GreedyOracleTakesTheBestDropPerStepAndBeatsRandomOrders) {
  auto w = make_world(WorldOptions{});
  ASSERT_TRUE(w.ok());
  // A short drive away from the start, then three revisit stops near the start, where the
  // landmarks registered at t = 0 are.
  Simulation s(*w, SlamConfig{}, 21);
  s.drive({{6.0, 0.0}, {6.0, 6.0}}, true, 1000, nullptr);
  const int tracked = s.filter().num_landmarks();
  const std::vector<Eigen::Vector2d> nodes{
      s.filter().pose().head<2>(), {0.5, 0.5}, {4.0, 1.0}, {1.0, 4.0}};
  const auto greedy = greedy_oracle_order(s, nodes, tracked, false, 2);
  ASSERT_TRUE(is_valid_route(greedy, 4));
  EXPECT_EQ(greedy, greedy_oracle_order(s, nodes, tracked, false, 1)) << "thread independent";
  const auto sum_after = [&](const std::vector<int>& order, int first_stops, int* steps) {
    Simulation t = s;
    const int s0 = t.steps();
    for (int p = 1; p <= first_stops; ++p)
      t.drive({nodes[static_cast<std::size_t>(order[static_cast<std::size_t>(p)])]}, false, tracked,
              nullptr);
    if (steps) *steps = t.steps() - s0;
    return t.snapshot(tracked).planned_trace_sum;
  };
  // Its first stop has the largest drop per control step of the three.
  const double before = s.snapshot(tracked).planned_trace_sum;
  double best_rate = -1e300;
  int best = -1;
  for (int k = 1; k <= 3; ++k) {
    int steps = 0;
    const double after = sum_after({0, k}, 1, &steps);
    const double rate = (before - after) / steps;
    if (rate > best_rate) {
      best_rate = rate;
      best = k;
    }
  }
  EXPECT_EQ(greedy[1], best);
  // At its own step count, never worse than the average of all 6 orders (each order taken at
  // the same step or at its end).
  int greedy_steps = 0;
  const double g = sum_after(greedy, 3, &greedy_steps);
  std::vector<int> perm{0, 1, 2, 3};
  double total = 0.0;
  int count = 0;
  do {
    Simulation t = s;
    std::vector<StepRecord> series{t.snapshot(tracked)};
    for (int p = 1; p <= 3; ++p)
      t.drive({nodes[static_cast<std::size_t>(perm[static_cast<std::size_t>(p)])]}, false, tracked,
              &series);
    total +=
        series[std::min<std::size_t>(static_cast<std::size_t>(greedy_steps), series.size() - 1)]
            .planned_trace_sum;
    ++count;
  } while (std::next_permutation(perm.begin() + 1, perm.end()));
  EXPECT_LE(g, total / count);
}

TEST(Backtrack, StopsEveryTwoMetresBackToTheStart) {
  std::vector<Eigen::Vector2d> traj;
  for (int k = 0; k <= 100; ++k) traj.emplace_back(0.1 * k, 0.0);  // 10 m along x
  const auto stops = backtrack_stops(traj, 2.0);
  ASSERT_EQ(stops.size(), 5u);
  EXPECT_NEAR(stops[0].x(), 8.0, 1e-9);
  EXPECT_NEAR(stops[3].x(), 2.0, 1e-9);
  EXPECT_NEAR(stops.back().x(), 0.0, 1e-9);
}

TEST(Study, SmallStudyIsDeterministicAcrossThreadCounts) {
  StudyOptions o;
  o.states = 1;
  o.runs = 2;
  o.controls = false;
  o.ga.generations = 300;
  StudyOptions o1 = o;
  o1.threads = 1;
  auto a = run_study(o), b = run_study(o1);
  ASSERT_TRUE(a.ok()) << a.status().message();
  ASSERT_TRUE(b.ok());
  ASSERT_EQ(a->executions.size(), b->executions.size());
  for (std::size_t k = 0; k < a->executions.size(); ++k) {
    EXPECT_EQ(a->executions[k].order, b->executions[k].order);
    EXPECT_EQ(a->executions[k].end_sum, b->executions[k].end_sum);
  }
  const StatePlan& sp = a->states[0];
  EXPECT_GT(sp.start_sum, 3.0);
  EXPECT_GT(sp.selection.positions.size(), 2u);
  for (const Execution& e : a->executions) {
    EXPECT_GT(e.min_eigenvalue, 0.0);
    EXPECT_LT(e.ratio, 1.0) << to_string(e.method);
    if (e.method != Method::kBacktrack) {
      EXPECT_TRUE(is_valid_route(e.order, static_cast<int>(sp.nodes.size())));
    }
  }
}

TEST(Study, BudgetsValidateAndACancelledStudySaysSo) {
  StudyOptions o;
  EXPECT_TRUE(o.validate().ok());
  for (double bad : {0.0, -1.0, std::nan("")}) {
    StudyOptions b = o;
    b.ga_seconds = bad;
    EXPECT_FALSE(b.validate().ok());
    b = o;
    b.local_seconds = bad;
    EXPECT_FALSE(b.validate().ok());
    b = o;
    b.coverage_seconds = bad;
    EXPECT_FALSE(b.validate().ok());
    OrderingOptions oo;
    oo.worst_seconds = bad;
    EXPECT_FALSE(oo.validate().ok());
  }
  EXPECT_TRUE(OrderingOptions().validate().ok());
  o.states = 1;
  o.runs = 1;
  o.controls = false;
  o.ga.generations = 50;
  std::atomic<bool> cancel{true};
  auto r = run_study(o, {}, StopCondition::never().with_cancel(&cancel));
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(r.status().cancelled()) << r.status().message();
}
