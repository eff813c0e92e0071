#include "scantour/motion/hybrid_astar.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <queue>

#include "scantour/motion/curves.hpp"

namespace scantour::motion {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

struct Node {
  Pose2 pose;
  double g = 0.0;
  std::int32_t parent = -1;
  std::int8_t primitive = 0;  ///< the motion primitive that led here
  bool reverse = false;
};

}  // namespace

Status HybridAStarOptions::validate() const {
  if (heading_bins < 8 || heading_bins > 720)
    return Status::Invalid("hybrid A*: heading_bins must be 8 to 720");
  if (!(reverse_factor >= 1.0) || !(steer_factor >= 1.0) || !(gear_change_cost >= 0.0))
    return Status::Invalid("hybrid A*: penalty factors must be >= 1 and the gear change cost >= 0");
  if (!(step >= 0.0) || !(sample_step >= 0.0))
    return Status::Invalid("hybrid A*: steps must be >= 0");
  if (analytic_every < 1) return Status::Invalid("hybrid A*: analytic_every must be >= 1");
  if (!(heuristic_weight >= 1.0 && heuristic_weight <= 10.0))
    return Status::Invalid("hybrid A*: heuristic_weight must be within [1, 10]");
  return Status::Ok();
}

/// Dijkstra distances (m) from the goal cell over the passable cells, 8-connected.
struct HybridAStar::Heuristic2D {
  std::vector<float> dist;
};

HybridAStar::HybridAStar(const density::NavigabilityGrid& grid, const VehicleParams& vehicle,
                         const HybridAStarOptions& options)
    : grid_(&grid),
      vehicle_(vehicle),
      opt_(options),
      checker_(grid, vehicle, options.heading_bins) {
  const double r = grid.geometry().resolution;
  if (opt_.step <= 0.0) opt_.step = std::max(0.2, 1.5 * std::sqrt(2.0) * r);
  if (opt_.sample_step <= 0.0) opt_.sample_step = r;
}

HybridAStar::~HybridAStar() = default;

std::shared_ptr<const HybridAStar::Heuristic2D> HybridAStar::heuristic_for(
    const Vec2d& goal) const {
  const GridGeometry& g = grid_->geometry();
  const auto cell = g.cell_of(goal.x(), goal.y());
  if (!cell) return nullptr;
  const std::size_t key = g.index(cell->first, cell->second);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto it = heuristics_.find(key); it != heuristics_.end()) return it->second;
  }
  auto h = std::make_shared<Heuristic2D>();
  h->dist.assign(g.size(), INFINITY);
  using Item = std::pair<float, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> pq;
  h->dist[key] = 0.0f;
  pq.emplace(0.0f, static_cast<std::uint32_t>(key));
  const float r = static_cast<float>(g.resolution);
  const float diag = r * std::sqrt(2.0f);
  while (!pq.empty()) {
    auto [d, k] = pq.top();
    pq.pop();
    if (d > h->dist[k]) continue;
    const int i = static_cast<int>(k % static_cast<std::uint32_t>(g.width)),
              j = static_cast<int>(k / static_cast<std::uint32_t>(g.width));
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        if (!di && !dj) continue;
        const int ni = i + di, nj = j + dj;
        if (!g.contains(ni, nj) || !grid_->passable(ni, nj)) continue;
        const float nd = d + ((di && dj) ? diag : r);
        const std::size_t nk = g.index(ni, nj);
        if (nd < h->dist[nk]) {
          h->dist[nk] = nd;
          pq.emplace(nd, static_cast<std::uint32_t>(nk));
        }
      }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  return heuristics_.emplace(key, std::move(h)).first->second;
}

double HybridAStar::lower_bound(const Vec2d& from, const Vec2d& to) const {
  const double euclid = (to - from).norm();
  const GridGeometry& g = grid_->geometry();
  const auto h = heuristic_for(to);
  const auto c = g.cell_of(from.x(), from.y());
  if (!h || !c) return euclid;
  const double d = h->dist[g.index(c->first, c->second)];
  if (!std::isfinite(d)) return INFINITY;
  // sqrt(4 - 2 sqrt(2)): the most an octile distance exceeds the straight line (at 22.5 deg).
  constexpr double kOctileExcess = 1.0823922002923938;
  return std::max(euclid, (d - 2.0 * std::sqrt(2.0) * g.resolution) / kOctileExcess);
}

ArcResult HybridAStar::plan(const ArcQuery& q, const StopCondition& stop) const {
  const auto t0 = std::chrono::steady_clock::now();
  ArcResult res;
  auto finish = [&](ArcStatus s, std::string msg) {
    res.status = s;
    res.message = std::move(msg);
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
  };
  if (!std::isfinite(q.from.x) || !std::isfinite(q.from.y) || !std::isfinite(q.from.yaw) ||
      !q.to.allFinite() || (q.to_yaw && !std::isfinite(*q.to_yaw)))
    return finish(ArcStatus::kStartInCollision, "the query holds a non-finite number");
  const GridGeometry& g = grid_->geometry();
  const double radius = vehicle_.min_turning_radius;
  const bool can_reverse = vehicle_.can_reverse;
  if (!checker_.free(q.from.x, q.from.y, q.from.yaw))
    return finish(ArcStatus::kStartInCollision, "the vehicle does not fit at the start pose");
  // The goal must have a collision-free pose: with a free heading, some bin.
  std::vector<double> goal_yaws;
  if (q.to_yaw) {
    goal_yaws.push_back(*q.to_yaw);
  } else {
    for (int b = 0; b < opt_.heading_bins; ++b)
      goal_yaws.push_back(wrap_angle(b * kTwoPi / opt_.heading_bins - std::numbers::pi));
  }
  std::vector<double> free_yaws;
  std::vector<char> free_bin(goal_yaws.size(), 0);
  for (std::size_t b = 0; b < goal_yaws.size(); ++b)
    if (checker_.free(q.to.x(), q.to.y(), goal_yaws[b])) {
      free_yaws.push_back(goal_yaws[b]);
      free_bin[b] = 1;
    }
  if (free_yaws.empty())
    return finish(ArcStatus::kGoalInCollision, "the vehicle fits at the goal in no heading");
  const auto h2d = heuristic_for(q.to);
  const auto start_cell = g.cell_of(q.from.x, q.from.y);
  if (!h2d || !start_cell)
    return finish(ArcStatus::kGoalInCollision, "the goal lies outside the map");
  if (!std::isfinite(h2d->dist[g.index(start_cell->first, start_cell->second)]))
    return finish(ArcStatus::kExhausted,
                  "the goal is not connected to the start on passable ground");

  const int bins = opt_.heading_bins;
  auto state_of = [&](const Pose2& p) -> std::int64_t {
    const auto c = g.cell_of(p.x, p.y);
    if (!c) return -1;
    int b = static_cast<int>(std::floor((wrap_angle(p.yaw) + std::numbers::pi) / kTwoPi * bins));
    b = std::clamp(b, 0, bins - 1);
    return static_cast<std::int64_t>(g.index(c->first, c->second)) * bins + b;
  };
  auto h = [&](const Pose2& p) {
    const double euclid = std::hypot(q.to.x() - p.x, q.to.y() - p.y);
    double best = euclid;
    if (q.to_yaw)
      best = std::max(
          best, shortest_curve(p, {q.to.x(), q.to.y(), *q.to_yaw}, radius, can_reverse).total);
    const auto c = g.cell_of(p.x, p.y);
    if (c) best = std::max(best, static_cast<double>(h2d->dist[g.index(c->first, c->second)]));
    return best;
  };
  auto step_cost = [&](const Pose2& at, double len, bool reverse, bool steer) {
    const double u = std::clamp(checker_.utility_at(at.x, at.y), 0.0, 1.0);
    return len * (reverse ? opt_.reverse_factor : 1.0) * (steer ? opt_.steer_factor : 1.0) *
           (2.0 - u);
  };
  // Cost of following a curve from a node, or infinity if it collides (checked pose by pose,
  // stopping at the first collision).
  auto curve_cost = [&](const Pose2& from, bool from_reverse, bool has_gear, const Curve& c,
                        double& length, int& switches) -> double {
    double cost = 0.0;
    Pose2 prev = from;
    bool gear = from_reverse;
    bool known = has_gear;
    switches = 0;
    length = 0.0;
    int seg = 0;
    double seg_left = c.segments ? std::abs(c.length[0]) : 0.0;
    const bool free = walk_curve(from, c, radius, opt_.sample_step, [&](const PathPose& s) {
      if (!checker_.free(s.x, s.y, s.yaw)) return false;
      const double d = std::hypot(s.x - prev.x, s.y - prev.y);
      while (seg < c.segments - 1 && seg_left <= 1e-9) seg_left = std::abs(c.length[++seg]);
      seg_left -= d;
      if (known && s.reverse != gear) {
        cost += opt_.gear_change_cost;
        ++switches;
      }
      gear = s.reverse;
      known = true;
      cost += step_cost({s.x, s.y, s.yaw}, d, s.reverse, c.type[seg] != 'S');
      length += d;
      prev = {s.x, s.y, s.yaw};
      return true;
    });
    return free ? cost : INFINITY;
  };

  std::vector<Node> nodes;
  nodes.reserve(4096);
  std::unordered_map<std::int64_t, double> best_g;
  best_g.reserve(1 << 14);
  using Item = std::pair<double, std::int32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  nodes.push_back({q.from, 0.0, -1, 0, false});
  best_g[state_of(q.from)] = 0.0;
  open.emplace(opt_.heuristic_weight * h(q.from), 0);
  const double step = opt_.step;
  const double kappa = 1.0 / radius;
  // The motion primitives in the vehicle's frame (from the origin, heading 0): the poses at which
  // the footprint is checked along each step, the last being the step's end. Turned to a node's
  // heading with one sine and cosine per expansion.
  struct Primitive {
    bool reverse;
    int steer;
    int index;
    std::vector<Pose2> poses;
  };
  auto turned = [](const Pose2& from, double c, double s, const Pose2& d) {
    return Pose2{from.x + c * d.x - s * d.y, from.y + s * d.x + c * d.y,
                 wrap_angle(from.yaw + d.yaw)};
  };
  std::vector<Primitive> primitives;
  {
    const int checks = std::max(1, static_cast<int>(std::ceil(step / opt_.sample_step)));
    for (int dir = 0; dir < (can_reverse ? 2 : 1); ++dir)
      for (int steer = -1; steer <= 1; ++steer) {
        Primitive prim{dir == 1, steer, static_cast<int>(primitives.size()), {}};
        const double s = prim.reverse ? -step : step;
        for (int k = 1; k <= checks; ++k)
          prim.poses.push_back(advance({0.0, 0.0, 0.0}, steer * kappa, s * k / checks));
        primitives.push_back(std::move(prim));
      }
  }
  std::size_t expansions = 0;
  double best_total = INFINITY;
  std::int32_t best_node = -1;
  Curve best_curve;
  while (!open.empty()) {
    auto [f, id] = open.top();
    open.pop();
    // Once the goal is connected, search on only while a better connection can exist (by the
    // weighted estimate).
    if (f >= best_total) break;
    const Node n = nodes[static_cast<std::size_t>(id)];
    const std::int64_t sid = state_of(n.pose);
    if (auto it = best_g.find(sid); it != best_g.end() && n.g > it->second + 1e-9) continue;
    if (stop.should_stop(expansions) || nodes.size() >= opt_.max_nodes) {
      if (best_node >= 0) break;
      res.expansions = expansions;
      return finish(ArcStatus::kBudgetSpent, "the search was stopped after " +
                                                 std::to_string(expansions) +
                                                 " expansions without reaching the goal");
    }
    ++expansions;
    const double hn = (f - n.g) / opt_.heuristic_weight;
    // Analytic expansion to the goal. With a free arrival heading, a few candidate headings
    // (the bins nearest to the bearing to the goal and to the current heading);
    // with a fixed one, that heading.
    if (hn < opt_.analytic_near ||
        expansions % static_cast<std::size_t>(opt_.analytic_every) == 1) {
      std::vector<double> cands;
      if (q.to_yaw) {
        cands = free_yaws;
      } else {
        const double bearing = std::atan2(q.to.y() - n.pose.y, q.to.x() - n.pose.x);
        for (double a : {bearing, n.pose.yaw}) {
          int b =
              static_cast<int>(std::lround((wrap_angle(a) + std::numbers::pi) / kTwoPi * bins)) %
              bins;
          if (free_bin[static_cast<std::size_t>(b)] &&
              std::find(cands.begin(), cands.end(), goal_yaws[static_cast<std::size_t>(b)]) ==
                  cands.end())
            cands.push_back(goal_yaws[static_cast<std::size_t>(b)]);
        }
      }
      for (double yaw : cands) {
        const Curve c = shortest_curve(n.pose, {q.to.x(), q.to.y(), yaw}, radius, can_reverse);
        if (n.g + c.total >= best_total) continue;
        double len;
        int sw;
        const double cc = curve_cost(n.pose, n.reverse, id != 0, c, len, sw);
        if (n.g + cc < best_total) {
          best_total = n.g + cc;
          best_node = id;
          best_curve = c;
        }
      }
    }
    const double cy = std::cos(n.pose.yaw), sy = std::sin(n.pose.yaw);
    for (const Primitive& prim : primitives) {
      const bool reverse = prim.reverse;
      const int steer = prim.steer;
      // Check the footprint along the step: the primitive's poses, turned to the node's heading.
      bool ok = true;
      Pose2 p = n.pose;
      for (const Pose2& d : prim.poses) {
        p = turned(n.pose, cy, sy, d);
        if (!(ok = checker_.free(p.x, p.y, p.yaw))) break;
      }
      if (!ok) continue;
      double g2 = n.g + step_cost(p, step, reverse, steer != 0);
      if (id != 0 && reverse != n.reverse) g2 += opt_.gear_change_cost;
      const std::int64_t s2 = state_of(p);
      if (s2 < 0) continue;
      auto [it, fresh] = best_g.try_emplace(s2, g2);
      if (!fresh) {
        if (g2 >= it->second - 1e-9) continue;
        it->second = g2;
      }
      nodes.push_back({p, g2, id, static_cast<std::int8_t>(prim.index), reverse});
      open.emplace(g2 + opt_.heuristic_weight * h(p), static_cast<std::int32_t>(nodes.size() - 1));
    }
  }
  res.expansions = expansions;
  if (best_node < 0)
    return finish(ArcStatus::kExhausted,
                  "no path: the reachable search space holds no way to the goal");
  // Rebuild: primitives from the start to best_node, then the analytic curve.
  std::vector<std::int32_t> chain;
  for (std::int32_t k = best_node; k >= 0; k = nodes[static_cast<std::size_t>(k)].parent)
    chain.push_back(k);
  std::reverse(chain.begin(), chain.end());
  res.path.push_back({q.from.x, q.from.y, q.from.yaw, false});
  for (std::size_t k = 1; k < chain.size(); ++k) {
    const Node& a = nodes[static_cast<std::size_t>(chain[k - 1])];
    const Node& b = nodes[static_cast<std::size_t>(chain[k])];
    const double c = std::cos(a.pose.yaw), s = std::sin(a.pose.yaw);
    for (const Pose2& d : primitives[static_cast<std::size_t>(b.primitive)].poses) {
      const Pose2 p = turned(a.pose, c, s, d);
      res.path.push_back({p.x, p.y, p.yaw, b.reverse});
    }
  }
  sample_curve(nodes[static_cast<std::size_t>(best_node)].pose, best_curve, radius,
               opt_.sample_step, res.path);
  res.cost = best_total;
  // Arc lengths, not the chords between samples.
  res.length = static_cast<double>(chain.size() - 1) * step + best_curve.total;
  for (std::size_t i = 2; i < res.path.size(); ++i)
    if (res.path[i].reverse != res.path[i - 1].reverse) ++res.gear_changes;
  const PathPose& last = res.path.back();
  res.arrival = {last.x, last.y, last.yaw};
  return finish(ArcStatus::kFound, "");
}

}  // namespace scantour::motion
