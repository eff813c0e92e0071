// The covering search's sparse mode (SearchOptions::CostTable, src/tour/sparse_cost.hpp): the
// grid's nearest points against a scan; the arc cache's sparse rows against full rows; forced on
// at small sizes, its tours against exact and exhaustive optima and against the dense mode; its
// bound never above an optimum; and a run at 2 x 10^4 nodes that covers every POI without an
// n x n table.

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <iostream>

#include "../../src/tour/nearest.hpp"
#include "../../src/tour/sparse_cost.hpp"
#include "covering_city.hpp"
#include "scantour/core/random.hpp"
#include "scantour/motion/curves.hpp"
#include "scantour/tour/arc_cache.hpp"
#include "scantour/tour/coordinate_oracle.hpp"
#include "scantour/tour/search.hpp"
#include "scantour/tour/solvers.hpp"

namespace scantour::tour {
namespace {

using CostTable = SearchOptions::CostTable;

TEST(SparseNearest, ListsAreTheNearestByAScan) {
  Rng rng(5);
  for (int k = 0; k < 30; ++k) {
    const int n = 1 + static_cast<int>(rng.below(300));
    std::vector<Vec2d> pts;
    for (int i = 0; i < n; ++i) {
      // Clusters, a line and duplicates among uniform points.
      const double kind = rng.uniform();
      if (kind < 0.2 && !pts.empty())
        pts.push_back(pts[rng.below(pts.size())]);
      else if (kind < 0.4)
        pts.emplace_back(rng.uniform(0, 1000), 3.0);
      else
        pts.emplace_back(rng.uniform(0, 100), rng.uniform(0, 100) * (k % 3 == 0 ? 0.01 : 1.0));
    }
    std::vector<int> pool;
    for (int i = 0; i < n; ++i)
      if (k % 2 == 0 || rng.uniform() < 0.6) pool.push_back(i);
    const std::size_t K = 1 + rng.below(12);
    std::vector<double> radius;
    const std::vector<int> near =
        detail::nearest_points(pts, k % 2 == 0 ? std::vector<int>{} : pool, K, &radius);
    for (int i : pool) {
      std::vector<std::pair<double, int>> all;
      for (int u : pool)
        if (u != i)
          all.emplace_back(
              (pts[static_cast<std::size_t>(u)] - pts[static_cast<std::size_t>(i)]).norm(), u);
      std::sort(all.begin(), all.end());
      for (std::size_t t = 0; t < K; ++t) {
        const int got = near[static_cast<std::size_t>(i) * K + t];
        if (t >= all.size()) {
          EXPECT_EQ(got, -1);
          continue;
        }
        ASSERT_GE(got, 0);
        EXPECT_EQ(got, all[t].second) << "point " << i << " rank " << t;
      }
      if (all.size() >= K) {
        EXPECT_DOUBLE_EQ(radius[static_cast<std::size_t>(i)], all[K - 1].first);
      }
    }
  }
}

TEST(SparseArcCache, SparseRowsGiveTheFullRowsBounds) {
  Rng rng(8);
  std::vector<Vec2d> nodes;
  for (int i = 0; i < 300; ++i) nodes.emplace_back(rng.uniform(-100, 100), rng.uniform(-100, 100));
  auto planner = std::make_shared<motion::CurveArcPlanner>(4.0, true);
  ArcCache full(planner, nodes, 36, ArcCache::BoundRows::kFull);
  ArcCache sparse(planner, nodes, 36, ArcCache::BoundRows::kSparse);
  EXPECT_FALSE(full.sparse_rows());
  EXPECT_TRUE(sparse.sparse_rows());
  int unknown = 0;
  for (int t = 0; t < 3000; ++t) {
    const NodeIndex a(static_cast<std::size_t>(rng.below(nodes.size())));
    const NodeIndex b(static_cast<std::size_t>(rng.below(nodes.size())));
    EXPECT_EQ(full.lower_bound(a, b), sparse.lower_bound(a, b));
    // A sparse row knows its nearest only; other pairs are asked of the planner, not kept.
    unknown += !sparse.known_lower_bound(a, b).has_value();
  }
  EXPECT_GT(unknown, 2000);
}

/// Small covering instances: n candidates, m POIs with 1 to 3 seers, Euclidean (CEIL) costs.
struct Small {
  std::vector<Vec2d> pos;
  std::vector<std::vector<double>> cost;
  VisibilityMatrix vis;
};

Small small_instance(Rng& rng, int n, int m) {
  Small s;
  for (int i = 0; i <= n; ++i) s.pos.emplace_back(rng.uniform(0, 100), rng.uniform(0, 100));
  const auto N = static_cast<std::size_t>(n) + 1;
  s.cost.assign(N, std::vector<double>(N, 0.0));
  for (std::size_t i = 0; i < N; ++i)
    for (std::size_t j = 0; j < N; ++j)
      if (i != j) s.cost[i][j] = std::ceil((s.pos[i] - s.pos[j]).norm());
  std::vector<std::vector<PoiId>> rows(static_cast<std::size_t>(n));
  for (int q = 0; q < m; ++q) {
    const int seers = 1 + static_cast<int>(rng.below(3));
    for (int t = 0; t < seers; ++t)
      rows[rng.below(static_cast<std::uint64_t>(n))].push_back(PoiId(static_cast<std::size_t>(q)));
  }
  s.vis = VisibilityMatrix(static_cast<std::size_t>(m), std::move(rows));
  return s;
}

TEST(SparseSearch, MatchesTheExactOptimumAndTheDenseModeOnSmallInstances) {
  Rng rng(21);
  int count = 0, optimal = 0, bounded = 0;
  double ratio = 0.0;
  for (int k = 0; k < 120; ++k) {
    const int n = 5 + static_cast<int>(rng.below(12));
    Small in = small_instance(rng, n, 2 + static_cast<int>(rng.below(10)));
    std::vector<Point3> pts;
    for (const Vec2d& p : in.pos) pts.push_back({p.x(), p.y(), 0.0});
    // The same costs twice: a matrix (the exact DP's) and CEIL_2D points (the sparse bound's).
    MatrixOracle matrix(in.cost, in.pos);
    CoordinateOracle points(pts, PointMetric::kCeil2d);
    CoverageProblem pm{in.vis, &matrix};
    CoverageProblem pc{in.vis, &points};
    SCOPED_TRACE("instance " + std::to_string(k));
    const Tour dp = exact_dp(pm);
    ASSERT_EQ(dp.status, TourStatus::kOptimal);
    SearchOptions so;
    so.seed = static_cast<std::uint64_t>(k);
    so.iterations = 300;
    so.cost_table = CostTable::kDense;
    const Tour dense = search(pc, so, StopCondition::never());
    so.cost_table = CostTable::kSparse;
    for (CoverageProblem* p : {&pm, &pc}) {
      ASSERT_TRUE(detail::use_sparse(*p, so));
      const Tour t = search(*p, so, StopCondition::never());
      ASSERT_TRUE(t.feasible()) << t.message;
      EXPECT_TRUE(covers(*p, t.nodes));
      EXPECT_GE(t.cost, dp.cost - 1e-9);
      EXPECT_NEAR(evaluate(*p, t.nodes).cost, t.cost, 1e-9);
      EXPECT_LE(t.bound, dp.cost + 1e-9);
      if (p == &pc) {
        // CEIL_2D bounds chains by the straight line: the separation bound, never above.
        EXPECT_EQ(t.bound_method, "separation");
        bounded += t.bound > 0.0;
        ratio += t.cost / dense.cost;
      } else {
        EXPECT_EQ(t.bound_method, "none");  // a matrix says nothing of straight lines
      }
      optimal += t.cost <= dp.cost + 1e-9;
      ++count;
    }
  }
  std::cout << count << " sparse runs: optimal " << optimal << ", bounded " << bounded
            << ", mean cost / dense mode's " << ratio / (count / 2) << "\n";
  EXPECT_GE(optimal, count * 97 / 100);
  EXPECT_LE(ratio / (count / 2), 1.01);
  EXPECT_GE(bounded, count / 4);
}

TEST(SparseSearch, MatchesTheExhaustiveOptimumOnHeadingDependentArcs) {
  Rng rng(31);
  int count = 0, optimal = 0;
  for (int k = 0; k < 40; ++k) {
    const int n = 3 + static_cast<int>(rng.below(5));
    std::vector<Vec2d> nodes = {Vec2d(0, 0)};
    for (int v = 0; v < n; ++v) nodes.emplace_back(rng.uniform(-15, 15), rng.uniform(-15, 15));
    const int m = 2 + static_cast<int>(rng.below(4));
    std::vector<std::vector<PoiId>> rows(static_cast<std::size_t>(n));
    for (int q = 0; q < m; ++q)
      for (int s = 0; s < 1 + static_cast<int>(rng.below(2)); ++s)
        rows[rng.below(static_cast<std::uint64_t>(n))].push_back(
            PoiId(static_cast<std::size_t>(q)));
    auto cache = std::make_shared<ArcCache>(std::make_shared<motion::CurveArcPlanner>(3.0, true),
                                            nodes, 36, ArcCache::BoundRows::kSparse);
    PlannerOracle oracle(cache, rng.uniform(-3, 3), 1.0);
    CoverageProblem p{VisibilityMatrix(static_cast<std::size_t>(m), rows), &oracle};
    SCOPED_TRACE("instance " + std::to_string(k));
    const Tour ex = exhaustive(p, {}, StopCondition::never());
    ASSERT_EQ(ex.status, TourStatus::kOptimal);
    SearchOptions so;
    so.seed = static_cast<std::uint64_t>(k);
    so.iterations = 100;
    so.cost_table = CostTable::kSparse;
    const Tour t = search(p, so, StopCondition::never());
    ASSERT_TRUE(t.feasible()) << t.message;
    EXPECT_TRUE(covers(p, t.nodes));
    EXPECT_GE(t.cost, ex.cost - 1e-9);
    EXPECT_LE(t.bound, ex.cost + 1e-9);
    EXPECT_EQ(t.bound_method, "separation");
    optimal += t.cost <= ex.cost + 1e-9;
    ++count;
  }
  std::cout << count << " heading-dependent sparse runs: optimal " << optimal << "\n";
  EXPECT_GE(optimal, count * 70 / 100);
}

TEST(SparseSearch, WithinAFewPercentOfTheDenseModeOnACity) {
  // 1,500 viewpoints on streets, 1,200 POIs of 3 seers each: both modes, the same rounds.
  const test::CoveringCity c = test::covering_city(3, 1500, 1200, 3);
  std::vector<Point3> pts;
  for (const Vec2d& p : c.nodes) pts.push_back({p.x(), p.y(), 0.0});
  CoordinateOracle oracle(pts, PointMetric::kCeil2d);
  CoverageProblem p{c.vis, &oracle};
  SearchOptions so;
  so.iterations = 3000;
  so.cost_table = CostTable::kDense;
  const Tour dense = search(p, so, StopCondition::never());
  so.cost_table = CostTable::kSparse;
  const Tour sparse = search(p, so, StopCondition::never());
  ASSERT_TRUE(dense.complete());
  ASSERT_TRUE(sparse.complete());
  std::cout << "dense " << dense.cost << " (bound " << dense.bound << ", " << dense.bound_method
            << "), sparse " << sparse.cost << " (bound " << sparse.bound << ", "
            << sparse.bound_method << ")\n";
  EXPECT_LE(sparse.cost, 1.03 * dense.cost);
  EXPECT_GT(sparse.bound, 0.0);
  EXPECT_LE(sparse.bound, std::min(dense.cost, sparse.cost));  // at most the optimum
}

long peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024;
}

TEST(SparseSearch, TwentyThousandNodesCoverEveryPoiWithoutAnNxNTable) {
  // 2 x 10^4 viewpoints: a dense float table alone would be 1.6 GB. Heading-dependent arcs
  // (straight lines through the arc cache, its rows sparse by itself) in the automatic mode.
  const test::CoveringCity c = test::covering_city(11, 20000, 15000, 3);
  auto cache = std::make_shared<ArcCache>(std::make_shared<EuclideanArcPlanner>(), c.nodes, 36);
  EXPECT_TRUE(cache->sparse_rows());
  PlannerOracle oracle(cache, 0.0, 1.0);
  CoverageProblem p{c.vis, &oracle};
  SearchOptions so;
  ASSERT_TRUE(detail::use_sparse(p, so));
  const double limit = 10.0;
  const Tour t = search(p, so, StopCondition::after_seconds(limit));
  ASSERT_TRUE(t.feasible()) << t.message;
  EXPECT_TRUE(t.unobserved.empty());
  EXPECT_TRUE(covers(p, t.nodes));
  EXPECT_EQ(t.bound_method, "separation");
  EXPECT_GT(t.bound, 0.0);
  EXPECT_LT(t.bound, t.cost);
  EXPECT_LT(t.seconds, limit * 1.1 + 0.5);
  const long rss = peak_rss_mb();
  std::cout << t.nodes.size() << " stops, cost " << t.cost << ", bound " << t.bound << ", "
            << t.seconds << " s, " << t.iterations << " rounds, peak RSS " << rss << " MB\n";
  EXPECT_LT(rss, 800);
}

}  // namespace
}  // namespace scantour::tour
