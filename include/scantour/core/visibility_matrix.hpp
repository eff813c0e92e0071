#pragma once
// The visibility matrix of Gehrung et al.: rows are viewpoints, columns POIs; entry (v, p) is 1
// when POI p is observed from viewpoint v. Stored sparse both ways (rows and columns), since a
// viewpoint sees few of many POIs. The weights vector and its update (the paper's Algorithm 2)
// live here too, so that the tour layer needs nothing but core.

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

/// The state of the paper's Algorithm 2: weights of every viewpoint (how many still-unobserved
/// POIs it would observe) and which POIs are observed.
class CoverageState {
 public:
  /// How weights fall when a viewpoint is chosen.
  enum class Update {
    /// The paper's Algorithm 2 as printed: subtract the column of every POI the chosen
    /// viewpoint sees, observed before or not, floor 0. A POI seen twice is subtracted twice, so
    /// a weight can fall below the number of unobserved POIs its viewpoint still sees.
    kPaper,
    /// Subtract only the columns of POIs observed for the first time: every weight stays equal
    /// to the number of unobserved POIs its viewpoint sees.
    kExact,
  };

  explicit CoverageState(const VisibilityMatrix& m, Update rule = Update::kExact);

  /// Visits viewpoint v: every POI it sees becomes observed and the weights fall by `rule`.
  /// Returns how many POIs v newly observed.
  int choose(ViewpointId v);

  int weight(ViewpointId v) const { return weights_[v.index()]; }
  const std::vector<int>& weights() const { return weights_; }
  bool observed(PoiId p) const { return observed_[p.index()] != 0; }
  long total_weight() const;
  std::size_t num_observed() const { return num_observed_; }

 private:
  const VisibilityMatrix* m_;
  Update rule_;
  std::vector<int> weights_;
  std::vector<char> observed_;
  std::size_t num_observed_ = 0;
};

}  // namespace scantour
