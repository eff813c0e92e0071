// The covering tour's LP bound (src/tour/lp_bound.hpp) against the exact optimum of the dynamic
// programme on random covering instances: never above it, also with pricing cut short, and how
// often it beats the older bound (bound.hpp's 1-tree and assignment bounds).

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>

#include "../../src/tour/bound.hpp"
#include "../../src/tour/lp_bound.hpp"
#include "scantour/core/random.hpp"
#include "scantour/tour/solvers.hpp"

namespace scantour::tour {
namespace {

struct Instance {
  std::vector<Vec2d> pos;
  std::vector<std::vector<double>> cost;
  VisibilityMatrix vis;
};

/// n candidates in a 100 x 100 square, m POIs each seen by 1 to `max_seers` random candidates;
/// Euclidean costs, or asymmetric ones with a climbing penalty.
Instance random_instance(Rng& rng, int n, int m, bool asymmetric, int max_seers) {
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
  for (int q = 0; q < m; ++q) {
    const int seers = 1 + static_cast<int>(rng.below(static_cast<std::uint64_t>(max_seers)));
    for (int s = 0; s < seers; ++s)
      rows[rng.below(static_cast<std::uint64_t>(n))].push_back(PoiId(q));
  }
  in.vis = VisibilityMatrix(static_cast<std::size_t>(m), std::move(rows));
  return in;
}

struct Bounds {
  double lp = 0.0, old = 0.0, optimum = 0.0;
};

/// The LP bound (with `o`), the older bound and the DP's optimum of one instance.
Bounds bounds_of(const Instance& in, const detail::LpBoundOptions& o) {
  MatrixOracle oracle(in.cost, in.pos);
  CoverageProblem p{in.vis, &oracle};
  const Tour dp = exact_dp(p);
  EXPECT_EQ(dp.status, TourStatus::kOptimal);
  const std::size_t n = oracle.size();
  std::vector<char> eligible(n, 0), need(in.vis.num_pois(), 0);
  for (std::size_t v = 1; v < n; ++v) eligible[v] = !in.vis.row(ViewpointId(v - 1)).empty();
  for (std::size_t q = 0; q < need.size(); ++q) need[q] = !in.vis.column(PoiId(q)).empty();
  auto w = [&](int a, int b) { return oracle.lower_bound(a, b); };
  const StopCondition never = StopCondition::never();
  const LowerBound lp = detail::lp_bound(in.vis, eligible, need, {}, n, w, kNoArc, never, o);
  EXPECT_EQ(lp.method, "LP") << lp.note;
  const LowerBound old = detail::covering_bound(in.vis, eligible, need, {}, n, w, kNoArc, never);
  if (o.pricing_rounds >= 0) return {lp.value, old.value, dp.cost};
  // The search's bound is the better of the two, named after it.
  const LowerBound best = detail::strongest_bound(in.vis, eligible, need, {}, n, w, kNoArc, never);
  EXPECT_NEAR(best.value, std::max(lp.value, old.value), 1e-9 * std::max(1.0, dp.cost));
  EXPECT_EQ(best.method.rfind(lp.value > old.value ? "LP" : old.method, 0), 0u) << best.method;
  return {lp.value, old.value, dp.cost};
}

TEST(LpBound, NeverAboveTheExactOptimumOnRandomCoveringInstances) {
  Rng rng(2026);
  int count = 0, beats = 0, tight = 0;
  double lp_ratio = 0.0, old_ratio = 0.0;
  for (int k = 0; k < 240; ++k) {
    const int n = 3 + static_cast<int>(rng.below(12));  // 3..14 candidates
    const int m = 1 + static_cast<int>(rng.below(12));
    const Instance in = random_instance(rng, n, m, k % 2 == 1, 1 + k % 5);
    SCOPED_TRACE("instance " + std::to_string(k) + " n=" + std::to_string(n));
    const Bounds b = bounds_of(in, {});
    const double tol = 1e-9 * std::max(1.0, b.optimum);
    EXPECT_LE(b.lp, b.optimum + tol);
    EXPECT_GE(b.lp, 0.0);
    beats += b.lp > b.old + tol;
    tight += b.lp > b.optimum - 1e-6 * std::max(1.0, b.optimum);
    lp_ratio += b.lp / b.optimum;
    old_ratio += b.old / b.optimum;
    ++count;
  }
  std::cout << count << " instances: the LP bound beats the older one on " << beats
            << ", meets the optimum on " << tight << "; mean bound / optimum: LP "
            << lp_ratio / count << ", older " << old_ratio / count << "\n";
  // A relaxation this close to the problem is stronger on average than the 1-tree over POIs.
  EXPECT_GT(lp_ratio, old_ratio);
}

TEST(LpBound, HoldsWithPricingCutShort) {
  // One edge a node and no pricing: the support misses most edges, and only the reduced costs
  // of those left out (summed over every edge) keep the value a bound.
  Rng rng(99);
  detail::LpBoundOptions o;
  o.neighbours = 1;
  o.pricing_rounds = 0;
  int count = 0, below_full = 0;
  for (int k = 0; k < 60; ++k) {
    const int n = 5 + static_cast<int>(rng.below(10));
    const Instance in =
        random_instance(rng, n, 2 + static_cast<int>(rng.below(8)), k % 2 == 0, 1 + k % 3);
    SCOPED_TRACE("instance " + std::to_string(k));
    const Bounds cut = bounds_of(in, o);
    const Bounds full = bounds_of(in, {});
    EXPECT_LE(cut.lp, cut.optimum + 1e-9 * std::max(1.0, cut.optimum));
    EXPECT_LE(cut.lp, full.lp + 1e-6 * std::max(1.0, full.lp));
    below_full += cut.lp < full.lp - 1e-6 * std::max(1.0, full.lp);
    ++count;
  }
  std::cout << count << " instances: the cut-short bound is below the full LP's on " << below_full
            << "\n";
}

TEST(LpBound, ATourOfOneNodeIsBoundedExactly) {
  // One node sees every POI: the tour 0 -> v -> 0 uses its edge twice (upper bound 2 on depot
  // edges); others see some of them, farther away.
  Rng rng(5);
  for (int k = 0; k < 20; ++k) {
    Instance in = random_instance(rng, 6, 4, false, 2);
    std::vector<std::vector<PoiId>> rows(6);
    for (int q = 0; q < 4; ++q) rows[0].push_back(PoiId(q));
    for (std::size_t v = 1; v < 6; ++v) {
      const auto r = in.vis.row(ViewpointId(v));
      rows[v].assign(r.begin(), r.end());
    }
    in.vis = VisibilityMatrix(4, std::move(rows));
    const Bounds b = bounds_of(in, {});
    EXPECT_LE(b.lp, b.optimum + 1e-9 * b.optimum);
    EXPECT_NEAR(b.lp, b.optimum, 1e-6 * b.optimum) << "instance " << k;
  }
}

TEST(LpBound, NothingToObserveAndTooManyNodes) {
  Rng rng(3);
  const Instance in = random_instance(rng, 8, 3, false, 2);
  MatrixOracle oracle(in.cost, in.pos);
  const std::size_t n = oracle.size();
  auto w = [&](int a, int b) { return oracle.lower_bound(a, b); };
  const std::vector<char> eligible(n, 1), none(3, 0), all(3, 1);
  const StopCondition never = StopCondition::never();
  const LowerBound zero = detail::lp_bound(in.vis, eligible, none, {}, n, w, kNoArc, never);
  EXPECT_EQ(zero.method, "LP");
  EXPECT_EQ(zero.value, 0.0);
  detail::LpBoundOptions small;
  small.max_nodes = 1;
  const LowerBound big = detail::lp_bound(in.vis, eligible, all, {}, n, w, kNoArc, never, small);
  EXPECT_EQ(big.method, "none");
  EXPECT_NE(big.note.find("above its limit"), std::string::npos) << big.note;
}

}  // namespace
}  // namespace scantour::tour
