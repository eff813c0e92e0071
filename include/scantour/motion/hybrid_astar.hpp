#pragma once
// Hybrid A* (Dolgov et al.; Kurzer 2016) for a car-like vehicle on the NavigabilityGrid.
//
// States are continuous poses; they are pruned per (grid cell, heading bin). Each expansion
// drives one step forward or (if allowed) backward at full left, straight or full right steer.
// The goal is reached only by an analytic expansion: a Reeds-Shepp curve (Dubins without
// reversing) from the expanded pose to the exact goal, checked for collision. The heuristic is
// the larger of the obstacle-free curve length (Euclidean distance when the arrival heading is
// free) and a 2-D obstacle-aware distance: a Dijkstra on the grid from the goal, grown lazily
// (resumed only until the cell asked for is settled) and kept per goal in a cache with a byte
// budget (least recently used fields dropped first).
//
// Cost of a step of length d: d * f_d * f_o * (2 - utility), f_d = 1 + vehicle.reverse_cost when
// reversing, f_o when steering, utility sampled under the vehicle (1 = full); plus
// `gear_change_cost` each time the vehicle switches between forward and reverse.
//
// vehicle.max_reverse (when set) bounds every stretch driven in reverse: a node records the
// steps of the reverse stretch it ends (0 driving forward), a reverse step that would make the
// stretch longer than the limit is not taken, and an analytic curve whose reverse segments (with
// the stretch the node ends, when the curve begins in reverse) make a longer stretch is not
// taken either. States are then pruned per (cell, heading bin, reverse bucket): up to 16
// buckets over the allowed stretch, so that a node with a longer stretch does not shut out a
// dearer one with a shorter stretch. Unset, the search is the one without the limit.
//
// Time and memory. A plan costs its expansions (each: up to 6 primitives checked, a hash lookup,
// a heap push) plus the growth of the goal's 2-D field up to the farthest cell the search reads
// (O(1) per cell settled; about the cells within the arc's geodesic length of the goal). Memory
// per plan: 40 bytes per node generated (at most max_nodes) plus a hash entry per (cell, bin)
// state reached; nothing proportional to the grid. Fields: about 4 bytes per cell settled (in
// 32 x 32 tiles) plus a table of one pointer per tile of the grid, within
// `heuristic_cache_bytes` between calls. Fixed: one byte per grid cell (which cells are passable).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "scantour/core/arc_planner.hpp"
#include "scantour/motion/vehicle.hpp"

namespace scantour::motion {

/// The pruning states (grid cell, heading bin) from which a pocket check got out (reached a
/// pose farther than HybridAStar::pocket_escape() from its root, or the start): a bit per state,
/// cells x heading_bins bits (9 bytes a cell at 72 bins). Shared by the shut-in checks of one
/// map (planner::shut_in_flags), which then stop as soon as they meet a state already known.
class EscapeMemo {
 public:
  EscapeMemo(std::size_t cells, int heading_bins)
      : bits_((cells * static_cast<std::size_t>(heading_bins) + 63) / 64, 0) {}
  bool has(std::int64_t state) const {
    const auto s = static_cast<std::uint64_t>(state);
    return state >= 0 && s / 64 < bits_.size() && ((bits_[s / 64] >> (s % 64)) & 1u);
  }
  void add(std::span<const std::int64_t> states) {
    for (std::int64_t state : states) {
      const auto s = static_cast<std::uint64_t>(state);
      if (state >= 0 && s / 64 < bits_.size()) bits_[s / 64] |= std::uint64_t{1} << (s % 64);
    }
  }

 private:
  std::vector<std::uint64_t> bits_;
};

struct HybridAStarOptions {
  int heading_bins = 72;
  double step = 0.0;              ///< m per expansion; 0: 1.5 cell diagonals, at least 0.2 m
  double steer_factor = 1.1;      ///< f_o > 1
  double gear_change_cost = 3.0;  ///< m-equivalent per switch between forward and reverse
  double sample_step = 0.0;       ///< m between collision checks on curves; 0: one cell
  /// Try the analytic expansion every n-th expansion far from the goal, every one when the
  /// heuristic is below `analytic_near` metres.
  int analytic_every = 10;
  double analytic_near = 2.0;
  /// Weight on the heuristic (weighted A*): 1 keeps it admissible up to the discretisation;
  /// larger values expand fewer nodes for a cost at most this factor above the search's best.
  double heuristic_weight = 1.5;
  std::size_t max_nodes = 4'000'000;  ///< memory bound, on top of the caller's stop condition
  /// Bytes the cache of 2-D distance fields (one per goal cell for the heuristic, 8-connected;
  /// one per source cell for lower_bound(), 16-connected) may hold once the calls that use them
  /// return; beyond it the least recently used fields are dropped, and grown again if asked for
  /// again (with the same values: results never depend on what was dropped). A running call keeps
  /// the field it uses alive, so while calls run the memory can exceed the budget by those fields
  /// (each at most about 4 bytes per grid cell). 0 keeps no field between calls.
  std::size_t heuristic_cache_bytes = std::size_t{512} << 20;
  /// lower_bound() and lower_bounds() grow their field to this geodesic radius (m) at most; for a
  /// target beyond it the bound uses the radius instead of the geodesic (which is at least that
  /// long). Infinity: never truncated. Must be > 0.
  double lower_bound_radius = 100.0;
  /// A pocket check for hard arcs (vehicles that may reverse): once a search has made
  /// `pocket_after` expansions without reaching the goal, a search from the goal (every free
  /// heading there) back to the start pose runs for at most `pocket_expansions`, and only while
  /// it stays within pocket_turns turning radii plus two vehicle lengths of the goal (its
  /// analytic curves to the start are checked as far as that radius: a free one is a way out); when
  /// it runs out of poses first, the goal lies in a pocket the vehicle cannot drive into (a notch
  /// between obstacles that the 2-D grid calls connected but the turning radius and footprint
  /// do not fit) and the arc ends kExhausted at once, instead of spending its whole budget.
  /// Otherwise the first search goes on as if never paused (the same result). 0 expansions: no
  /// check.
  std::size_t pocket_after = 2000;
  std::size_t pocket_expansions = 20000;
  double pocket_turns = 2.0;

  Status validate() const;
};

/// The state of HybridAStar's cache of 2-D distance fields.
struct HeuristicCacheStats {
  std::size_t bytes = 0;          ///< held by the cached fields now
  std::size_t peak_bytes = 0;     ///< the most seen at a check, before dropping fields
  std::size_t fields = 0;         ///< fields cached now
  std::size_t created = 0;        ///< fields created (one dropped and asked for again counts twice)
  std::size_t evicted = 0;        ///< fields dropped for the budget
  std::size_t settled_cells = 0;  ///< cells settled by the cached fields now
  /// Tiles of dropped fields kept for reuse by new ones: memory held beside `bytes`.
  std::size_t pooled_bytes = 0;
  /// All tile memory (in use and pooled): the peak of the tiles live at once (of the cached
  /// fields, within the budget after each call, and of the fields running calls grow).
  std::size_t tile_bytes = 0;
};

namespace detail {
class FieldContext;
class DistanceField;
}  // namespace detail

class HybridAStar final : public ArcPlanner {
 public:
  HybridAStar(const density::NavigabilityGrid& grid, const VehicleParams& vehicle,
              const HybridAStarOptions& options = {});
  ~HybridAStar() override;

  ArcResult plan(const ArcQuery& query, const StopCondition& stop) const override;
  std::string name() const override { return "hybrid-a*"; }
  /// The shortest way over passable cells (from the cell of `from`: its 16-connected Dijkstra
  /// field, whose long steps (1, 2) are shortcuts of a straight and a diagonal step and are
  /// taken where one of the two cells beside their middle is passable), truncated at
  /// `lower_bound_radius` (min(geodesic, radius)), shrunk by the 16-connected grid's worst
  /// excess over a straight line (a factor of 1 / cos(atan(1/2) / 2) = 1.0275) and by two cell
  /// diagonals for the ends' offsets from their cell centres; never below the straight line.
  /// Infinity when the two lie in different components of passable ground (plan() then finds no
  /// path either way). Valid in both directions (the grid distance is symmetric). A function of the
  /// two positions only. Cost: the growth of one field to the radius, once per source cell while it
  /// stays cached.
  double lower_bound(const Vec2d& from, const Vec2d& to) const override;
  /// lower_bound(from, t) for every target t, from one field grown once to the radius:
  /// O(cells within the radius + targets).
  void lower_bounds(const Vec2d& from, std::span<const Vec2d> targets,
                    std::span<double> out) const override;
  /// The 2-D distance the search's heuristic reads at `at` for arcs to `goal` (m): the exact
  /// Dijkstra distance over passable cells from the goal's cell to the cell of `at`, infinity
  /// when not connected (or off the grid). Grows the goal's field as far as needed.
  double grid_distance(const Vec2d& goal, const Vec2d& at) const;
  HeuristicCacheStats heuristic_cache_stats() const;
  /// The vehicle is shut in at `at` (in any heading it fits in there), away from `start`: a
  /// search from `at` towards the start pose ran out of poses within `max_expansions` without
  /// meeting it and without getting farther than pocket_escape() from `at`. Returns its expansions;
  /// nullopt when the search met the start, got that far, ran out of budget or `stop` ended it,
  /// or when the vehicle may not reverse (the check needs every drive reversed to be a drive).
  /// A proof at the search's resolution, as plan()'s kExhausted is: plan() from the start to `at`
  /// then finds no path either (HybridAStarOptions::pocket_after). When shut in and `covered` is
  /// given, it receives the cells (grid indices, sorted) of the reference points of every pose
  /// that search reached: the pocket, ground the grid may call reachable that no drive from the
  /// start enters (every drive reversed is a drive).
  std::optional<std::size_t> shut_in(const Vec2d& at, const Pose2& start,
                                     std::size_t max_expansions, const StopCondition& stop,
                                     std::vector<std::uint32_t>* covered = nullptr,
                                     const EscapeMemo* known = nullptr,
                                     std::vector<std::int64_t>* reached = nullptr) const;
  // Sharing what earlier checks found: a search that reaches a state of `known` (states earlier
  // checks got out from) has got out too, since every drive reversed is a drive. When this
  // check gets out, the states it reached are appended to `reached` (when given), for the
  // caller to add to `known`.
  /// m: how far from its root the pocket check looks (HybridAStarOptions::pocket_turns).
  double pocket_escape() const;
  const FootprintChecker& checker() const { return checker_; }

 private:
  struct FieldCache;
  /// The field rooted at cell (i, j), from the cache or new (then `created`).
  /// `sixteen`: the 16-connected field of the lower bounds, else the heuristic's 8-connected one.
  std::shared_ptr<detail::DistanceField> field_for(int i, int j, bool& created,
                                                   bool sixteen = false) const;
  /// Records the bytes of a field a call used (if it is still cached), then drops least
  /// recently used fields until the cache is within its budget.
  void trim_cache(const detail::DistanceField& used) const;
  double bound_from(detail::DistanceField& field, const Vec2d& from, const Vec2d& to) const;
  /// The pocket check of plan() and shut_in(), from `at` in the headings `yaws`.
  std::optional<std::size_t> pocket(const std::vector<double>& yaws, const Vec2d& at,
                                    const Pose2& start, std::size_t max_expansions,
                                    const StopCondition& stop,
                                    std::vector<std::uint32_t>* covered = nullptr,
                                    const EscapeMemo* known = nullptr,
                                    std::vector<std::int64_t>* reached = nullptr) const;

  const density::NavigabilityGrid* grid_;
  VehicleParams vehicle_;
  HybridAStarOptions opt_;
  FootprintChecker checker_;
  std::unique_ptr<detail::FieldContext> context_;
  std::unique_ptr<FieldCache> cache_;
};

}  // namespace scantour::motion
