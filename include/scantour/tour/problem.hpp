#pragma once
// The explorational TSP (Gehrung et al.): from a start pose, visit a subset of candidate nodes
// that together observe every POI, in an order, and return to the start. Arcs come lazily from
// an ArcOracle and may depend on the heading the vehicle arrives with.
//
// Indices: node 0 is the start; candidate nodes are 1..n. The visibility matrix's row v is
// node v + 1.

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scantour/core/arc_planner.hpp"
#include "scantour/core/stop_condition.hpp"
#include "scantour/core/visibility_matrix.hpp"

namespace scantour::tour {

inline constexpr double kNoArc = std::numeric_limits<double>::infinity();

struct Arc {
  double cost = kNoArc;  ///< infinity when there is no arc
  double length = kNoArc;
  double arrival_yaw = 0.0;
  bool exists() const { return cost < kNoArc; }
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
  /// Heading of the vehicle at the start.
  virtual double start_yaw() const { return 0.0; }
  /// How many arcs have been planned (not looked up) so far.
  virtual std::size_t planned() const = 0;
  /// Position of a node, for the Euclidean scores of the paper's method.
  virtual Vec2d position(int node) const = 0;
};

/// An oracle over a cost matrix (headings ignored): arc (i, j) = matrix[i][j], infinity = none.
class MatrixOracle final : public ArcOracle {
 public:
  /// `positions` may be empty (then all are the origin and Euclidean scores degrade to the
  /// matrix's own costs).
  MatrixOracle(std::vector<std::vector<double>> matrix, std::vector<Vec2d> positions = {});
  std::size_t size() const override { return m_.size(); }
  Arc arc(int from, double yaw, int to) override;
  /// The cheapest chain of arcs from `from` to `to` (shortest paths over the matrix, so that the
  /// bound holds for chains even when the matrix breaks the triangle inequality).
  double lower_bound(int from, int to) const override {
    return closure_[static_cast<std::size_t>(from) * m_.size() + static_cast<std::size_t>(to)];
  }
  std::size_t planned() const override { return asked_.size(); }
  Vec2d position(int node) const override;
  const std::vector<std::vector<double>>& matrix() const { return m_; }

 private:
  std::vector<std::vector<double>> m_;
  std::vector<double> closure_;  ///< n x n shortest chain costs
  std::vector<Vec2d> pos_;
  std::vector<char> asked_flags_;
  std::vector<int> asked_;
};

/// An oracle over an ArcCache (heading-dependent arcs of a planner). Its lower bound is the
/// planner's (ArcPlanner::lower_bound), kept per pair by the cache.
class PlannerOracle final : public ArcOracle {
 public:
  /// Each arc is planned with at most `expansions_per_arc` expansions (deterministic) and
  /// `seconds_per_arc` of wall time (a guard that should not bind).
  PlannerOracle(std::shared_ptr<ArcCache> cache, double start_yaw, double seconds_per_arc,
                std::size_t expansions_per_arc = 200000);
  std::size_t size() const override { return cache_->nodes().size(); }
  Arc arc(int from, double yaw, int to) override;
  double lower_bound(int from, int to) const override;
  double start_yaw() const override { return start_yaw_; }
  std::size_t planned() const override { return cache_->planned(); }
  Vec2d position(int node) const override {
    return cache_->nodes()[static_cast<std::size_t>(node)];
  }
  /// The full arc (path poses) for the drive, from the cache.
  std::shared_ptr<const ArcResult> full_arc(int from, double yaw, int to);

 private:
  std::shared_ptr<ArcCache> cache_;
  double start_yaw_;
  double seconds_;
  std::size_t expansions_;
};

struct CoverageProblem {
  /// Rows: candidate nodes 1..n (row v = node v + 1); columns: POIs.
  VisibilityMatrix visibility;
  ArcOracle* arcs = nullptr;

  std::size_t num_nodes() const { return visibility.num_viewpoints(); }
  /// POIs no candidate sees: they cannot be covered by any tour.
  std::vector<PoiId> uncoverable() const;
};

enum class TourStatus {
  kOptimal,     ///< proved optimal (exhaustive search or exact DP)
  kImproved,    ///< a heuristic tour (local optimum, or the budget ran out)
  kPartial,     ///< some POIs could not be observed; the tour covers the rest
  kInfeasible,  ///< no tour at all (no node can be reached)
};
const char* to_string(TourStatus s);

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
  double seconds = 0.0;
  bool pruned = false;  ///< evaluate() with a bound gave up: the tour cannot beat the bound
  bool feasible() const { return cost < kNoArc; }
};

/// Cost of visiting `nodes` in order from the start and back, with real (heading-dependent)
/// arcs. Fills legs, cost, length; cost is infinity if an arc does not exist.
Tour evaluate(CoverageProblem& p, const std::vector<int>& nodes);
/// The same, but it gives up (cost infinity, `pruned` set) as soon as the legs found so far plus
/// the lower bounds of the legs left reach `bound`: no arc is planned for a tour that cannot
/// beat the bound. With an infinite bound it is evaluate().
Tour evaluate(CoverageProblem& p, const std::vector<int>& nodes, double bound);

/// True if the nodes observe every POI that some candidate sees.
bool covers(const CoverageProblem& p, const std::vector<int>& nodes);

}  // namespace scantour::tour
