#pragma once
// The explorational TSP (Gehrung et al.): from a start pose, visit a subset of candidate nodes
// that together observe every POI, in an order, and return to the start. Arcs come lazily from
// an ArcOracle and may depend on the heading the vehicle arrives with.
//
// Indices: node 0 is the start; candidate nodes are 1..n. The visibility matrix's row v is
// node v + 1.

#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "scantour/core/arc_planner.hpp"
#include "scantour/core/duration.hpp"
#include "scantour/core/status.hpp"
#include "scantour/core/stop_condition.hpp"
#include "scantour/core/visibility_matrix.hpp"
#include "scantour/tour/arc_cache.hpp"
#include "scantour/tour/tour_status.hpp"

namespace scantour::tour {

inline constexpr double kNoArc = std::numeric_limits<double>::infinity();

struct Arc {
  double cost = kNoArc;  ///< infinity when there is no arc
  double length = kNoArc;
  double arrival_yaw = 0.0;
  /// No arc because the oracle's stop (PlannerOracle::set_stop, the tour stage's time) ended
  /// its search: not known to be missing, only not planned.
  bool cut = false;
  /// Not planned: the time ran out first. cost and length are the working cost's estimate (a
  /// lower bound) and the straight line; the search's provisional tour (tour/search.hpp).
  bool estimated = false;
  bool exists() const { return cost < kNoArc; }
};

/// What a heading-independent oracle knows of its costs as a whole (ArcOracle::cost_shape).
struct CostShape {
  bool known = false;      ///< false: not known without looking (the fields below mean nothing)
  bool symmetric = false;  ///< cost(a, b) == cost(b, a) for every pair
  bool complete = false;   ///< every cost is finite and >= 0
  bool integral = false;   ///< every cost is a whole number
};

/// What the tour solvers ask. Contract: arc() is deterministic for the same arguments;
/// lower_bound(a, b) is at most the cost of any chain of arcs from a to b, whatever the headings
/// (so at most arc(a, yaw, b).cost, and the branch and bound may use it for the rest of a
/// tour); both may be called from one thread at a time unless an implementation says otherwise.
class ArcOracle {
 public:
  virtual ~ArcOracle() = default;
  /// Number of nodes including the start (node 0).
  virtual std::size_t size() const = 0;
  /// The arc from node `from`, leaving with heading `yaw`, to node `to`.
  virtual Arc arc(int from, double yaw, int to) = 0;
  /// A heading-independent lower bound of arc(from, *, to).cost.
  virtual double lower_bound(int from, int to) const = 0;
  /// True when arc(from, yaw, to) does not depend on `yaw` (cost matrices): the search then
  /// judges moves exactly by cost deltas over cost().
  virtual bool heading_independent() const { return false; }
  /// The cost of the arc from `from` to `to` for a heading-independent oracle (infinity when
  /// there is none), without the bookkeeping of arc(); others answer for the start heading.
  virtual double cost(int from, int to) { return arc(from, start_yaw(), to).cost; }
  /// A row-major size() x size() array of cost(), when the oracle holds one (not copied).
  virtual const double* dense_costs() const { return nullptr; }
  /// Heading-independent oracles: whether cost() is symmetric, complete and whole-numbered, when
  /// that is known (a matrix looks once, O(n^2); coordinates know it by their metric).
  virtual CostShape cost_shape() const { return {}; }
  /// True when arc() and lower_bound() may be called from several threads at once.
  virtual bool thread_safe() const { return false; }
  /// A lower bound that costs next to nothing (no search), weaker than lower_bound(): for when
  /// the budget runs out before lower_bound() was asked for every pair. Default 0.
  virtual double cheap_lower_bound(int /*from*/, int /*to*/) const { return 0.0; }
  /// True when the straight line between two nodes' positions is at most the cost of every
  /// chain of arcs between them (the sparse search's bound, tour/search.hpp, relies on it).
  virtual bool straight_line_bound() const { return false; }
  /// Heading of the vehicle at the start.
  virtual double start_yaw() const { return 0.0; }
  /// How many arcs have been planned (not looked up) so far.
  virtual std::size_t planned() const = 0;
  /// Position of a node, for the Euclidean scores of the paper's method.
  virtual Vec2d position(int node) const = 0;
};

/// An oracle over a cost matrix (headings ignored): arc (i, j) = matrix[i][j], infinity = none.
/// Memory: the n x n matrix, n x n bits for the arcs asked, and (once lower_bound() is first
/// called) the n x n closure, computed in O(n^3) by Floyd-Warshall.
class MatrixOracle final : public ArcOracle {
 public:
  /// `positions` may be empty (then all are the origin and Euclidean scores degrade to the
  /// matrix's own costs). Rows shorter than the matrix are padded with "no arc".
  MatrixOracle(const std::vector<std::vector<double>>& matrix, std::vector<Vec2d> positions = {});
  /// From a row-major n x n array.
  MatrixOracle(std::size_t n, std::vector<double> costs, std::vector<Vec2d> positions = {});
  std::size_t size() const override { return n_; }
  Arc arc(int from, double yaw, int to) override;
  /// The cheapest chain of arcs from `from` to `to` (shortest paths over the matrix, so that the
  /// bound holds for chains even when the matrix breaks the triangle inequality). Computed a row
  /// at a time when first asked (Dijkstra over the dense matrix, O(n^2) a row; the column into
  /// node 0, the start, likewise), so a search that reads a few rows does not pay the O(n^3) of
  /// all of them up front (2,000 nodes: 4 ms a row, against 4 s for the whole closure).
  /// Thread safe.
  double lower_bound(int from, int to) const override;
  bool heading_independent() const override { return true; }
  double cost(int from, int to) override {
    return c_[static_cast<std::size_t>(from) * n_ + static_cast<std::size_t>(to)];
  }
  const double* dense_costs() const override { return c_.data(); }
  /// Looked up once, O(n^2).
  CostShape cost_shape() const override;
  std::size_t planned() const override { return asked_; }
  Vec2d position(int node) const override;

 private:
  std::size_t n_ = 0;
  std::vector<double> c_;  ///< n x n, row-major
  bool negative_ = false;  ///< some arc costs less than 0: the whole closure (Floyd-Warshall)
  mutable std::once_flag closure_once_;
  mutable std::vector<double> closure_;  ///< n x n shortest chain costs (negative arcs only)
  /// Shortest chains from each node (rows) and into node 0, each computed on first use.
  mutable std::mutex rows_mutex_;
  mutable std::vector<std::unique_ptr<double[]>> rows_;
  mutable std::unique_ptr<std::atomic<const double*>[]> row_ready_;
  mutable std::unique_ptr<double[]> into_start_;
  mutable std::atomic<const double*> into_start_ready_{nullptr};
  const double* row(std::size_t from) const;
  const double* into_start() const;
  std::vector<Vec2d> pos_;
  std::vector<std::uint64_t> asked_bits_;
  std::size_t asked_ = 0;
  mutable std::once_flag shape_once_;
  mutable CostShape shape_;
};

/// Time as the cost (`--cost time`, docs/algorithms.md, "The duration model"): an arc into node
/// `to` costs (the planner's cost, metres) / speed + gear changes * gear_change_seconds, plus
/// stop_seconds when `to` is a stop (not node 0): the arc's duration at the leg's speed with
/// the planner's penalties (cost - length, metres of forward driving) at that speed, and the
/// stop it enters as a node cost folded into the arcs. With speed 1 and no stop or gear-change
/// time it is the planner's cost, so the search takes the same steps as with length.
struct TimeCost {
  DurationModel model;
  bool surveying = false;  ///< the arcs are driven at survey speed (drive-by plans), else transit
  double speed() const { return model.speed(surveying); }
  double of(const ArcResult& arc, bool enters_stop) const;
  /// A lower bound of of() for an arc at least `metres` long: metres / the larger speed (the
  /// planner's cost is at least the length it drives), and the stop time.
  double bound(double metres, bool enters_stop) const;
};

/// An oracle over an ArcCache (heading-dependent arcs of a planner). Its lower bound is the
/// planner's (ArcPlanner::lower_bounds), kept per row by the cache; with a TimeCost its costs
/// and bounds are seconds (TimeCost::of and TimeCost::bound of the same arcs and bounds).
class PlannerOracle final : public ArcOracle {
 public:
  /// Each arc is planned with at most `expansions_per_arc` expansions (deterministic) and
  /// `seconds_per_arc` of wall time (a guard that should not bind).
  PlannerOracle(std::shared_ptr<ArcCache> cache, double start_yaw, double seconds_per_arc,
                std::size_t expansions_per_arc = 200000);
  std::size_t size() const override { return cache_->nodes().size(); }
  Arc arc(int from, double yaw, int to) override;
  double lower_bound(int from, int to) const override;
  /// The arc cache plans each key once, whoever asks (ArcCache is thread-safe).
  bool thread_safe() const override { return true; }
  /// The straight line: every ArcPlanner's cost is at least the length it drives.
  double cheap_lower_bound(int from, int to) const override {
    if (open_ && to == 0) return 0.0;
    const double d = (position(to) - position(from)).norm();
    return time_ ? time_->bound(d, to != 0) : d;
  }
  /// With a TimeCost only while no speed exceeds 1 m/s (a second is then at least a metre);
  /// never with an open end.
  bool straight_line_bound() const override {
    return !open_ && (!time_ || time_->model.max_speed() <= 1.0);
  }
  /// An open route (the scenario's `end: anywhere`): the arc back to the start, node 0, costs
  /// nothing and is not planned (full_arc gives a found arc of no length at `from`), so the
  /// searches, bounds and proofs of the closed tour solve the open route unchanged.
  void set_open_end(bool open) { open_ = open; }
  bool open_end() const { return open_; }
  /// Seconds instead of the planner's metres from now on (unset: back to metres). Set it before
  /// the search; the arcs planned and cached stay as they are.
  void set_time_cost(std::optional<TimeCost> t) { time_ = std::move(t); }
  const std::optional<TimeCost>& time_cost() const { return time_; }
  /// What arc() says of this arc, into a stop (`enters_stop`) or not: its cost, or its TimeCost.
  double cost_of(const ArcResult& arc, bool enters_stop) const {
    return time_ ? time_->of(arc, enters_stop) : arc.cost;
  }
  double start_yaw() const override { return start_yaw_; }
  std::size_t planned() const override { return cache_->planned(); }
  Vec2d position(int node) const override {
    return cache_->nodes()[static_cast<std::size_t>(node)];
  }
  /// The full arc (path poses) for the drive, from the cache.
  std::shared_ptr<const ArcResult> full_arc(int from, double yaw, int to);
  /// The cache the arcs come from (its heading bins, its counts).
  const ArcCache& cache() const { return *cache_; }
  /// Arcs planned from now on also end at `stop` (the tour stage's budget): an arc it cuts
  /// short counts as no arc. clear_stop() lifts it.
  void set_stop(const StopCondition& stop) { stop_ = stop; }
  void clear_stop() { stop_.reset(); }

 private:
  std::shared_ptr<ArcCache> cache_;
  double start_yaw_;
  double seconds_;
  std::size_t expansions_;
  std::optional<StopCondition> stop_;
  std::optional<TimeCost> time_;
  bool open_ = false;
};

struct CoverageProblem {
  /// Rows: candidate nodes 1..n (row v = node v + 1); columns: POIs.
  VisibilityMatrix visibility;
  ArcOracle* arcs = nullptr;
  /// Nodes that could serve as the start instead of node 0 (a GTSP's start cluster). The
  /// solvers start at node 0; the lower bound holds whichever of these a tour starts at.
  std::vector<int> start_alternatives = {};

  std::size_t num_nodes() const { return visibility.num_viewpoints(); }
  /// POIs no candidate sees: they cannot be covered by any tour.
  std::vector<PoiId> uncoverable() const;
};

struct Tour {
  TourStatus status = TourStatus::kInfeasible;
  std::vector<int> nodes;  ///< candidate nodes in visiting order (1..n), start not listed
  std::vector<Arc> legs;   ///< nodes.size() + 1 legs: start -> first ... last -> start
  double cost = kNoArc;
  double length = kNoArc;
  std::vector<PoiId> unobserved;
  std::string message;
  std::size_t arcs_planned = 0;   ///< the oracle's count when the solver finished
  std::size_t tours_checked = 0;  ///< exhaustive search: complete tours evaluated
  std::size_t iterations = 0;     ///< search rounds (ruin and recreate) run
  double seconds = 0.0;
  bool pruned = false;  ///< evaluate() with a bound gave up: the tour cannot beat the bound
  /// A lower bound of the optimum over the POIs the tour observes (0 when none was computed),
  /// and how it was found.
  double bound = 0.0;
  std::string bound_method;
  /// Legs not planned (Arc::estimated): the time ran out before their arcs were; cost and
  /// length then hold their estimates.
  std::size_t estimated_legs = 0;
  bool feasible() const { return cost < kNoArc; }
  bool complete() const { return feasible() && unobserved.empty(); }
  /// (cost - bound) / cost, 0 for a proved optimum; 1 when no bound is known.
  double gap() const;
};

/// Ok, or StatusCode::kInternal naming the numbers when a feasible tour's bound exceeds its cost
/// (by more than 1e-9 relative): the bound is then wrong (a bug in scantour), and it is never
/// cut to the cost to hide that. Callers check it before they write anything.
Status bound_status(const Tour& t);

/// Cost of visiting `nodes` in order from the start and back, with real (heading-dependent)
/// arcs. Fills legs, cost, length; cost is infinity if an arc does not exist.
Tour evaluate(CoverageProblem& p, const std::vector<int>& nodes);
/// The same, but it gives up (cost infinity, `pruned` set) as soon as the legs found so far plus
/// the lower bounds of the legs left reach `bound`: no arc is planned for a tour that cannot
/// beat the bound. With an infinite bound it is evaluate().
Tour evaluate(CoverageProblem& p, const std::vector<int>& nodes, double bound);

/// True if the nodes observe every POI that some candidate sees.
bool covers(const CoverageProblem& p, const std::vector<int>& nodes);

/// The POIs `nodes` observe, as a problem of their own (the same nodes and arcs; the other POIs
/// seen by no node): the paper's tour may leave POIs unobserved that some node sees, and its
/// bound is over the POIs it observes (tour::Tour::bound), never above its cost.
CoverageProblem observed_only(const CoverageProblem& p, const std::vector<int>& nodes);

}  // namespace scantour::tour
