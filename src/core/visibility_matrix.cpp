#include "scantour/core/visibility_matrix.hpp"

#include <algorithm>
#include <numeric>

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

CoverageState::CoverageState(const VisibilityMatrix& m, Update rule)
    : m_(&m), rule_(rule), weights_(m.weights()), observed_(m.num_pois(), 0) {}

int CoverageState::choose(ViewpointId v) {
  int fresh = 0;
  for (PoiId p : m_->row(v)) {
    const bool was_observed = observed_[p.index()] != 0;
    if (!was_observed) {
      observed_[p.index()] = 1;
      ++num_observed_;
      ++fresh;
    }
    if (was_observed && rule_ == Update::kExact) continue;
    for (ViewpointId u : m_->column(p)) weights_[u.index()] = std::max(0, weights_[u.index()] - 1);
  }
  return fresh;
}

long CoverageState::total_weight() const {
  return std::accumulate(weights_.begin(), weights_.end(), 0L);
}

}  // namespace scantour
