#pragma once
// tour::ArcCache: the arcs between the nodes of a tour problem, planned lazily through an
// ArcPlanner and kept, shared by the tour solvers' threads. Tour machinery (locks and waits):
// only tour/ and the planner use it; the lower layers see ArcPlanner only.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "scantour/core/arc_planner.hpp"
#include "scantour/core/geometry.hpp"
#include "scantour/core/ids.hpp"
#include "scantour/core/stop_condition.hpp"

namespace scantour::tour {

/// Arcs between the nodes of a tour problem, planned once and kept. The key is (start node,
/// start heading rounded to one of `heading_bins` bins, goal node); a query is planned from the
/// bin's centre heading, so that every query of one key gets the same arc. Thread-safe: a key
/// is planned by one thread; others that ask for it meanwhile wait for that result.
class ArcCache {
 public:
  /// How the planner's lower bounds are kept. kFull: a row of all n nodes per node asked from
  /// (n^2 doubles once every row is asked). kSparse: a row holds only the node's
  /// kSparseRowWidth nearest nodes by position (found with a grid, O(n K)); a bound to any other
  /// node is asked of the planner when needed and not kept, so memory stays O(n K). kAuto:
  /// kSparse above kSparseRowNodes nodes (where n full rows of doubles would pass 128 MiB).
  enum class BoundRows { kAuto, kFull, kSparse };
  static constexpr std::size_t kSparseRowNodes = 4096;
  static constexpr std::size_t kSparseRowWidth = 32;

  ArcCache(std::shared_ptr<const ArcPlanner> planner, std::vector<Vec2d> nodes,
           int heading_bins = 72, BoundRows rows = BoundRows::kAuto);

  /// The arc from node `from` (with heading `yaw`) to node `to`. The stop condition applies to
  /// a plan made now; a cached result is returned as it was. A spent budget is cached
  /// too (the same budget would be spent again), but a query whose iteration budget is larger
  /// than the expansions spent is planned anew.
  std::shared_ptr<const ArcResult> arc(NodeIndex from, double yaw, NodeIndex to,
                                       const StopCondition& stop);
  /// The same from an arbitrary start pose (the tour's start): keyed by a node index of -1 - k
  /// for start pose k given here.
  std::shared_ptr<const ArcResult> arc_from_pose(const Pose2& from, int start_id, NodeIndex to,
                                                 const StopCondition& stop);

  double bin_heading(double yaw) const;
  /// The planner's lower bound between two nodes (0 from a node to itself). The first query from
  /// a node fills its row with one batched call (ArcPlanner::lower_bounds over all nodes, or
  /// over its nearest in sparse rows, where other pairs are asked of the planner one by one);
  /// rows are kept (8 bytes per node of a row, rows only for nodes asked from). The same
  /// numbers whichever way the rows are kept. Thread-safe: a row is
  /// computed by one thread, others asking meanwhile wait for it; reading a filled row takes no
  /// lock.
  double lower_bound(NodeIndex from, NodeIndex to) const;
  /// lower_bound(from, to) when its row is filled already; unset (and nothing computed) else.
  std::optional<double> known_lower_bound(NodeIndex from, NodeIndex to) const;
  /// Rows of lower bounds filled so far.
  std::size_t bound_rows() const;
  /// True when rows hold only the nearest nodes (BoundRows::kSparse, or kAuto above the limit).
  bool sparse_rows() const { return width_ > 0; }
  /// Distinct arcs (keys) asked for, whichever thread planned them.
  std::size_t planned() const;
  /// Requests for a key asked for before.
  std::size_t hits() const;

  /// An arc with its key (the start node, heading bin and goal node packed as arc() packs
  /// them; arc_from_pose's keys have the top bit set).
  using KeyedArc = std::pair<std::uint64_t, std::shared_ptr<const ArcResult>>;
  /// The arcs planned so far, in key order, without those a spent budget ended (they depend on
  /// the machine): what an arc table artefact stores. Arcs offered and not asked for yet are
  /// kept too, so that a table read back and written again loses nothing, unless
  /// `with_offered` is false: then only the arcs asked for so far, as a run without the offer
  /// would hold them (what a decision on the run's own progress must count).
  std::vector<KeyedArc> planned_arcs(bool with_offered = true) const;
  /// Offers arcs planned before by the same planner on the same nodes and heading bins (an
  /// arc table artefact whose manifest matched): a query for one of their keys takes it
  /// instead of planning. planned() and hits() count an offered arc as planned when it is
  /// first asked for, so the searches, which budget by those counts, run exactly as without
  /// the offer.
  void offer(std::vector<KeyedArc> arcs);
  /// Offered arcs that were asked for (and so not planned).
  std::size_t offered_used() const;
  /// The parts of a key of arc(): start node, heading bin, goal node.
  static void key_parts(std::uint64_t key, int& from, int& bin, int& to);
  const std::vector<Vec2d>& nodes() const { return nodes_; }
  const ArcPlanner& planner() const { return *planner_; }

 private:
  std::shared_ptr<const ArcResult> lookup_or_plan(std::uint64_t key, const ArcQuery& q,
                                                  const StopCondition& stop);
  int bin_of(double yaw) const;

  std::shared_ptr<const ArcPlanner> planner_;
  std::vector<Vec2d> nodes_;
  int bins_;
  mutable std::mutex mutex_;
  std::condition_variable planned_cv_;  ///< a key left in_flight_
  std::unordered_map<std::uint64_t, std::shared_ptr<const ArcResult>> cache_;
  std::unordered_set<std::uint64_t> in_flight_;  ///< keys being planned now
  std::unordered_set<std::uint64_t> asked_;      ///< keys asked for
  /// Arcs offered (ArcCache::offer) and not asked for yet; moved into cache_ when asked.
  std::unordered_map<std::uint64_t, std::shared_ptr<const ArcResult>> offered_;
  std::size_t offered_used_ = 0;
  std::size_t hits_ = 0;
  const double* fill_row(std::size_t from) const;
  /// The entry of `to` in sparse row `from`, or -1.
  long entry(std::size_t from, std::size_t to) const;
  std::size_t width_ = 0;  ///< sparse rows: nodes a row holds (0: full rows)
  std::vector<int> near_;  ///< sparse rows: n x width_ nearest nodes, -1 padded
  /// Bound rows, published with release once filled; owned by row_store_.
  mutable std::unique_ptr<std::atomic<const double*>[]> rows_;
  mutable std::vector<std::unique_ptr<double[]>> row_store_;  ///< guarded by mutex_
  mutable std::vector<char> row_in_flight_;                   ///< guarded by mutex_
  mutable std::condition_variable row_cv_;                    ///< a row left row_in_flight_
  mutable std::size_t filled_rows_ = 0;                       ///< guarded by mutex_
};

}  // namespace scantour::tour
