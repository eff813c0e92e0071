#pragma once
// The visibility matrix of Gehrung et al.: rows are viewpoints, columns POIs; entry (v, p) is 1
// when POI p is observed from viewpoint v. Stored sparse both ways (rows and columns), since a
// viewpoint sees few of many POIs. The weights' update (the paper's Algorithm 2) is the tour
// layer's: CoverageState in tour/coverage_state.hpp.

#include <span>
#include <vector>

#include "scantour/core/ids.hpp"

namespace scantour {

class VisibilityMatrix {
 public:
  VisibilityMatrix() = default;
  /// `rows[v]` lists the POIs viewpoint v sees (any order, duplicates removed).
  VisibilityMatrix(std::size_t num_pois, std::vector<std::vector<PoiId>> rows);

  std::size_t num_viewpoints() const { return rows_.size(); }
  std::size_t num_pois() const { return cols_.size(); }
  std::span<const PoiId> row(ViewpointId v) const { return rows_[v.index()]; }
  std::span<const ViewpointId> column(PoiId p) const { return cols_[p.index()]; }
  bool sees(ViewpointId v, PoiId p) const;
  std::size_t nonzeros() const { return nnz_; }

  /// Row sums: how many POIs each viewpoint sees.
  std::vector<int> weights() const;

 private:
  std::vector<std::vector<PoiId>> rows_;        // sorted
  std::vector<std::vector<ViewpointId>> cols_;  // sorted
  std::size_t nnz_ = 0;
};

}  // namespace scantour
