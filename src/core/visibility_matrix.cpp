#include "scantour/core/visibility_matrix.hpp"

#include <algorithm>

namespace scantour {

VisibilityMatrix::VisibilityMatrix(std::size_t num_pois, std::vector<std::vector<PoiId>> rows)
    : rows_(std::move(rows)), cols_(num_pois) {
  for (std::size_t v = 0; v < rows_.size(); ++v) {
    auto& r = rows_[v];
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
    for (PoiId p : r) cols_[p.index()].push_back(ViewpointId(v));
    nnz_ += r.size();
  }
}

bool VisibilityMatrix::sees(ViewpointId v, PoiId p) const {
  const auto& r = rows_[v.index()];
  return std::binary_search(r.begin(), r.end(), p);
}

std::vector<int> VisibilityMatrix::weights() const {
  std::vector<int> w(rows_.size());
  for (std::size_t v = 0; v < rows_.size(); ++v) w[v] = static_cast<int>(rows_[v].size());
  return w;
}

}  // namespace scantour
