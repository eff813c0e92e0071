#pragma once
// The Split step (route first, cluster second: Beasley 1983; Prins 2004's split): a tour's fixed
// order of nodes cut into consecutive shifts, each from its vehicle's depot through a run of
// consecutive nodes and back to its end depot, within the vehicle's longest shift
// (docs/algorithms.md, "Shifts: the Split step").
//
// A shift of vehicle v over the nodes a..b lasts
//     overhead_v + from_depot_v[a] + service[a] + leg[a] + service[a+1] + ... + service[b]
//     + to_depot_v[b]
// (leg[i]: node i to node i + 1). Nodes outside every shift are left out; a left-out node loses
// its value, an inner leg's value counts only when both its ends are in one shift. The split
// minimises, in this order (lexicographic): the value left out, the number of shifts, the
// total duration. With fleet enough and every node fitting a shift alone, nothing is left
// out and the split is the classical one (fewest shifts, then least time).
//
// Exact for the fixed order by a dynamic programme over (node, shifts used per vehicle group),
// vehicles with the same depots, limit and overhead pooled into one group: O(n b G S) for n
// nodes, b the most nodes a shift holds, G groups and S the count vectors (the product of one
// plus each group's shifts); memory O(n S).

#include <cstddef>
#include <string>
#include <vector>

#include "scantour/core/status.hpp"

namespace scantour::tour {

/// One vehicle of the split: its shifts' limit, overhead and depot transits (s).
struct SplitVehicle {
  std::vector<double> from_depot;  ///< per node: the depot to the node
  std::vector<double> to_depot;    ///< per node: the node to the end depot
  double overhead = 0.0;           ///< per shift
  double max_shift = 0.0;          ///< the longest shift
  int shifts = 1;                  ///< shifts it may drive (>= 0)
};

struct SplitProblem {
  std::vector<double> service;  ///< per node, s
  std::vector<double> leg;      ///< n - 1: node i to node i + 1, s
  /// What leaving a node out costs (>= 0; empty: 1 each), and each inner leg's value (n - 1,
  /// counted when both its ends are in one shift; empty: 0).
  std::vector<double> node_value, leg_value;
  std::vector<SplitVehicle> vehicles;
  /// The most states the programme keeps: (nodes + 1) times the count vectors (the product of
  /// one plus each group's shifts), about 40 bytes each; a larger problem is refused.
  std::size_t max_states = std::size_t{1} << 23;

  /// Empty if the sizes agree and every number is finite and >= 0; else names the field.
  Status validate() const;
};

struct SplitShift {
  int vehicle = 0;                  ///< index into SplitProblem::vehicles
  int shift = 0;                    ///< the vehicle's shift, 0-based in tour order
  std::size_t first = 0, last = 0;  ///< nodes first..last
  double duration = 0.0;            ///< s
};

struct SplitResult {
  std::vector<SplitShift> shifts;     ///< in tour order
  std::vector<std::size_t> left_out;  ///< nodes in no shift, ascending
  /// Nodes that fit no vehicle's shift even alone (a subset of left_out).
  std::vector<std::size_t> too_long;
  double value_left_out = 0.0;
  double duration = 0.0;  ///< the shifts' total, s
};

/// The optimal split of `p`'s order (validate() first: an invalid problem is refused).
Result<SplitResult> split_tour(const SplitProblem& p);

/// The duration of vehicle `v`'s shift over nodes first..last (no check of the limit).
double shift_duration(const SplitProblem& p, int v, std::size_t first, std::size_t last);

/// Lower bounds of a split that keeps every node of `p` (fixed order, any fleet size): the
/// fewest shifts, the least total duration. From the work that every split does: each node's
/// service, the legs less the k - 1 longest (the cuts of k shifts), each shift's overhead and
/// its two shortest depot transits, against the longest limit (docs/algorithms.md).
struct SplitBound {
  int shifts = 0;         ///< 0 when some node fits no shift alone
  double duration = 0.0;  ///< s
};
SplitBound split_bound(const SplitProblem& p);

}  // namespace scantour::tour
