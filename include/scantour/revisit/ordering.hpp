#pragma once
// Does the covariance cost of a tour predict what its order buys? For each SLAM state of the
// study, the same revisit positions are driven in several orders (the GA order, random orders,
// the worst order under the covariance cost, and a greedy oracle order that looks ahead in the
// simulation), all without new landmarks, and Eq. 11 is taken at equal steps driven (the GA
// order's step count). The ratio is then regressed on the order's predicted cost
// (docs/revisit.md, "Does the covariance order matter?").

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "scantour/core/status.hpp"
#include "scantour/revisit/study.hpp"
#include "scantour/tour/atsp.hpp"

namespace scantour::revisit {

/// The most expensive closed tour under `m` (the worst order under the paper's cost): the
/// cheapest tour under K - c, with K above every entry, found by our local search and by the GA
/// (the better of the two for the original cost). Exact (Held-Karp) when m has at most
/// tour::kMaxExactNodes nodes. Every closed tour has n legs, so minimising the sum of K - c
/// maximises the sum of c. `cost` is the original cost. The local search and the GA get
/// `seconds` of wall time each (> 0).
Result<tour::AtspRoute> worst_closed_tour(const tour::AtspMatrix& m, std::uint64_t seed,
                                          double seconds = 30.0);

/// The greedy oracle (a positive control, not a planner): from `start`, repeatedly drive to the
/// remaining node whose leg lowers the trace sum of the first `tracked` landmarks the most per
/// control step in that very simulation (its noise included), then return to node 0. Ties go to
/// the lower node. Returns the closed order (0 first). Legs are tried on `threads` threads; the
/// result does not depend on it. Needs nodes[0] to be where `start` is.
std::vector<int> greedy_oracle_order(const Simulation& start,
                                     const std::vector<Eigen::Vector2d>& nodes, int tracked,
                                     bool allow_new, int threads);

/// Ordinary least squares y = a + b x with the two-sided 95% confidence interval of b
/// (Student t with n - 2 - lost_dof degrees of freedom; lost_dof counts fixed effects removed
/// before the fit) and R^2. Needs at least 3 points and some spread in x.
struct LineFit {
  int n = 0;
  double intercept = 0.0, slope = 0.0, slope_lower = 0.0, slope_upper = 0.0;
  double slope_se = 0.0, r2 = 0.0;
};
Result<LineFit> fit_line(const std::vector<double>& x, const std::vector<double>& y,
                         int lost_dof = 0);
/// Two-sided quantile of Student's t (Cornish-Fisher expansion; within 1e-3 for dof >= 5).
double t_quantile(double p, double dof);

struct OrderingOptions {
  StudyOptions study;           ///< the states, world, filter and GA (states = the states to run)
  int random_orders = 50;       ///< random orders per state
  int threads = 2;              ///< results do not depend on it
  double worst_seconds = 30.0;  ///< wall-time budget of each search for the worst order, s (> 0)
  Status validate() const;
};

enum class OrderKind { kGa, kRandom, kWorst, kGreedyOracle };
const char* to_string(OrderKind k);

struct OrderRun {
  OrderKind kind = OrderKind::kRandom;
  int state = 0, index = 0;
  std::vector<int> order;
  double predicted_cost = 0.0;  ///< closed-tour cost in the covariance matrix
  double relative_cost = 0.0;   ///< predicted_cost / the GA order's
  double ratio_at_equal = 0.0;  ///< Eq. 11 after the GA order's steps (or at the end if shorter)
  double ratio_at_end = -1.0;   ///< Eq. 11 at the end of the tour (-1: not driven to the end)
  int steps = 0;                ///< steps driven (at least the GA order's, unless shorter)
  bool complete = false;        ///< the whole tour was driven
};

struct OrderingState {
  int state = 0;
  int positions = 0;
  int equal_steps = 0;  ///< the GA order's steps
  double start_sum = 0.0;
  double ga_cost = 0.0, worst_cost = 0.0, greedy_cost = 0.0;
  double random_cost_min = 0.0, random_cost_mean = 0.0, random_cost_max = 0.0;
  double ga_ratio = 0.0, worst_ratio = 0.0, greedy_ratio = 0.0;
  double random_ratio_min = 0.0, random_ratio_mean = 0.0, random_ratio_max = 0.0;
  double random_below_ga = 0.0;  ///< share of random orders with a lower ratio than the GA's
  LineFit fit;                   ///< ratio_at_equal on relative_cost (GA, random, worst)
  double seconds = 0.0;
};

struct OrderingResult {
  OrderingOptions options;
  std::vector<OrderingState> states;
  std::vector<OrderRun> runs;
  /// Pooled over the states with a fixed effect per state (x and y centred per state): the
  /// GA, random and worst orders; the greedy oracle is left out (it is a positive control).
  LineFit pooled;
  double seconds = 0.0;
};

/// Seeds: the GA order is the study's run 0 of each state, every order is driven with the
/// execution seed of the study's run 0 (common random numbers), random orders and the worst
/// order take seeds derived from study.seed. Deterministic for a seed.
Result<OrderingResult> run_ordering(const OrderingOptions& options, const Progress& progress = {});

}  // namespace scantour::revisit
