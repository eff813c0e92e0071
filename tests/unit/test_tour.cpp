// The tour layer against ground truth: exhaustive search and the exact DP agree on many random
// instances; the paper's method, 2-opt, Or-opt and our local search keep their promises.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <iostream>

#include "scantour/core/random.hpp"
#include "scantour/tour/search.hpp"
#include "scantour/tour/solvers.hpp"

namespace scantour::tour {
namespace {

struct Instance {
  std::vector<Vec2d> pos;  // pos[0] = start
  std::vector<std::vector<double>> cost;
  VisibilityMatrix vis;
};

/// n candidate nodes and m POIs. Each POI is seen by 1 to 3 nodes (indirect nodes see several
/// POIs when `indirect`). Costs: Euclidean, or asymmetric but metric (a climbing penalty
/// max(0, h_j - h_i) added).
/// With `nonmetric`, costs are drawn independently (the triangle inequality fails often): the
/// branch and bound must then bound the rest of a tour by chains, not single arcs.
Instance random_instance(Rng& rng, int n, int m, bool asymmetric, bool indirect,
                         bool nonmetric = false) {
  Instance in;
  std::vector<double> h;
  for (int i = 0; i <= n; ++i) {
    in.pos.emplace_back(rng.uniform(0, 100), rng.uniform(0, 100));
    h.push_back(rng.uniform(0, 30));
  }
  in.cost.assign(static_cast<std::size_t>(n) + 1,
                 std::vector<double>(static_cast<std::size_t>(n) + 1, 0.0));
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      double c = (in.pos[static_cast<std::size_t>(i)] - in.pos[static_cast<std::size_t>(j)]).norm();
      if (asymmetric)
        c += std::max(0.0, h[static_cast<std::size_t>(j)] - h[static_cast<std::size_t>(i)]);
      if (nonmetric) c = rng.uniform(5.0, 100.0);
      in.cost[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = i == j ? 0.0 : c;
    }
  std::vector<std::vector<PoiId>> rows(static_cast<std::size_t>(n));
  for (int q = 0; q < m; ++q) {
    const int seers = indirect ? 1 + static_cast<int>(rng.below(3)) : 1;
    for (int s = 0; s < seers; ++s)
      rows[rng.below(static_cast<std::uint64_t>(n))].push_back(PoiId(q));
  }
  in.vis = VisibilityMatrix(static_cast<std::size_t>(m), std::move(rows));
  return in;
}

TEST(Tour, Figure2WorkedExample) {
  // Seven nodes A..G (1..7) and five POIs, start at the origin. E is nearest among those with
  // the highest score (3 POIs at 2 m: 1.5), then G completes the cover (2 POIs at 4 m: 0.5).
  enum { A = 1, B, C, D, E, F, G };
  const std::vector<Vec2d> pos = {{0, 0}, {1, 1}, {1, -1}, {3, 1}, {5, 1}, {2, 0}, {5, -1}, {6, 0}};
  std::vector<std::vector<PoiId>> rows = {{PoiId(0)},
                                          {PoiId(1)},
                                          {PoiId(0), PoiId(1)},
                                          {PoiId(4)},
                                          {PoiId(0), PoiId(1), PoiId(2)},
                                          {PoiId(3)},
                                          {PoiId(3), PoiId(4)}};
  std::vector<std::vector<double>> cost(8, std::vector<double>(8));
  for (std::size_t i = 0; i < 8; ++i)
    for (std::size_t j = 0; j < 8; ++j) cost[i][j] = (pos[i] - pos[j]).norm();
  MatrixOracle oracle(cost, pos);
  CoverageProblem p{VisibilityMatrix(5, rows), &oracle};
  EXPECT_EQ(p.visibility.weights(), (std::vector<int>{1, 1, 2, 1, 3, 1, 2}));
  const Tour t = solve_paper(p);
  ASSERT_EQ(t.nodes, (std::vector<int>{E, G}));
  EXPECT_EQ(t.status, TourStatus::kLocalOptimum);
  EXPECT_TRUE(t.unobserved.empty());
  EXPECT_NEAR(t.cost, 2.0 + 4.0 + 6.0, 1e-12);
  EXPECT_EQ(t.arcs_planned, 3u);  // S->E, E->G, G->S: nothing else was planned
  // The weights after each choice, as the paper's Figure 2 shows them.
  CoverageState w(p.visibility, CoverageState::Update::kPaper);
  w.choose(ViewpointId(E - 1));
  EXPECT_EQ(w.weights(), (std::vector<int>{0, 0, 0, 1, 0, 1, 2}));
  w.choose(ViewpointId(G - 1));
  EXPECT_EQ(w.weights(), (std::vector<int>{0, 0, 0, 0, 0, 0, 0}));
}

TEST(Tour, ExhaustiveAndExactAgreeAndHeuristicsKeepTheirPromises) {
  Rng rng(2024);
  int instances = 0, paper_optimal = 0;
  double paper_gap = 0, ours_gap = 0, ours_gap_nonmetric = 0;
  int metric_instances = 0, nonmetric_instances = 0;
  for (int k = 0; k < 240; ++k) {
    const int n = 4 + static_cast<int>(rng.below(9));  // 4..12 nodes
    const int m = 2 + static_cast<int>(rng.below(7));
    const bool asym = k % 2 == 1, indirect = k % 4 >= 2, nonmetric = k % 3 == 0;
    Instance in = random_instance(rng, n, m, asym, indirect, nonmetric);
    MatrixOracle oracle(in.cost, in.pos);
    CoverageProblem p{in.vis, &oracle};
    SCOPED_TRACE("instance " + std::to_string(k) + " n=" + std::to_string(n) +
                 " m=" + std::to_string(m));
    const Tour ex = exhaustive(p, {}, StopCondition::after_seconds(30));
    const Tour dp = exact_dp(p);
    ASSERT_EQ(ex.status, TourStatus::kOptimal);
    ASSERT_EQ(dp.status, TourStatus::kOptimal);
    // The DP ranges over every covering subset in any order; the exhaustive search over valid
    // tours (each node observes something new). On metric costs a node that adds nothing can be
    // dropped at no loss, so the two agree; on non-metric ones such a node can be a shortcut.
    if (nonmetric)
      ASSERT_GE(ex.cost, dp.cost - 1e-9);
    else
      ASSERT_NEAR(ex.cost, dp.cost, 1e-9);
    if (n <= 8) {  // full enumeration, no pruning: the same optimum
      ExhaustiveOptions all;
      all.branch_and_bound = false;
      std::size_t count = 0;
      all.on_tour = [&](double, const std::vector<int>&) { ++count; };
      const Tour full = exhaustive(p, all, StopCondition::after_seconds(30));
      ASSERT_NEAR(full.cost, ex.cost, 1e-9);
      EXPECT_EQ(count, full.tours_checked);
      EXPECT_GE(full.tours_checked, ex.tours_checked);
    }
    const Tour paper = solve_paper(p);
    ASSERT_TRUE(paper.feasible());
    const Tour opt2 = two_opt(p, paper, StopCondition::after_seconds(10));
    const Tour oropt = or_opt(p, paper, StopCondition::after_seconds(10));
    SearchOptions so;
    so.seed = static_cast<std::uint64_t>(k);
    so.iterations = 200;
    so.insert_moves = nonmetric;  // via points pay only where the triangle inequality fails
    const Tour ours = search(p, so, StopCondition::after_seconds(10), &paper);
    EXPECT_LE(opt2.cost, paper.cost + 1e-9);
    EXPECT_LE(oropt.cost, paper.cost + 1e-9);
    // Our local search may keep a node that adds nothing (a shortcut on non-metric costs), so
    // its floor is the DP's optimum.
    EXPECT_GE(ours.cost, dp.cost - 1e-9);
    EXPECT_TRUE(covers(p, ours.nodes));
    EXPECT_TRUE(covers(p, ex.nodes));
    EXPECT_TRUE(covers(p, dp.nodes));
    if (paper.unobserved.empty()) {
      EXPECT_LE(ours.cost, paper.cost + 1e-9);
    }
    // A tour is a list of distinct candidate nodes.
    std::vector<int> sorted = ours.nodes;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end());
    ++instances;
    if (paper.unobserved.empty()) {
      paper_optimal += paper.cost <= dp.cost + 1e-9;
      paper_gap += paper.cost / dp.cost - 1;
    }
    (nonmetric ? ours_gap_nonmetric : ours_gap) += ours.cost / dp.cost - 1;
    ++(nonmetric ? nonmetric_instances : metric_instances);
  }
  EXPECT_GE(instances, 200);
  std::cout << instances << " instances (a third non-metric): mean gap to the DP optimum, paper "
            << 100 * paper_gap / instances << "%, ours " << 100 * ours_gap / metric_instances
            << "% on metric costs and " << 100 * ours_gap_nonmetric / nonmetric_instances
            << "% on non-metric ones; paper optimal on " << paper_optimal << "\n";
  EXPECT_LT(ours_gap / metric_instances, 0.001);
  EXPECT_LT(ours_gap_nonmetric / nonmetric_instances, 0.02);
}

TEST(Tour, BoundedEvaluationPrunesOnlyToursThatCannotBeatTheBound) {
  Rng rng(99);
  int pruned = 0, kept = 0;
  for (int k = 0; k < 200; ++k) {
    Instance in = random_instance(rng, 8, 5, k % 2 == 1, true, k % 3 == 0);
    MatrixOracle oracle(in.cost, in.pos);
    CoverageProblem p{in.vis, &oracle};
    // The closure bound holds for chains: never above a direct arc or a two-arc detour.
    for (int a = 0; a <= 8; ++a)
      for (int b = 0; b <= 8; ++b)
        for (int c = 0; c <= 8; ++c)
          if (a != b && b != c && a != c) {
            ASSERT_LE(oracle.lower_bound(a, c),
                      oracle.arc(a, 0, b).cost + oracle.arc(b, 0, c).cost + 1e-9);
          }
    std::vector<int> nodes = {1, 2, 3, 4, 5, 6, 7, 8};
    for (std::size_t i = nodes.size(); i > 1; --i) std::swap(nodes[i - 1], nodes[rng.below(i)]);
    nodes.resize(1 + rng.below(8));
    const Tour full = evaluate(p, nodes);
    const double bound = full.cost * rng.uniform(0.7, 1.3);
    const Tour b = evaluate(p, nodes, bound);
    if (b.pruned) {
      ++pruned;
      EXPECT_GE(full.cost, bound - 1e-9);
      EXPECT_FALSE(b.feasible());
    } else {
      ++kept;
      EXPECT_DOUBLE_EQ(b.cost, full.cost);
      EXPECT_EQ(b.legs.size(), nodes.size() + 1);
    }
  }
  EXPECT_GT(pruned, 20);
  EXPECT_GT(kept, 20);
}

TEST(Tour, UnreachableNodesAndUncoverablePoisAreReported) {
  // Node 2 cannot be reached; POI 2 is seen by nobody.
  std::vector<std::vector<double>> c = {
      {0, 1, kNoArc, 2}, {1, 0, kNoArc, 1}, {kNoArc, kNoArc, 0, kNoArc}, {2, 1, kNoArc, 0}};
  MatrixOracle oracle(c, {{0, 0}, {1, 0}, {5, 5}, {2, 0}});
  CoverageProblem p{VisibilityMatrix(3, {{PoiId(0)}, {PoiId(1)}, {}}), &oracle};
  const Tour t = solve_paper(p);
  EXPECT_TRUE(t.feasible());
  EXPECT_FALSE(t.complete());
  // POI 1: only node 2 sees it, and node 2 cannot be reached; POI 2: nobody sees it.
  EXPECT_EQ(t.unobserved, (std::vector<PoiId>{PoiId(1), PoiId(2)}));
  EXPECT_FALSE(t.message.empty());
  const Tour ex = exhaustive(p, {}, StopCondition::after_seconds(5));
  EXPECT_EQ(ex.status, TourStatus::kInfeasible);  // the coverable POI 1 cannot be covered
  EXPECT_EQ(p.uncoverable(), (std::vector<PoiId>{PoiId(2)}));
}

TEST(Tour, ExhaustiveRespectsItsBudget) {
  Rng rng(5);
  Instance in = random_instance(rng, 12, 12, false, false);
  MatrixOracle oracle(in.cost, in.pos);
  CoverageProblem p{in.vis, &oracle};
  ExhaustiveOptions all;
  all.branch_and_bound = false;
  const Tour t = exhaustive(p, all, StopCondition::after_iterations(1000));
  EXPECT_EQ(t.status, TourStatus::kBudgetSpent);
  // Stopped before any tour was found: the budget is spent, nothing is proved infeasible.
  const Tour none = exhaustive(p, all, StopCondition::after_iterations(1));
  EXPECT_FALSE(none.feasible());
  EXPECT_EQ(none.status, TourStatus::kBudgetSpent);
  // A cancel says so, whatever else the condition holds.
  std::atomic<bool> cancel{true};
  const Tour cancelled =
      exhaustive(p, all,
                 StopCondition::any_of({StopCondition::after_seconds(60),
                                        StopCondition::never().with_cancel(&cancel)}));
  EXPECT_EQ(cancelled.status, TourStatus::kCancelled);
}

TEST(Tour, ExhaustiveOptionsAreValidated) {
  EXPECT_TRUE(ExhaustiveOptions{}.validate().ok());
  ExhaustiveOptions o;
  o.incumbent = {2, 3, 2};
  EXPECT_NE(o.validate().message().find("incumbent"), std::string::npos);
  o.incumbent = {0};
  EXPECT_NE(o.validate().message().find("incumbent"), std::string::npos);
  o.incumbent = {3, 1, 2};
  o.max_new_arcs = 0;  // only arcs planned already
  EXPECT_TRUE(o.validate().ok());
}

}  // namespace
}  // namespace scantour::tour
