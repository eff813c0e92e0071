#pragma once
// A covering-tour instance of city scale without an n x n anything (the sparse search's tests
// and bench_sparse): viewpoints along a grid of streets, each POI seen by a few viewpoints near
// one another. Deterministic in its seed.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "../../src/tour/nearest.hpp"
#include "scantour/core/random.hpp"
#include "scantour/core/visibility_matrix.hpp"

namespace scantour::test {

struct CoveringCity {
  std::vector<Vec2d> nodes;  ///< node 0: the start; node v + 1: viewpoint v
  VisibilityMatrix vis;
  double side = 0.0;  ///< m, the square's side
};

/// `viewpoints` viewpoints about `spacing` m apart along streets `block` m apart (both ways,
/// jittered by up to 2 m across the street); `pois` POIs, each seen by `seers` distinct
/// viewpoints among a random viewpoint and its 7 nearest. The start: the street corner nearest
/// the centre.
inline CoveringCity covering_city(std::uint64_t seed, int viewpoints, int pois, int seers,
                                  double spacing = 10.0, double block = 80.0) {
  Rng rng(seed);
  CoveringCity c;
  const double length = static_cast<double>(viewpoints) * spacing;
  const int streets = std::max(1, static_cast<int>(std::ceil(std::sqrt(length / (2.0 * block)))));
  c.side = streets * block;
  const double mid = std::round(streets / 2.0) * block;
  c.nodes.emplace_back(mid, mid);
  for (int v = 0; v < viewpoints; ++v) {
    const double along = rng.uniform(0.0, c.side);
    const double across =
        static_cast<double>(rng.below(static_cast<std::uint64_t>(streets) + 1)) * block +
        rng.uniform(-2.0, 2.0);
    if (rng.below(2) == 0)
      c.nodes.emplace_back(along, across);
    else
      c.nodes.emplace_back(across, along);
  }
  std::vector<Vec2d> vp(c.nodes.begin() + 1, c.nodes.end());
  constexpr std::size_t k = 7;
  const std::vector<int> near = tour::detail::nearest_points(vp, {}, k);
  std::vector<std::vector<PoiId>> rows(static_cast<std::size_t>(viewpoints));
  for (int q = 0; q < pois; ++q) {
    const std::size_t a = rng.below(static_cast<std::uint64_t>(viewpoints));
    std::vector<int> from = {static_cast<int>(a)};
    for (std::size_t t = 0; t < k; ++t)
      if (near[a * k + t] >= 0) from.push_back(near[a * k + t]);
    for (int s = 0; s < seers && !from.empty(); ++s) {
      const std::size_t pick = rng.below(from.size());
      rows[static_cast<std::size_t>(from[pick])].push_back(PoiId(static_cast<std::size_t>(q)));
      from.erase(from.begin() + static_cast<std::ptrdiff_t>(pick));
    }
  }
  c.vis = VisibilityMatrix(static_cast<std::size_t>(pois), std::move(rows));
  return c;
}

}  // namespace scantour::test
