#include "scantour/tour/arc_cache.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>

#include "nearest.hpp"

namespace scantour::tour {

ArcCache::ArcCache(std::shared_ptr<const ArcPlanner> planner, std::vector<Vec2d> nodes,
                   int heading_bins, BoundRows rows)
    : planner_(std::move(planner)),
      nodes_(std::move(nodes)),
      bins_(std::max(1, heading_bins)),
      rows_(new std::atomic<const double*>[nodes_.size()]),
      row_store_(nodes_.size()),
      row_in_flight_(nodes_.size(), 0) {
  for (std::size_t k = 0; k < nodes_.size(); ++k)
    rows_[k].store(nullptr, std::memory_order_relaxed);
  const bool sparse =
      rows == BoundRows::kSparse || (rows == BoundRows::kAuto && nodes_.size() > kSparseRowNodes);
  if (sparse) {
    width_ = std::min(kSparseRowWidth, std::max<std::size_t>(nodes_.size(), 2) - 1);
    near_ = detail::nearest_points(nodes_, {}, width_);
  }
}

long ArcCache::entry(std::size_t from, std::size_t to) const {
  const int* row = &near_[from * width_];
  for (std::size_t t = 0; t < width_ && row[t] >= 0; ++t)
    if (static_cast<std::size_t>(row[t]) == to) return static_cast<long>(t);
  return -1;
}

double ArcCache::lower_bound(NodeIndex from, NodeIndex to) const {
  if (from == to) return 0.0;
  const double* row = rows_[from.index()].load(std::memory_order_acquire);
  if (!row) row = fill_row(from.index());
  if (!width_) return row[to.index()];
  if (const long t = entry(from.index(), to.index()); t >= 0)
    return row[static_cast<std::size_t>(t)];
  return planner_->lower_bound(nodes_[from.index()], nodes_[to.index()]);
}

std::optional<double> ArcCache::known_lower_bound(NodeIndex from, NodeIndex to) const {
  if (from == to) return 0.0;
  const double* row = rows_[from.index()].load(std::memory_order_acquire);
  if (!row) return std::nullopt;
  if (!width_) return row[to.index()];
  if (const long t = entry(from.index(), to.index()); t >= 0)
    return row[static_cast<std::size_t>(t)];
  return std::nullopt;
}

const double* ArcCache::fill_row(std::size_t from) const {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    if (const double* row = rows_[from].load(std::memory_order_relaxed)) return row;
    if (!row_in_flight_[from]) break;
    row_cv_.wait(lock);  // another thread fills this row: take its result
  }
  row_in_flight_[from] = 1;
  lock.unlock();
  const std::size_t len = width_ ? width_ : nodes_.size();
  auto row = std::make_unique<double[]>(len);
  try {
    if (width_) {
      // The nearest only (past a short list's end: the node itself, bound 0).
      std::vector<Vec2d> to(width_, nodes_[from]);
      for (std::size_t t = 0; t < width_; ++t)
        if (const int u = near_[from * width_ + t]; u >= 0)
          to[t] = nodes_[static_cast<std::size_t>(u)];
      planner_->lower_bounds(nodes_[from], to, std::span<double>(row.get(), len));
    } else {
      planner_->lower_bounds(nodes_[from], nodes_, std::span<double>(row.get(), len));
    }
  } catch (...) {
    lock.lock();
    row_in_flight_[from] = 0;
    row_cv_.notify_all();
    throw;
  }
  if (!width_) row[from] = 0.0;
  lock.lock();
  const double* published = row.get();
  row_store_[from] = std::move(row);
  rows_[from].store(published, std::memory_order_release);
  row_in_flight_[from] = 0;
  ++filled_rows_;
  row_cv_.notify_all();
  return published;
}

std::size_t ArcCache::bound_rows() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return filled_rows_;
}

int ArcCache::bin_of(double yaw) const {
  const double t = wrap_angle(yaw) + std::numbers::pi;  // (0, 2 pi]
  int b = static_cast<int>(std::floor(t / (2 * std::numbers::pi) * bins_ + 0.5));
  return ((b % bins_) + bins_) % bins_;
}

double ArcCache::bin_heading(double yaw) const {
  return wrap_angle(bin_of(yaw) * 2 * std::numbers::pi / bins_ - std::numbers::pi);
}

std::shared_ptr<const ArcResult> ArcCache::arc(NodeIndex from, double yaw, NodeIndex to,
                                               const StopCondition& stop) {
  const std::uint64_t key =
      (static_cast<std::uint64_t>(static_cast<std::uint32_t>(from.value)) << 40) |
      (static_cast<std::uint64_t>(bin_of(yaw)) << 24) | static_cast<std::uint32_t>(to.value);
  const Vec2d& a = nodes_[from.index()];
  return lookup_or_plan(
      key, ArcQuery{{a.x(), a.y(), bin_heading(yaw)}, nodes_[to.index()], std::nullopt}, stop);
}

std::shared_ptr<const ArcResult> ArcCache::arc_from_pose(const Pose2& from, int start_id,
                                                         NodeIndex to, const StopCondition& stop) {
  const std::uint64_t key =
      (std::uint64_t{1} << 63) |
      (static_cast<std::uint64_t>(static_cast<std::uint32_t>(start_id)) << 24) |
      static_cast<std::uint32_t>(to.value);
  return lookup_or_plan(key, ArcQuery{from, nodes_[to.index()], std::nullopt}, stop);
}

std::shared_ptr<const ArcResult> ArcCache::lookup_or_plan(std::uint64_t key, const ArcQuery& q,
                                                          const StopCondition& stop) {
  std::unique_lock<std::mutex> lock(mutex_);
  const bool seen = !asked_.insert(key).second;
  while (true) {
    if (auto it = cache_.find(key);
        it != cache_.end() && (it->second->status != ArcStatus::kBudgetSpent ||
                               stop.max_iterations() <= it->second->expansions)) {
      hits_ += seen;
      return it->second;
    }
    if (!in_flight_.count(key)) {
      // Offered before (a stored arc table): taken as if planned now.
      if (auto off = offered_.find(key); off != offered_.end()) {
        auto [it, fresh] = cache_.insert_or_assign(key, std::move(off->second));
        (void)fresh;
        offered_.erase(off);
        ++offered_used_;
        hits_ += seen;
        return it->second;
      }
      break;
    }
    planned_cv_.wait(lock);  // another thread plans this key: take its result
  }
  in_flight_.insert(key);
  lock.unlock();
  std::shared_ptr<const ArcResult> result;
  try {
    result = std::make_shared<const ArcResult>(planner_->plan(q, stop));
  } catch (...) {
    lock.lock();
    in_flight_.erase(key);
    planned_cv_.notify_all();
    throw;
  }
  lock.lock();
  in_flight_.erase(key);
  auto [it, fresh] = cache_.emplace(key, result);
  if (!fresh) it->second = result;  // a larger budget than the one spent before
  planned_cv_.notify_all();
  hits_ += seen;
  return it->second;
}

std::size_t ArcCache::planned() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return asked_.size();
}

std::vector<ArcCache::KeyedArc> ArcCache::planned_arcs(bool with_offered) const {
  std::vector<KeyedArc> out;
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto* m : {&cache_, &offered_}) {
    if (m == &offered_ && !with_offered) continue;
    for (const auto& [key, arc] : *m)
      if (arc && arc->status != ArcStatus::kBudgetSpent) out.emplace_back(key, arc);
  }
  std::sort(out.begin(), out.end(),
            [](const KeyedArc& a, const KeyedArc& b) { return a.first < b.first; });
  return out;
}

void ArcCache::offer(std::vector<KeyedArc> arcs) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& [key, arc] : arcs)
    if (arc && !cache_.count(key)) offered_.insert_or_assign(key, std::move(arc));
}

std::size_t ArcCache::offered_used() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return offered_used_;
}

void ArcCache::key_parts(std::uint64_t key, int& from, int& bin, int& to) {
  from = static_cast<int>((key >> 40) & 0x7fffff);
  bin = static_cast<int>((key >> 24) & 0xffff);
  to = static_cast<int>(key & 0xffffff);
}

std::size_t ArcCache::hits() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return hits_;
}

}  // namespace scantour::tour
