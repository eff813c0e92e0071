#pragma once
// Internal to motion/: one search of HybridAStar::plan() (hybrid_astar.hpp): its nodes, motion
// primitives, goal headings and the search loop. Included by hybrid_astar.cpp only.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <queue>
#include <span>
#include <unordered_map>
#include <vector>

#include "distance_field.hpp"
#include "scantour/core/arc_planner.hpp"
#include "scantour/motion/curves.hpp"
#include "scantour/motion/hybrid_astar.hpp"

namespace scantour::motion::detail {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

struct Node {
  Pose2 pose;
  double g = 0.0;
  std::int32_t parent = -1;
  std::int8_t primitive = 0;  ///< the motion primitive that led here
  bool reverse = false;
  /// Steps of the reverse stretch this node ends (0 driving forward), when max_reverse is set
  /// (saturating: the limit is at most kMaxReverseSteps steps).
  std::uint16_t reverse_steps = 0;
};

constexpr int kMaxReverseSteps = 65534;
/// m a curve's reverse stretch may exceed max_reverse by (rounding of its segment lengths).
constexpr double kReverseSlack = 1e-9;
/// State buckets over the reverse stretch's steps (besides the one of driving forward).
constexpr int kReverseBuckets = 15;

/// The headings the goal may be reached in (the fixed one, or every bin's with a free arrival
/// heading), and those in which the vehicle fits there.
struct GoalHeadings {
  std::vector<double> yaws;
  std::vector<double> free_yaws;
  std::vector<char> free_bin;  ///< per entry of `yaws`
};

inline GoalHeadings goal_headings(const ArcQuery& q, const FootprintChecker& checker, int bins) {
  GoalHeadings g;
  if (q.to_yaw) {
    g.yaws.push_back(*q.to_yaw);
  } else {
    for (int b = 0; b < bins; ++b)
      g.yaws.push_back(wrap_angle(b * kTwoPi / bins - std::numbers::pi));
  }
  g.free_bin.assign(g.yaws.size(), 0);
  for (std::size_t b = 0; b < g.yaws.size(); ++b)
    if (checker.free(q.to.x(), q.to.y(), g.yaws[b])) {
      g.free_yaws.push_back(g.yaws[b]);
      g.free_bin[b] = 1;
    }
  return g;
}

/// A motion primitive in the vehicle's frame (from the origin, heading 0): the poses at which
/// the footprint is checked along the step, the last being the step's end. Turned to a node's
/// heading with one sine and cosine per expansion.
struct Primitive {
  bool reverse;
  int steer;
  int index;
  std::vector<Pose2> poses;
};

inline std::vector<Primitive> make_primitives(double step, double sample_step, double kappa,
                                              bool can_reverse) {
  std::vector<Primitive> primitives;
  const int checks = std::max(1, static_cast<int>(std::ceil(step / sample_step)));
  for (int dir = 0; dir < (can_reverse ? 2 : 1); ++dir)
    for (int steer = -1; steer <= 1; ++steer) {
      Primitive prim{dir == 1, steer, static_cast<int>(primitives.size()), {}};
      const double s = prim.reverse ? -step : step;
      for (int k = 1; k <= checks; ++k)
        prim.poses.push_back(advance({0.0, 0.0, 0.0}, steer * kappa, s * k / checks));
      primitives.push_back(std::move(prim));
    }
  return primitives;
}

/// Pose d of a primitive, turned to `from` (c, s: the cosine and sine of its heading).
inline Pose2 turned(const Pose2& from, double c, double s, const Pose2& d) {
  return Pose2{from.x + c * d.x - s * d.y, from.y + s * d.x + c * d.y,
               wrap_angle(from.yaw + d.yaw)};
}

/// One search of plan(): the query, what it reads of the planner, and its state (the nodes, the
/// best cost per (cell, heading bin) state, the open list, the best connection to the goal).
class Search {
 public:
  /// kPaused: run() reached its pause_at expansions with no connection yet; run() again goes on
  /// where it stopped, as if never paused.
  enum class Outcome { kFound, kExhausted, kStopped, kPaused };

  Search(const GridGeometry& g, const FootprintChecker& checker, const HybridAStarOptions& opt,
         const VehicleParams& vehicle, const ArcQuery& q, DistanceField* h2d,
         const GoalHeadings& goal, std::span<const Pose2> more_starts = {},
         double escape = INFINITY, const EscapeMemo* known = nullptr)
      : g_(g),
        checker_(checker),
        opt_(opt),
        q_(q),
        h2d_(h2d),
        goal_(goal),
        radius_(vehicle.min_turning_radius),
        can_reverse_(vehicle.can_reverse),
        reverse_factor_(1.0 + vehicle.reverse_cost),
        max_reverse_(vehicle.max_reverse.value_or(INFINITY)),
        max_steps_(max_reverse_steps(vehicle, opt.step)),
        buckets_(max_steps_ > 0 ? std::min(max_steps_, kReverseBuckets) + 1 : 1),
        bins_(opt.heading_bins),
        step_(opt.step),
        primitives_(make_primitives(step_, opt.sample_step, 1.0 / radius_, can_reverse_)) {
    escape_ = escape;
    known_ = known;
    nodes_.reserve(4096);
    best_g_.reserve(1 << 14);
    nodes_.push_back({q.from, 0.0, -1, 0, false});
    best_g_[state_of(q.from, 0)] = 0.0;
    note_known(state_of(q.from, 0));
    open_.emplace(opt_.heuristic_weight * h(q.from), 0);
    // Further start poses (the pocket check's: every free heading at one place), each a root.
    for (const Pose2& p : more_starts) {
      const std::int64_t sid = state_of(p, 0);
      if (sid < 0 || !best_g_.try_emplace(sid, 0.0).second) continue;
      note_known(sid);
      nodes_.push_back({p, 0.0, -1, 0, false});
      open_.emplace(opt_.heuristic_weight * h(p), static_cast<std::int32_t>(nodes_.size() - 1));
    }
  }

  /// Expands nodes until the best connection cannot improve, the open list is empty or `stop`
  /// (or max_nodes) ends the search; kStopped: ended so before any connection was found.
  Outcome run(const StopCondition& stop,
              std::size_t pause_at = std::numeric_limits<std::size_t>::max()) {
    if (escaped_) return Outcome::kStopped;
    while (!open_.empty()) {
      auto [f, id] = open_.top();
      // Once the goal is connected, search on only while a better connection can exist (by the
      // weighted estimate).
      if (f >= best_total_) break;
      if (best_node_ < 0 && expansions_ >= pause_at) return Outcome::kPaused;
      open_.pop();
      const Node n = nodes_[static_cast<std::size_t>(id)];
      const std::int64_t sid = state_of(n.pose, n.reverse_steps);
      if (auto it = best_g_.find(sid); it != best_g_.end() && n.g > it->second + 1e-9) continue;
      if (stop.should_stop(expansions_) || nodes_.size() >= opt_.max_nodes) {
        if (best_node_ >= 0) break;
        return Outcome::kStopped;
      }
      ++expansions_;
      const double hn = (f - n.g) / opt_.heuristic_weight;
      if (hn < opt_.analytic_near ||
          expansions_ % static_cast<std::size_t>(opt_.analytic_every) == 1)
        connect(n, id);
      expand(n, id);
      if (escaped_) return Outcome::kStopped;
    }
    return best_node_ >= 0 ? Outcome::kFound : Outcome::kExhausted;
  }

  std::size_t expansions() const { return expansions_; }
  /// The pocket check got out: a pose beyond the escape radius, a free curve to the goal, or a
  /// state of the EscapeMemo.
  bool escaped() const { return escaped_; }
  /// Appends every pruning state the search reached (each reachable from a root).
  void reached_states(std::vector<std::int64_t>& out) const {
    for (const auto& [state, g] : best_g_) out.push_back(state);
  }

  /// The grid cells (indices) of the reference points of every pose the search reached: its
  /// nodes, and the chord from each node's parent to it sampled at half a cell (a step is an arc
  /// whose poses were checked; its chord lies within a few centimetres of it). Sorted, unique.
  std::vector<std::uint32_t> covered_cells() const {
    std::vector<std::uint32_t> cells;
    const double half = 0.5 * g_.resolution;
    auto add = [&](double x, double y) {
      if (const auto c = g_.cell_of(x, y))
        cells.push_back(static_cast<std::uint32_t>(g_.index(c->first, c->second)));
    };
    for (const Node& n : nodes_) {
      add(n.pose.x, n.pose.y);
      if (n.parent < 0) continue;
      const Pose2& a = nodes_[static_cast<std::size_t>(n.parent)].pose;
      const double len = std::hypot(n.pose.x - a.x, n.pose.y - a.y);
      const int k = static_cast<int>(std::ceil(len / half));
      for (int s = 1; s < k; ++s)
        add(a.x + (n.pose.x - a.x) * s / k, a.y + (n.pose.y - a.y) * s / k);
    }
    std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    return cells;
  }

  /// The path found: primitives from the start to the best connected node, then the analytic
  /// curve; with its cost, length, gear changes and arrival.
  void rebuild(ArcResult& res) const {
    std::vector<std::int32_t> chain;
    for (std::int32_t k = best_node_; k >= 0; k = nodes_[static_cast<std::size_t>(k)].parent)
      chain.push_back(k);
    std::reverse(chain.begin(), chain.end());
    res.path.push_back({q_.from.x, q_.from.y, q_.from.yaw, false});
    for (std::size_t k = 1; k < chain.size(); ++k) {
      const Node& a = nodes_[static_cast<std::size_t>(chain[k - 1])];
      const Node& b = nodes_[static_cast<std::size_t>(chain[k])];
      const double c = std::cos(a.pose.yaw), s = std::sin(a.pose.yaw);
      for (const Pose2& d : primitives_[static_cast<std::size_t>(b.primitive)].poses) {
        const Pose2 p = turned(a.pose, c, s, d);
        res.path.push_back({p.x, p.y, p.yaw, b.reverse});
      }
    }
    sample_curve(nodes_[static_cast<std::size_t>(best_node_)].pose, best_curve_, radius_,
                 opt_.sample_step, res.path);
    res.cost = best_total_;
    // Arc lengths, not the chords between samples.
    res.length = static_cast<double>(chain.size() - 1) * step_ + best_curve_.total;
    for (std::size_t i = 2; i < res.path.size(); ++i)
      if (res.path[i].reverse != res.path[i - 1].reverse) ++res.gear_changes;
    const PathPose& last = res.path.back();
    res.arrival = {last.x, last.y, last.yaw};
  }

 private:
  /// The most reverse steps in one stretch (-1: no limit).
  static int max_reverse_steps(const VehicleParams& v, double step) {
    if (!v.max_reverse) return -1;
    // A limit below one step allows none (reversing only on analytic curves).
    const double k = std::floor(*v.max_reverse / step + 1e-9);
    return static_cast<int>(std::clamp(k, 0.0, static_cast<double>(kMaxReverseSteps)));
  }

  /// The pruning state of a pose: its cell and heading bin, and (with max_reverse) the bucket of
  /// the reverse stretch it ends (`reverse_steps` steps; 0 driving forward).
  std::int64_t state_of(const Pose2& p, int reverse_steps) const {
    const auto c = g_.cell_of(p.x, p.y);
    if (!c) return -1;
    // The heading's bin by the grid's tie rule (core/grid2d.hpp): an edge belongs to the bin
    // above.
    int b = static_cast<int>(cell_floor((wrap_angle(p.yaw) + std::numbers::pi) / kTwoPi * bins_));
    b = std::clamp(b, 0, bins_ - 1);
    const std::int64_t s = static_cast<std::int64_t>(g_.index(c->first, c->second)) * bins_ + b;
    if (buckets_ == 1) return s;
    const int bucket =
        reverse_steps == 0 ? 0 : 1 + (reverse_steps - 1) * (buckets_ - 1) / max_steps_;
    return s * buckets_ + bucket;
  }

  /// The pocket check meets a state an earlier check got out from: out too.
  void note_known(std::int64_t state) {
    if (known_ && buckets_ == 1 && known_->has(state)) escaped_ = true;
  }

  /// The reverse stretch (m) a node ends: 0 driving forward.
  double stretch_of(const Node& n) const { return n.reverse ? n.reverse_steps * step_ : 0.0; }

  double h(const Pose2& p) const {
    const double euclid = std::hypot(q_.to.x() - p.x, q_.to.y() - p.y);
    double best = euclid;
    // (Not in the pocket check, `escape`: it only looks for a way out, and a curve a node costs
    // dozens of sines.)
    if (q_.to_yaw && !std::isfinite(escape_))
      best = std::max(
          best, shortest_curve(p, {q_.to.x(), q_.to.y(), *q_.to_yaw}, radius_, can_reverse_).total);
    const auto c = g_.cell_of(p.x, p.y);
    if (c && h2d_) best = std::max(best, static_cast<double>(h2d_->distance(c->first, c->second)));
    return best;
  }

  double step_cost(const Pose2& at, double len, bool reverse, bool steer) const {
    const double u = std::clamp(checker_.utility_at(at.x, at.y), 0.0, 1.0);
    return len * (reverse ? reverse_factor_ : 1.0) * (steer ? opt_.steer_factor : 1.0) * (2.0 - u);
  }

  /// Cost of following a curve from a node, or infinity if it collides (checked pose by pose,
  /// stopping at the first collision).
  double curve_cost(const Pose2& from, bool from_reverse, bool has_gear, const Curve& c) const {
    double cost = 0.0;
    Pose2 prev = from;
    bool gear = from_reverse;
    bool known = has_gear;
    int seg = 0;
    double seg_left = c.segments ? std::abs(c.length[0]) : 0.0;
    const bool free = walk_curve(from, c, radius_, opt_.sample_step, [&](const PathPose& s) {
      if (!checker_.free(s.x, s.y, s.yaw)) return false;
      const double d = std::hypot(s.x - prev.x, s.y - prev.y);
      while (seg < c.segments - 1 && seg_left <= 1e-9) seg_left = std::abs(c.length[++seg]);
      seg_left -= d;
      if (known && s.reverse != gear) cost += opt_.gear_change_cost;
      gear = s.reverse;
      known = true;
      cost += step_cost({s.x, s.y, s.yaw}, d, s.reverse, c.type[seg] != 'S');
      prev = {s.x, s.y, s.yaw};
      return true;
    });
    return free ? cost : INFINITY;
  }

  /// Analytic expansion to the goal. With a free arrival heading, a few candidate headings
  /// (the bins nearest to the bearing to the goal and to the current heading); with a fixed
  /// one, that heading.
  void connect(const Node& n, std::int32_t id) {
    if (std::isfinite(escape_)) return escape_by_curve(n);
    std::vector<double> cands;
    if (q_.to_yaw) {
      cands = goal_.free_yaws;
    } else {
      const double bearing = std::atan2(q_.to.y() - n.pose.y, q_.to.x() - n.pose.x);
      for (double a : {bearing, n.pose.yaw}) {
        int b = static_cast<int>(std::lround((wrap_angle(a) + std::numbers::pi) / kTwoPi * bins_)) %
                bins_;
        const double yaw = goal_.yaws[static_cast<std::size_t>(b)];
        if (goal_.free_bin[static_cast<std::size_t>(b)] &&
            std::find(cands.begin(), cands.end(), yaw) == cands.end())
          cands.push_back(yaw);
      }
    }
    for (double yaw : cands) {
      const Curve c = shortest_curve(n.pose, {q_.to.x(), q_.to.y(), yaw}, radius_, can_reverse_);
      if (n.g + c.total >= best_total_) continue;
      if (std::isfinite(max_reverse_) &&
          longest_reverse(c, stretch_of(n)) > max_reverse_ + kReverseSlack)
        continue;
      const double cc = curve_cost(n.pose, n.reverse, n.parent >= 0, c);
      if (n.g + cc < best_total_) {
        best_total_ = n.g + cc;
        best_node_ = id;
        best_curve_ = c;
      }
    }
  }

  /// The pocket check's analytic expansion (`escape`): a curve to the goal whose footprint
  /// stays free until it ends or leaves the escape radius is a way out (escaped_). Checked only
  /// that far, so that a far goal costs no long curve.
  void escape_by_curve(const Node& n) {
    const Curve c =
        shortest_curve(n.pose, {q_.to.x(), q_.to.y(), *q_.to_yaw}, radius_, can_reverse_);
    bool out = false;
    const bool free = walk_curve(n.pose, c, radius_, opt_.sample_step, [&](const PathPose& s) {
      if (!checker_.free(s.x, s.y, s.yaw)) return false;
      out = std::hypot(s.x - q_.from.x, s.y - q_.from.y) > escape_;
      return !out;
    });
    if (free || out) escaped_ = true;
  }

  /// Every primitive from node n whose footprint stays free along the step and whose end
  /// improves its state, pushed as a node.
  void expand(const Node& n, std::int32_t id) {
    const double cy = std::cos(n.pose.yaw), sy = std::sin(n.pose.yaw);
    for (const Primitive& prim : primitives_) {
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
      int steps = 0;
      if (reverse && max_steps_ >= 0) {
        steps = (n.reverse ? n.reverse_steps : 0) + 1;
        if (steps > max_steps_) continue;
      }
      double g2 = n.g + step_cost(p, step_, reverse, steer != 0);
      if (n.parent >= 0 && reverse != n.reverse) g2 += opt_.gear_change_cost;
      const std::int64_t s2 = state_of(p, steps);
      if (s2 < 0) continue;
      auto [it, fresh] = best_g_.try_emplace(s2, g2);
      if (!fresh) {
        if (g2 >= it->second - 1e-9) continue;
        it->second = g2;
      }
      if (std::hypot(p.x - q_.from.x, p.y - q_.from.y) > escape_) escaped_ = true;
      note_known(s2);
      nodes_.push_back({p, g2, id, static_cast<std::int8_t>(prim.index), reverse,
                        static_cast<std::uint16_t>(steps)});
      open_.emplace(g2 + opt_.heuristic_weight * h(p),
                    static_cast<std::int32_t>(nodes_.size() - 1));
    }
  }

  const GridGeometry& g_;
  const FootprintChecker& checker_;
  const HybridAStarOptions& opt_;
  const ArcQuery& q_;
  DistanceField* h2d_;  ///< the 2-D heuristic's field (null: the straight line and the curve)
  const GoalHeadings& goal_;
  const double radius_;
  const bool can_reverse_;
  const double reverse_factor_;  ///< f_d: 1 + vehicle.reverse_cost
  const double max_reverse_;     ///< m; infinity: no limit
  const int max_steps_;          ///< reverse steps per stretch; -1: no limit
  const int buckets_;            ///< pruning buckets of the reverse stretch (1: no limit)
  const int bins_;
  const double step_;
  const std::vector<Primitive> primitives_;

  std::vector<Node> nodes_;
  std::unordered_map<std::int64_t, double> best_g_;
  using Item = std::pair<double, std::int32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open_;
  std::size_t expansions_ = 0;
  /// The pocket check (HybridAStar::pocket): run() ends (kStopped) once a pose farther than this
  /// from the first start is reached; infinity: a plain search.
  double escape_ = INFINITY;
  bool escaped_ = false;
  const EscapeMemo* known_ = nullptr;  ///< the pocket check's states known to get out
  double best_total_ = INFINITY;
  std::int32_t best_node_ = -1;
  Curve best_curve_;
};

}  // namespace scantour::motion::detail
