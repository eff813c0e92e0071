#include "scantour/motion/hybrid_astar.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <list>
#include <mutex>
#include <numbers>
#include <queue>
#include <stdexcept>
#include <unordered_map>

#include "distance_field.hpp"
#include "hybrid_search.hpp"
#include "scantour/core/timing.hpp"
#include "scantour/motion/curves.hpp"

namespace scantour::motion {
using detail::goal_headings;
using detail::GoalHeadings;
using detail::Search;

Status HybridAStarOptions::validate() const {
  if (heading_bins < 8 || heading_bins > 720)
    return Status::Invalid("hybrid A*: heading_bins must be 8 to 720");
  if (!(steer_factor >= 1.0) || !std::isfinite(steer_factor))
    return Status::Invalid("hybrid A*: steer_factor must be >= 1");
  if (!(gear_change_cost >= 0.0) || !std::isfinite(gear_change_cost))
    return Status::Invalid("hybrid A*: gear_change_cost must be >= 0");
  if (!(step >= 0.0) || !std::isfinite(step))
    return Status::Invalid("hybrid A*: step must be >= 0 (0: from the cell size)");
  if (!(sample_step >= 0.0) || !std::isfinite(sample_step))
    return Status::Invalid("hybrid A*: sample_step must be >= 0 (0: one cell)");
  if (!(analytic_near >= 0.0)) return Status::Invalid("hybrid A*: analytic_near must be >= 0");
  if (analytic_every < 1) return Status::Invalid("hybrid A*: analytic_every must be >= 1");
  if (!(heuristic_weight >= 1.0 && heuristic_weight <= 10.0))
    return Status::Invalid("hybrid A*: heuristic_weight must be within [1, 10]");
  if (max_nodes < 1) return Status::Invalid("hybrid A*: max_nodes must be >= 1");
  if (!(pocket_turns >= 0.0) || !std::isfinite(pocket_turns))
    return Status::Invalid("hybrid A*: pocket_turns must be >= 0");
  if (!(lower_bound_radius > 0.0))
    return Status::Invalid("hybrid A*: lower_bound_radius must be > 0 (m; infinity: no limit)");
  return Status::Ok();
}

/// The fields by root cell, most recently used first. `total` is the sum of the bytes recorded
/// per entry: a field's bytes are recorded when it is created and when a call that used it ends
/// (the only times it can have grown), so after every call has returned it is exact.
struct HybridAStar::FieldCache {
  struct Entry {
    std::uint64_t key;  ///< the root cell's index, times two, plus one for a 16-connected field
    std::shared_ptr<detail::DistanceField> field;
    std::size_t recorded;
  };
  std::mutex mutex;
  std::list<Entry> lru;
  std::unordered_map<std::uint64_t, std::list<Entry>::iterator> index;
  std::size_t total = 0;
  std::size_t created = 0, evicted = 0, peak_bytes = 0;
  /// Drops least recently used fields while over `budget`, keeping `keep` entries at least.
  void evict(std::size_t budget, std::size_t keep) {
    peak_bytes = std::max(peak_bytes, total);
    while (total > budget && lru.size() > keep) {
      total -= lru.back().recorded;
      index.erase(lru.back().key);
      lru.pop_back();
      ++evicted;
    }
  }
};

namespace {

/// Trims the cache when a call ends, if the field it used was created or grew meanwhile.
template <class Trim>
struct TrimWhenGrown {
  const detail::DistanceField& field;
  bool created;
  Trim trim;
  std::size_t bytes_before = field.bytes();
  ~TrimWhenGrown() {
    if (created || field.bytes() != bytes_before) trim();
  }
};
template <class Trim>
TrimWhenGrown(const detail::DistanceField&, bool, Trim) -> TrimWhenGrown<Trim>;

}  // namespace

HybridAStar::HybridAStar(const density::NavigabilityGrid& grid, const VehicleParams& vehicle,
                         const HybridAStarOptions& options)
    : grid_(&grid),
      vehicle_(vehicle),
      opt_(options),
      checker_(grid, vehicle, options.heading_bins),
      context_(std::make_unique<detail::FieldContext>(grid)),
      cache_(std::make_unique<FieldCache>()) {
  const double r = grid.geometry().resolution;
  if (opt_.step <= 0.0) opt_.step = std::max(0.2, 1.5 * std::sqrt(2.0) * r);
  if (opt_.sample_step <= 0.0) opt_.sample_step = r;
}

HybridAStar::~HybridAStar() = default;

namespace {
std::uint64_t field_key(const GridGeometry& g, int i, int j, bool sixteen) {
  return 2 * static_cast<std::uint64_t>(g.index(i, j)) + (sixteen ? 1 : 0);
}
}  // namespace

std::shared_ptr<detail::DistanceField> HybridAStar::field_for(int i, int j, bool& created,
                                                              bool sixteen) const {
  created = false;
  const auto key = field_key(grid_->geometry(), i, j, sixteen);
  std::lock_guard<std::mutex> lock(cache_->mutex);
  if (auto it = cache_->index.find(key); it != cache_->index.end()) {
    cache_->lru.splice(cache_->lru.begin(), cache_->lru, it->second);
    return it->second->field;
  }
  auto field = std::make_shared<detail::DistanceField>(*context_, i, j, sixteen);
  cache_->lru.push_front({key, field, field->bytes()});
  cache_->index.emplace(key, cache_->lru.begin());
  cache_->total += field->bytes();
  ++cache_->created;
  created = true;
  cache_->evict(opt_.heuristic_cache_bytes, 1);  // make room, keeping the new one
  return field;
}

void HybridAStar::trim_cache(const detail::DistanceField& used) const {
  const auto key = field_key(grid_->geometry(), used.root_i(), used.root_j(), used.sixteen());
  std::lock_guard<std::mutex> lock(cache_->mutex);
  if (auto it = cache_->index.find(key);
      it != cache_->index.end() && it->second->field.get() == &used) {
    const std::size_t now = used.bytes();
    cache_->total += now - it->second->recorded;  // modulo 2^64: the difference either way
    it->second->recorded = now;
  }
  cache_->evict(opt_.heuristic_cache_bytes, 0);
}

HeuristicCacheStats HybridAStar::heuristic_cache_stats() const {
  std::lock_guard<std::mutex> lock(cache_->mutex);
  HeuristicCacheStats s;
  for (const auto& e : cache_->lru) {
    s.bytes += e.field->bytes();
    s.settled_cells += e.field->settled_cells();
  }
  s.fields = cache_->lru.size();
  s.created = cache_->created;
  s.evicted = cache_->evicted;
  s.peak_bytes = std::max(cache_->peak_bytes, cache_->total);
  s.pooled_bytes = context_->pooled_bytes();
  s.tile_bytes = context_->slab_bytes();
  return s;
}

double HybridAStar::grid_distance(const Vec2d& goal, const Vec2d& at) const {
  const GridGeometry& g = grid_->geometry();
  const auto gc = g.cell_of(goal.x(), goal.y());
  const auto ac = g.cell_of(at.x(), at.y());
  if (!gc || !ac) return INFINITY;
  bool created;
  const auto field = field_for(gc->first, gc->second, created);
  TrimWhenGrown guard{*field, created, [this, &field] { trim_cache(*field); }};
  return field->distance(ac->first, ac->second);
}

double HybridAStar::bound_from(detail::DistanceField& field, const Vec2d& from,
                               const Vec2d& to) const {
  const double euclid = (to - from).norm();
  const GridGeometry& g = grid_->geometry();
  const auto c = g.cell_of(to.x(), to.y());
  if (!c) return euclid;
  const double radius = opt_.lower_bound_radius;
  const auto [ti, tj] = *c;
  if (euclid > radius) {
    // min(geodesic, radius) <= radius < euclid: the bound is the straight line, if connected at
    // all (the same number the general case below gives, without looking at the field).
    return context_->connected(field.root_i(), field.root_j(), ti, tj) ? euclid : INFINITY;
  }
  double d;
  if (ti == field.root_i() && tj == field.root_j()) {
    d = 0.0;
  } else if (context_->is_passable(ti, tj)) {
    d = field.truncated(ti, tj, radius);
  } else if (!context_->is_passable(field.root_i(), field.root_j())) {
    // Both ends off passable ground (and apart): plan() finds no arc either way.
    return INFINITY;
  } else {
    // The target is off passable ground: the field from it would step to a passable
    // neighbour first (one of the 16, a long step where it is open); by symmetry, the least
    // neighbour distance plus that step.
    d = INFINITY;
    for (int dj = -2; dj <= 2; ++dj)
      for (int di = -2; di <= 2; ++di) {
        const int ni = ti + di, nj = tj + dj;
        const bool along = std::abs(di) + std::abs(dj) == 3;  // a long step
        if ((std::abs(di) > 1 || std::abs(dj) > 1) && !along) continue;
        if ((!di && !dj) || !g.contains(ni, nj) || !context_->is_passable(ni, nj)) continue;
        if (along && !detail::DistanceField::long_step_open(*context_, ti, tj, di, dj)) continue;
        const double dn = field.truncated(ni, nj, radius);
        if (!std::isfinite(dn)) continue;
        const float w = along ? context_->knight : (di && dj) ? context_->diag : context_->step;
        const double via = dn < radius ? static_cast<double>(static_cast<float>(dn) + w) : radius;
        d = std::min(d, std::min(via, radius));
      }
  }
  if (!std::isfinite(d)) return INFINITY;
  // 1 / cos(atan(1/2) / 2): the most a 16-connected grid way exceeds the straight line (at
  // 13.3 degrees off an axis, halfway between the straight and the long step; docs/algorithms.md).
  constexpr double kSixteenExcess = 1.0274862967460157;
  return std::max(euclid, (d - 2.0 * std::sqrt(2.0) * g.resolution) / kSixteenExcess);
}

double HybridAStar::lower_bound(const Vec2d& from, const Vec2d& to) const {
  const GridGeometry& g = grid_->geometry();
  const auto c = g.cell_of(from.x(), from.y());
  const double euclid = (to - from).norm();
  if (!c) return euclid;
  if (euclid > opt_.lower_bound_radius) {
    // As bound_from() would say, without a field.
    const auto t = g.cell_of(to.x(), to.y());
    if (!t) return euclid;
    return context_->connected(c->first, c->second, t->first, t->second) ? euclid : INFINITY;
  }
  bool created;
  const auto field = field_for(c->first, c->second, created, /*sixteen=*/true);
  TrimWhenGrown guard{*field, created, [this, &field] { trim_cache(*field); }};
  return bound_from(*field, from, to);
}

void HybridAStar::lower_bounds(const Vec2d& from, std::span<const Vec2d> targets,
                               std::span<double> out) const {
  if (targets.size() != out.size())
    throw std::invalid_argument("HybridAStar::lower_bounds: targets and out differ in size");
  const GridGeometry& g = grid_->geometry();
  const auto c = g.cell_of(from.x(), from.y());
  if (!c) {
    for (std::size_t k = 0; k < targets.size(); ++k) out[k] = (targets[k] - from).norm();
    return;
  }
  bool created;
  const auto field = field_for(c->first, c->second, created, /*sixteen=*/true);
  TrimWhenGrown guard{*field, created, [this, &field] { trim_cache(*field); }};
  field->grow_to(opt_.lower_bound_radius);
  for (std::size_t k = 0; k < targets.size(); ++k) out[k] = bound_from(*field, from, targets[k]);
}

double HybridAStar::pocket_escape() const {
  return opt_.pocket_turns * vehicle_.min_turning_radius + 2.0 * vehicle_.length;
}

std::optional<std::size_t> HybridAStar::pocket(const std::vector<double>& yaws, const Vec2d& at,
                                               const Pose2& start, std::size_t max_expansions,
                                               const StopCondition& stop,
                                               std::vector<std::uint32_t>* covered,
                                               const EscapeMemo* known,
                                               std::vector<std::int64_t>* reached) const {
  if (!vehicle_.can_reverse || max_expansions == 0 || yaws.empty()) return std::nullopt;
  // Every drive reversed is a drive when the vehicle may reverse (gears swapped, the same
  // curves), so a search from `at` that runs out of poses without meeting the start pose leaves
  // no drive from the start to `at`. The reverse limit is left out: more moves, so a pocket
  // without it is one with it.
  VehicleParams v = vehicle_;
  v.max_reverse.reset();
  const ArcQuery back{Pose2{at.x(), at.y(), yaws.front()}, Vec2d(start.x, start.y), start.yaw};
  const GoalHeadings to_start = goal_headings(back, checker_, opt_.heading_bins);
  if (to_start.free_yaws.empty()) return std::nullopt;
  std::vector<Pose2> more;
  for (std::size_t k = 1; k < yaws.size(); ++k) more.push_back({at.x(), at.y(), yaws[k]});
  Search search(grid_->geometry(), checker_, opt_, v, back, nullptr, to_start, more,
                pocket_escape(), known);
  const Search::Outcome outcome = search.run(stop.with_iterations(max_expansions));
  if (outcome == Search::Outcome::kExhausted) {
    if (covered) *covered = search.covered_cells();
    return search.expansions();
  }
  if (reached && (search.escaped() || outcome == Search::Outcome::kFound))
    search.reached_states(*reached);
  return std::nullopt;
}

std::optional<std::size_t> HybridAStar::shut_in(const Vec2d& at, const Pose2& start,
                                                std::size_t max_expansions,
                                                const StopCondition& stop,
                                                std::vector<std::uint32_t>* covered,
                                                const EscapeMemo* known,
                                                std::vector<std::int64_t>* reached) const {
  const GoalHeadings free =
      goal_headings(ArcQuery{start, at, std::nullopt}, checker_, opt_.heading_bins);
  return pocket(free.free_yaws, at, start, max_expansions, stop, covered, known, reached);
}

ArcResult HybridAStar::plan(const ArcQuery& query, const StopCondition& stop) const {
  // Headings within (-pi, pi], whatever the caller gave (OMPL's Reeds-Shepp asserts on others).
  ArcQuery q = query;
  q.from.yaw = wrap_angle(q.from.yaw);
  if (q.to_yaw) q.to_yaw = wrap_angle(*q.to_yaw);
  const auto t0 = std::chrono::steady_clock::now();
  ArcResult res;
  auto finish = [&](ArcStatus s, std::string msg) {
    res.status = s;
    res.message = std::move(msg);
    res.seconds = seconds_since(t0);
    return res;
  };
  if (!std::isfinite(q.from.x) || !std::isfinite(q.from.y) || !std::isfinite(q.from.yaw) ||
      !q.to.allFinite() || (q.to_yaw && !std::isfinite(*q.to_yaw)))
    return finish(ArcStatus::kStartInCollision, "the query holds a non-finite number");
  const GridGeometry& g = grid_->geometry();
  if (!checker_.free(q.from.x, q.from.y, q.from.yaw))
    return finish(ArcStatus::kStartInCollision, "the vehicle does not fit at the start pose");
  // The goal must have a collision-free pose: with a free heading, some bin.
  const GoalHeadings goal = goal_headings(q, checker_, opt_.heading_bins);
  if (goal.free_yaws.empty())
    return finish(ArcStatus::kGoalInCollision, "the vehicle fits at the goal in no heading");
  const auto goal_cell = g.cell_of(q.to.x(), q.to.y());
  const auto start_cell = g.cell_of(q.from.x, q.from.y);
  if (!goal_cell || !start_cell)
    return finish(ArcStatus::kGoalInCollision, "the goal lies outside the map");
  // The goal's 2-D field, grown as the search reads it; known at once not to reach the start
  // when the two lie in different components.
  bool created;
  const auto h2d = field_for(goal_cell->first, goal_cell->second, created);
  TrimWhenGrown guard{*h2d, created, [this, &h2d] { trim_cache(*h2d); }};
  if (!h2d->reachable(start_cell->first, start_cell->second))
    return finish(ArcStatus::kExhausted,
                  "the goal is not connected to the start on passable ground");

  Search search(g, checker_, opt_, vehicle_, q, h2d.get(), goal);
  Search::Outcome outcome = search.run(stop, opt_.pocket_after);
  if (outcome == Search::Outcome::kPaused) {
    // A hard arc: before spending the rest of its budget, is the goal in a pocket?
    if (const auto n = pocket(goal.free_yaws, q.to, q.from, opt_.pocket_expansions, stop)) {
      res.expansions = search.expansions() + *n;
      return finish(ArcStatus::kExhausted,
                    "searched from the goal back to the start, the vehicle runs out of poses "
                    "after " +
                        std::to_string(*n) +
                        " expansions: it cannot drive into the goal's place (its turning radius "
                        "and footprint do not fit the way in)");
    }
    outcome = search.run(stop);
  }
  res.expansions = search.expansions();
  if (outcome == Search::Outcome::kStopped)
    return finish(ArcStatus::kBudgetSpent, "the search was stopped after " +
                                               std::to_string(res.expansions) +
                                               " expansions without reaching the goal");
  if (outcome == Search::Outcome::kExhausted)
    return finish(ArcStatus::kExhausted, "the reachable search space holds no way to the goal");
  search.rebuild(res);
  return finish(ArcStatus::kFound, "");
}

}  // namespace scantour::motion
