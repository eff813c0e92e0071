#pragma once
// Internal to src/revisit: helpers the EKF-SLAM filter (ekf_slam.cpp), the simulated world
// (slam_world.cpp) and the consistency checks (slam_consistency.cpp) share.

#include <cmath>
#include <numbers>
#include <string>

#include "scantour/core/status.hpp"

namespace scantour::revisit::detail {

/// Ok when `v` is positive and finite; else "WHAT: NAME = V must be positive and finite".
inline Status positive_finite(const char* what, const char* name, double v) {
  if (!std::isfinite(v) || v <= 0.0)
    return Status::Invalid(std::string(what) + ": " + name + " = " + std::to_string(v) +
                           " must be positive and finite");
  return Status::Ok();
}

/// Wraps an angle to (-pi, pi] like core's wrap_angle (both send -pi and pi to pi), but through
/// fmod(a + pi, 2 pi) - pi, so a + pi rounds first: for most inputs the result differs from
/// core's in the last bits (core's returns angles already in (-pi, pi] unchanged; this one sends
/// the doubles just below pi to pi and -0 to +0). The study's published numbers were made with
/// this rounding, and its outputs are kept byte-identical, so the filter keeps it under its own
/// name rather than shadowing core's wrap_angle.
inline double wrap_angle_shifted(double a) {
  a = std::fmod(a + std::numbers::pi, 2.0 * std::numbers::pi);
  if (a <= 0.0) a += 2.0 * std::numbers::pi;
  return a - std::numbers::pi;
}

/// The standard normal quantile: the z with P(Z < z) = p, by bisection on erfc (200 halvings of
/// [-10, 10]); shared by the chi-square bounds and the ordering benchmark's intervals.
inline double normal_quantile(double p) {
  double lo = -10.0, hi = 10.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (0.5 * std::erfc(-mid / std::numbers::sqrt2) < p)
      lo = mid;
    else
      hi = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace scantour::revisit::detail
