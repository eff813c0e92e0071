#pragma once
// Internal to src/revisit: the angle wrap the EKF-SLAM world, filter and NEES code use.

#include <cmath>
#include <numbers>

namespace scantour::revisit::detail {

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

}  // namespace scantour::revisit::detail
