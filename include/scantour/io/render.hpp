#pragma once
// Top-down pictures (PNG) of a scan and what scantour knows about it. The drawing is kept
// out of the algorithm layers: they hand over plain geometry.

#include <span>
#include <string>
#include <vector>

#include "scantour/core/geometry.hpp"
#include "scantour/core/scenario.hpp"
#include "scantour/core/status.hpp"

namespace scantour::io {

struct TopDownStyle {
  double pixels_per_metre = 20.0;
  double margin_m = 1.0;
  std::string title;
};

/// Draws the points seen from above (darker where more points stack up, i.e. walls), the
/// scenario's POIs (green, labelled) and start pose (blue arrow). Points are in the scan frame
/// less `origin`; the scenario is in the scan frame.
/// Returns the PNG file's bytes (deterministic for the same inputs).
Result<std::string> render_topdown_png(std::span<const Vec3f> points, const Vec3d& origin,
                                       const Scenario& scenario, const TopDownStyle& style);

}  // namespace scantour::io
