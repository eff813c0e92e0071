// The tour search at scale (tour/search.hpp) against ground truth: the exact DP on symmetric and
// asymmetric matrices, the exhaustive search on heading-dependent Reeds-Shepp arcs; its lower
// bound never above an optimum; its budgets and statuses.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <iostream>
#include <numbers>

#include "scantour/core/random.hpp"
#include "scantour/motion/curves.hpp"
#include "scantour/tour/arc_cache.hpp"
#include "scantour/tour/search.hpp"
#include "scantour/tour/solvers.hpp"

namespace scantour::tour {
namespace {

struct Instance {
  std::vector<Vec2d> pos;
  std::vector<std::vector<double>> cost;
  VisibilityMatrix vis;
};

/// n candidates, m POIs seen by 1 to `max_seers` candidates each (every candidate sees at
/// least its own POI when `tsp`); Euclidean costs, or asymmetric with a climbing penalty.
Instance random_instance(Rng& rng, int n, int m, bool asymmetric, int max_seers, bool tsp) {
  Instance in;
  std::vector<double> h;
  for (int i = 0; i <= n; ++i) {
    in.pos.emplace_back(rng.uniform(0, 100), rng.uniform(0, 100));
    h.push_back(rng.uniform(0, 30));
  }
  const auto N = static_cast<std::size_t>(n) + 1;
  in.cost.assign(N, std::vector<double>(N, 0.0));
  for (std::size_t i = 0; i < N; ++i)
    for (std::size_t j = 0; j < N; ++j)
      if (i != j)
        in.cost[i][j] =
            (in.pos[i] - in.pos[j]).norm() + (asymmetric ? std::max(0.0, h[j] - h[i]) : 0.0);
  std::vector<std::vector<PoiId>> rows(static_cast<std::size_t>(n));
  if (tsp) {
    for (int v = 0; v < n; ++v) rows[static_cast<std::size_t>(v)].push_back(PoiId(v));
    m = n;
  } else {
    for (int q = 0; q < m; ++q) {
      const int seers = 1 + static_cast<int>(rng.below(static_cast<std::uint64_t>(max_seers)));
      for (int s = 0; s < seers; ++s)
        rows[rng.below(static_cast<std::uint64_t>(n))].push_back(PoiId(q));
    }
  }
  in.vis = VisibilityMatrix(static_cast<std::size_t>(m), std::move(rows));
  return in;
}

bool distinct(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  return std::adjacent_find(v.begin(), v.end()) == v.end();
}

TEST(Search, MatchesTheExactOptimumOnRandomMatrices) {
  Rng rng(77);
  int count = 0, optimal = 0, proved = 0;
  double gap = 0.0, bound_ratio = 0.0;
  for (int k = 0; k < 240; ++k) {
    const int n = 5 + static_cast<int>(rng.below(12));  // 5..16 candidates
    const bool asym = k % 2 == 1, tsp = k % 3 == 0;
    Instance in = random_instance(rng, n, 2 + static_cast<int>(rng.below(10)), asym, 4, tsp);
    MatrixOracle oracle(in.cost, in.pos);
    CoverageProblem p{in.vis, &oracle};
    SCOPED_TRACE("instance " + std::to_string(k) + " n=" + std::to_string(n));
    const Tour dp = exact_dp(p);
    ASSERT_EQ(dp.status, TourStatus::kOptimal);
    SearchOptions so;
    so.seed = static_cast<std::uint64_t>(k);
    so.iterations = 300;
    const Tour t = search(p, so, StopCondition::never());
    ASSERT_TRUE(t.feasible()) << t.message;
    EXPECT_TRUE(covers(p, t.nodes));
    EXPECT_TRUE(distinct(t.nodes));
    EXPECT_GE(t.cost, dp.cost - 1e-9);
    // The reported cost is the tour's, leg by leg.
    EXPECT_NEAR(evaluate(p, t.nodes).cost, t.cost, 1e-9);
    // The bound holds, and a tour at its bound is called optimal only then.
    EXPECT_LE(t.bound, dp.cost + 1e-9);
    EXPECT_GE(t.bound, 0.0);
    if (t.status == TourStatus::kOptimal) {
      ++proved;
      EXPECT_NEAR(t.cost, dp.cost, 1e-9);
    }
    const LowerBound lb = lower_bound(p, t.cost, StopCondition::never());
    EXPECT_LE(lb.value, dp.cost + 1e-9);
    optimal += t.cost <= dp.cost + 1e-9;
    gap += t.cost / dp.cost - 1.0;
    bound_ratio += t.bound / dp.cost;
    ++count;
  }
  std::cout << count << " instances: optimal " << optimal << ", mean gap " << 100.0 * gap / count
            << "%, proved by the bound " << proved << ", mean bound / optimum "
            << bound_ratio / count << "\n";
  EXPECT_LT(gap / count, 0.0005);
  EXPECT_GE(optimal, count * 98 / 100);
}

TEST(Search, MatchesTheExhaustiveOptimumOnHeadingDependentArcs) {
  // Reeds-Shepp arcs (heading-dependent, asymmetric) through the arc cache; the exhaustive
  // branch and bound over valid tours is the ground truth.
  Rng rng(31);
  int count = 0, optimal = 0;
  double gap = 0.0;
  for (int k = 0; k < 60; ++k) {
    const int n = 3 + static_cast<int>(rng.below(5));  // 3..7 candidates
    std::vector<Vec2d> nodes = {Vec2d(0, 0)};
    for (int v = 0; v < n; ++v) nodes.emplace_back(rng.uniform(-15, 15), rng.uniform(-15, 15));
    const int m = 2 + static_cast<int>(rng.below(4));
    std::vector<std::vector<PoiId>> rows(static_cast<std::size_t>(n));
    for (int q = 0; q < m; ++q) {
      const int seers = 1 + static_cast<int>(rng.below(2));
      for (int s = 0; s < seers; ++s)
        rows[rng.below(static_cast<std::uint64_t>(n))].push_back(PoiId(q));
    }
    auto cache = std::make_shared<ArcCache>(
        std::make_shared<motion::CurveArcPlanner>(3.0, k % 2 == 0), nodes, 36);
    PlannerOracle oracle(cache, rng.uniform(-3, 3), 1.0);
    CoverageProblem p{VisibilityMatrix(static_cast<std::size_t>(m), rows), &oracle};
    SCOPED_TRACE("instance " + std::to_string(k) + " n=" + std::to_string(n));
    const Tour ex = exhaustive(p, {}, StopCondition::never());
    ASSERT_EQ(ex.status, TourStatus::kOptimal);
    SearchOptions so;
    so.seed = static_cast<std::uint64_t>(k);
    so.iterations = 100;
    if (k % 3 == 1) so.turn_weight = 3.0 * std::numbers::pi;  // the first search minds U-turns
    const Tour t = search(p, so, StopCondition::never());
    ASSERT_TRUE(t.feasible()) << t.message;
    EXPECT_TRUE(covers(p, t.nodes));
    EXPECT_TRUE(distinct(t.nodes));
    // Without via points every stop observes something of its own, so the tour is one the
    // exhaustive search ranges over.
    EXPECT_GE(t.cost, ex.cost - 1e-9);
    EXPECT_NEAR(evaluate(p, t.nodes).cost, t.cost, 1e-9);
    EXPECT_LE(t.bound, ex.cost + 1e-9);
    optimal += t.cost <= ex.cost + 1e-9;
    gap += t.cost / ex.cost - 1.0;
    ++count;
  }
  std::cout << count << " heading-dependent instances: optimal " << optimal << ", mean gap "
            << 100.0 * gap / count << "%\n";
  EXPECT_LT(gap / count, 0.03);
  EXPECT_GE(optimal, count * 70 / 100);
}

TEST(Search, RealArcRefinementIsTheSameOnAnyNumberOfThreads) {
  // 40 candidates on Dubins arcs of a wide turning radius (heading matters a lot, so the
  // refinement has work to do): it evaluates its candidates in fixed batches (on parallel_for),
  // so the tour, its cost and the arcs asked for do not depend on the thread count.
  Rng rng(4);
  std::vector<Vec2d> nodes = {Vec2d(0, 0)};
  for (int v = 0; v < 40; ++v) nodes.emplace_back(rng.uniform(-60, 60), rng.uniform(-60, 60));
  std::vector<std::vector<PoiId>> rows(40);
  for (int q = 0; q < 30; ++q)
    for (int s = 0; s < 2; ++s) rows[rng.below(40)].push_back(PoiId(q));
  std::vector<Tour> runs;
  std::vector<std::size_t> arcs;
  for (int threads : {1, 2, 4, 1}) {
    auto cache = std::make_shared<ArcCache>(std::make_shared<motion::CurveArcPlanner>(12.0, false),
                                            nodes, 36);
    PlannerOracle oracle(cache, 0.3, 1.0);
    CoverageProblem p{VisibilityMatrix(30, rows), &oracle};
    SearchOptions so;
    so.iterations = 50;
    so.threads = threads;
    runs.push_back(search(p, so, StopCondition::never()));
    arcs.push_back(cache->planned());
    ASSERT_TRUE(runs.back().feasible());
    EXPECT_TRUE(covers(p, runs.back().nodes));
  }
  for (std::size_t r = 1; r < runs.size(); ++r) {
    EXPECT_EQ(runs[0].nodes, runs[r].nodes) << "run " << r;
    EXPECT_DOUBLE_EQ(runs[0].cost, runs[r].cost) << "run " << r;
    EXPECT_EQ(arcs[0], arcs[r]) << "run " << r;
  }
  EXPECT_GT(arcs[0], 200u);  // the refinement did plan arcs
}

TEST(Search, BoundOnKnownOptima) {
  // Points on a circle: the optimum is the polygon, and the 1-tree bound of a convex polygon's
  // points reaches it (the polygon minus one edge is the minimum spanning tree).
  for (int n : {5, 12, 40}) {
    std::vector<Vec2d> pos;
    for (int i = 0; i < n; ++i)
      pos.emplace_back(100 * std::cos(2 * std::numbers::pi * i / n),
                       100 * std::sin(2 * std::numbers::pi * i / n));
    std::vector<std::vector<double>> c(static_cast<std::size_t>(n),
                                       std::vector<double>(static_cast<std::size_t>(n)));
    for (std::size_t i = 0; i < pos.size(); ++i)
      for (std::size_t j = 0; j < pos.size(); ++j) c[i][j] = (pos[i] - pos[j]).norm();
    std::vector<std::vector<PoiId>> rows;
    for (int v = 1; v < n; ++v) rows.push_back({PoiId(v - 1)});
    MatrixOracle oracle(c, pos);
    CoverageProblem p{VisibilityMatrix(static_cast<std::size_t>(n - 1), rows), &oracle};
    const double polygon = n * (pos[0] - pos[1]).norm();
    const LowerBound lb = lower_bound(p, polygon, StopCondition::never());
    EXPECT_LE(lb.value, polygon + 1e-6);
    EXPECT_GT(lb.value, polygon * (1 - 1e-6)) << n;
    const Tour t = search(p, {}, StopCondition::after_seconds(10));
    EXPECT_NEAR(t.cost, polygon, 1e-6);
    EXPECT_EQ(t.status, TourStatus::kOptimal);
  }
}

Instance big_tsp(int n) {
  Rng rng(5);
  return random_instance(rng, n, n, false, 1, true);
}

TEST(Search, StatusesOnALargeInstance) {
  // 1,500 cities: the budgets end the search, and the status says how.
  Instance in = big_tsp(1500);
  MatrixOracle oracle(in.cost, in.pos);
  CoverageProblem p{in.vis, &oracle};
  SearchOptions so;
  so.bound = false;
  // A step budget far below one descent: the best tour so far, but no local optimum.
  const Tour cut = search(p, so, StopCondition::after_iterations(200));
  EXPECT_EQ(cut.status, TourStatus::kBudgetSpent);
  ASSERT_TRUE(cut.feasible());
  EXPECT_TRUE(covers(p, cut.nodes));
  // Cancelled before it starts: still a covering tour (the construction always ends).
  std::atomic<bool> cancel{true};
  const Tour cancelled = search(p, so, StopCondition::never().with_cancel(&cancel));
  EXPECT_EQ(cancelled.status, TourStatus::kCancelled);
  ASSERT_TRUE(cancelled.feasible());
  EXPECT_TRUE(covers(p, cancelled.nodes));
  // A few rounds, no time limit: the descent ends, so a local optimum.
  so.iterations = 20;
  const Tour rounds = search(p, so, StopCondition::never());
  EXPECT_EQ(rounds.status, TourStatus::kLocalOptimum);
  EXPECT_EQ(rounds.iterations, 20u);
  EXPECT_LT(rounds.cost, cut.cost);
  // The same seed and rounds give the same tour.
  const Tour again = search(p, so, StopCondition::never());
  EXPECT_EQ(again.nodes, rounds.nodes);
}

TEST(Search, InfeasibleNamesThePois) {
  // No candidate can be reached from the start.
  std::vector<std::vector<double>> c = {{0, kNoArc, kNoArc}, {kNoArc, 0, 1}, {kNoArc, 1, 0}};
  MatrixOracle oracle(c, {{0, 0}, {1, 0}, {2, 0}});
  CoverageProblem p{VisibilityMatrix(2, {{PoiId(0)}, {PoiId(1)}}), &oracle};
  const Tour t = search(p, {}, StopCondition::never());
  EXPECT_EQ(t.status, TourStatus::kInfeasible);
  EXPECT_FALSE(t.feasible());
  EXPECT_EQ(t.unobserved, (std::vector<PoiId>{PoiId(0), PoiId(1)}));
  EXPECT_NE(t.message.find("0, 1"), std::string::npos) << t.message;
}

TEST(Search, UncoverablePoisAreListedAndTheRestIsPlanned) {
  Rng rng(8);
  Instance in = random_instance(rng, 10, 6, false, 2, false);
  // POI 6 is seen by nobody.
  std::vector<std::vector<PoiId>> rows;
  for (std::size_t v = 0; v < in.vis.num_viewpoints(); ++v) {
    auto r = in.vis.row(ViewpointId(v));
    rows.emplace_back(r.begin(), r.end());
  }
  MatrixOracle oracle(in.cost, in.pos);
  CoverageProblem p{VisibilityMatrix(7, rows), &oracle};
  const Tour t = search(p, {}, StopCondition::never());
  ASSERT_TRUE(t.feasible());
  EXPECT_NE(std::find(t.unobserved.begin(), t.unobserved.end(), PoiId(6)), t.unobserved.end());
  EXPECT_TRUE(covers(p, t.nodes));
}

TEST(Search, TwoOptAndOrOptKeepTheNodesAndNeverRaiseTheCost) {
  Rng rng(12);
  for (int k = 0; k < 50; ++k) {
    Instance in = random_instance(rng, 30, 20, k % 2 == 1, 3, false);
    MatrixOracle oracle(in.cost, in.pos);
    CoverageProblem p{in.vis, &oracle};
    const Tour start = solve_paper(p);
    const Tour a = two_opt(p, start, StopCondition::never());
    const Tour b = or_opt(p, start, StopCondition::never());
    EXPECT_LE(a.cost, start.cost + 1e-9);
    EXPECT_LE(b.cost, start.cost + 1e-9);
    auto sorted = [](std::vector<int> v) {
      std::sort(v.begin(), v.end());
      return v;
    };
    EXPECT_EQ(sorted(a.nodes), sorted(start.nodes));
    EXPECT_EQ(sorted(b.nodes), sorted(start.nodes));
    EXPECT_EQ(a.status, TourStatus::kLocalOptimum);
  }
}

/// A heading-dependent view of a matrix whose lower bounds lie: three times the cheapest chain.
class LyingOracle final : public ArcOracle {
 public:
  explicit LyingOracle(MatrixOracle& m) : m_(m) {}
  std::size_t size() const override { return m_.size(); }
  Arc arc(int from, double yaw, int to) override { return m_.arc(from, yaw, to); }
  double lower_bound(int from, int to) const override { return 3.0 * m_.lower_bound(from, to); }
  std::size_t planned() const override { return m_.planned(); }
  Vec2d position(int node) const override { return m_.position(node); }

 private:
  MatrixOracle& m_;
};

TEST(Search, ABoundAboveTheCostIsReportedNotCutToTheCost) {
  Rng rng(5);
  Instance in = random_instance(rng, 8, 5, false, 4, false);
  MatrixOracle matrix(in.cost, in.pos);
  LyingOracle oracle(matrix);
  CoverageProblem p{in.vis, &oracle};
  SearchOptions so;
  so.iterations = 50;
  const Tour t = search(p, so, StopCondition::never());
  ASSERT_TRUE(t.feasible()) << t.message;
  // The bound is the one computed, not min(bound, cost), and the check names it.
  EXPECT_GT(t.bound, t.cost * 1.5);
  const Status st = bound_status(t);
  EXPECT_EQ(st.code(), StatusCode::kInternal);
  EXPECT_NE(st.message().find("exceeds its cost"), std::string::npos) << st.message();
  Tour honest = t;
  honest.bound = t.cost;
  EXPECT_TRUE(bound_status(honest).ok());
}

/// Straight lines, except that no arc leads to or from `banned`.
class NoArcsAt final : public ArcPlanner {
 public:
  explicit NoArcsAt(Vec2d banned) : banned_(banned) {}
  ArcResult plan(const ArcQuery& q, const StopCondition& stop) const override {
    if ((q.to - banned_).norm() < 1e-9 || (Vec2d(q.from.x, q.from.y) - banned_).norm() < 1e-9)
      return {};  // kExhausted
    return EuclideanArcPlanner().plan(q, stop);
  }
  std::string name() const override { return "no-arcs-at"; }

 private:
  Vec2d banned_;
};

TEST(Search, TheBoundIsRecomputedOnTheNodesLeftWhenOneIsTakenOut) {
  // POI 1 is seen only from node 2, 50 m out, whose arcs cannot be planned: the refinement
  // takes it out, and the tour observes POI 0 from node 1 (2 m there and back). The bound
  // computed before (with POI 1 a terminal, about 100 m) no longer holds for what is left; the
  // search computes it again.
  const std::vector<Vec2d> nodes = {Vec2d(0, 0), Vec2d(1, 0), Vec2d(50, 0), Vec2d(0, 1)};
  auto cache = std::make_shared<ArcCache>(std::make_shared<NoArcsAt>(nodes[2]), nodes, 36);
  PlannerOracle oracle(cache, 0.0, 1.0);
  CoverageProblem p{VisibilityMatrix(2, {{PoiId(0)}, {PoiId(1)}, {PoiId(0)}}), &oracle};
  SearchOptions so;
  so.iterations = 20;
  const Tour t = search(p, so, StopCondition::never());
  ASSERT_TRUE(t.feasible()) << t.message;
  ASSERT_EQ(t.unobserved.size(), 1u);
  EXPECT_EQ(t.unobserved[0], PoiId(1));
  EXPECT_GT(t.bound, 1.0);
  EXPECT_LE(t.bound, t.cost + 1e-9) << "the bound of the problem before node 2 was taken out";
  EXPECT_TRUE(bound_status(t).ok()) << bound_status(t).message();
}

}  // namespace
}  // namespace scantour::tour

// White box: the engine's cost deltas (edges and turns) against the cost summed afresh after
// every move it makes.
#include "../../src/tour/engine.hpp"

namespace scantour::tour {
namespace {

TEST(SearchEngine, BoundsNarrowedToFloatRoundDown) {
  // Rounding to nearest would raise about half of these by up to 6e-8 relative.
  Rng rng(12);
  int raised = 0;
  for (int k = 0; k < 20000; ++k) {
    const double x = rng.uniform(0.0, 1000.0) * (k % 2 ? 1.0 : 1e-3);
    const float f = detail::narrow_down(x);
    EXPECT_LE(static_cast<double>(f), x) << x;
    // The largest such float: the next one up is above x.
    EXPECT_GT(static_cast<double>(std::nextafter(f, INFINITY)), x) << x;
    raised += static_cast<double>(static_cast<float>(x)) > x;
  }
  EXPECT_GT(raised, 1000) << "the test draws numbers that round up to nearest";
  EXPECT_EQ(detail::narrow_down(2.0), 2.0f);
  EXPECT_EQ(detail::narrow_down(detail::kBig), INFINITY);
  EXPECT_EQ(detail::narrow_down(INFINITY), INFINITY);
}

TEST(SearchEngine, DeltasMatchTheSummedCostWithAndWithoutTurns) {
  Rng rng(21);
  std::size_t moves = 0;
  for (int k = 0; k < 40; ++k) {
    const int n = 20 + static_cast<int>(rng.below(60));
    Instance in = random_instance(rng, n, n / 2, k % 2 == 1, 4, k % 4 == 0);
    MatrixOracle oracle(in.cost, in.pos);
    std::vector<char> eligible(static_cast<std::size_t>(n) + 1, 1), need(in.vis.num_pois(), 0);
    eligible[0] = 0;
    for (std::size_t q = 0; q < need.size(); ++q) need[q] = !in.vis.column(PoiId(q)).empty();
    detail::EngineOptions eo;
    eo.seed = static_cast<std::uint64_t>(k);
    eo.neighbours = 6;
    if (k % 3 != 0) {
      eo.turn_weight = rng.uniform(5, 50);
      eo.start_yaw = rng.uniform(-3, 3);
      eo.positions = in.pos;
    }
    detail::Engine e(detail::WorkingCost::dense(oracle.dense_costs(), oracle.size()), in.vis,
                     eligible, need, k % 2 == 0, eo);
    e.set_checking(true);
    e.set_tour({});
    ASSERT_TRUE(e.descend_all(StopCondition::never()));
    const double after_descent = e.cost();
    for (int r = 0; r < 30; ++r) ASSERT_TRUE(e.ruin_and_recreate(StopCondition::never()));
    EXPECT_LT(e.max_drift(), 1e-6 * std::max(1.0, after_descent)) << "instance " << k;
    EXPECT_TRUE(e.covers_all());
    moves += e.moves_applied();
  }
  EXPECT_GT(moves, 400u);
}

}  // namespace
}  // namespace scantour::tour
