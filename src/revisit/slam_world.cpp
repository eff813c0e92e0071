// The simulated world of the revisit study (landmarks on a jittered grid) and the simulator
// that drives the true robot, senses and runs the filter (ekf_slam.cpp) along the way.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "scantour/revisit/ekf_slam.hpp"
#include "slam_detail.hpp"

namespace scantour::revisit {

Status WorldOptions::validate() const {
  for (auto [n, v] : {std::pair{"half_size", half_size}, {"spacing", spacing}})
    if (Status s = detail::positive_finite("world options", n, v); !s.ok()) return s;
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

}  // namespace scantour::revisit
