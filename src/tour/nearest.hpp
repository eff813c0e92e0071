#pragma once
// Internal to tour/: the k nearest of a set of plane points, found with a uniform grid (the
// sparse covering search's candidate lists, the arc cache's sparse bound rows, the sparse bound).

#include <cstddef>
#include <vector>

#include "scantour/core/geometry.hpp"

namespace scantour::tour::detail {

/// For each point i of `points` listed in `pool` (or every point when `pool` is empty), the
/// indices of the (up to) `k` nearest other pool points, nearest first (ties by index), in row i
/// of a points.size() x k row-major array padded with -1 (rows of points not in the pool are all
/// -1). A grid of about two points a cell, searched ring by ring: O(n k) expected time for points
/// spread over an area, O(n k) memory; never a pairwise scan unless all points coincide.
/// `radius`, when given (size points.size()), receives for each pool point the distance to its
/// k-th nearest (infinity when fewer than k other pool points exist): every pool point not in its
/// row is at least that far.
std::vector<int> nearest_points(const std::vector<Vec2d>& points, const std::vector<int>& pool,
                                std::size_t k, std::vector<double>* radius = nullptr);

}  // namespace scantour::tour::detail
