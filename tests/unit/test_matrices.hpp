#pragma once
// Random cost matrices for the solver tests (the ATSP solvers and the revisit planner's).

#include <cstddef>
#include <vector>

#include "scantour/core/random.hpp"

namespace scantour::test {

/// An n x n matrix of costs uniform in [1, 100), the diagonal included (the solvers ignore it).
inline std::vector<std::vector<double>> random_asymmetric(Rng& rng, int n) {
  std::vector<std::vector<double>> c(static_cast<std::size_t>(n),
                                     std::vector<double>(static_cast<std::size_t>(n), 0.0));
  for (auto& row : c)
    for (auto& v : row) v = rng.uniform(1.0, 100.0);
  return c;
}

}  // namespace scantour::test
