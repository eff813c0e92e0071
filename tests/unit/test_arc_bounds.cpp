// The arc lower bounds (HybridAStar::lower_bound, the 16-connected grid geodesic shrunk by its
// worst excess, docs/algorithms.md) against every arc a plan drives: on the bundled scenes and a
// district, no planned hybrid-A* arc is shorter, let alone cheaper, than its bound.

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <string>

#include "scantour/core/random.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/motion/hybrid_astar.hpp"
#include "scantour/planner/planner.hpp"
#include "scantour/planner/stages.hpp"
#include "scantour/synthetic/district.hpp"

namespace scantour::planner {
namespace {

/// Every arc the plan's table holds (from a node or from the start pose): its bound, from the
/// planner and, between nodes, from the row the tour search reads, is at most its length and
/// its cost. Returns the arcs checked.
std::size_t check_arcs(const Planner& planner, const std::string& what) {
  const ArcTable* table = planner.arc_table();
  EXPECT_NE(table, nullptr) << what;
  if (!table) return 0;
  const tour::ArcCache& cache = table->cache();
  const motion::HybridAStar& hybrid = table->planner();
  const auto& nodes = cache.nodes();
  std::size_t checked = 0;
  double worst = 0.0, sum = 0.0;
  for (const auto& [key, arc] : cache.planned_arcs()) {
    if (!arc->found() || arc->path.empty()) continue;
    int from = 0, bin = 0, to = 0;
    tour::ArcCache::key_parts(key, from, bin, to);
    const Vec2d a(arc->path.front().x, arc->path.front().y);
    const Vec2d b = nodes[static_cast<std::size_t>(to)];
    const double lb = hybrid.lower_bound(a, b);
    const double tol = 1e-9 * std::max(1.0, arc->length);
    EXPECT_LE(lb, arc->length + tol) << what << ": arc to node " << to << " of length "
                                     << arc->length << " (cost " << arc->cost << ")";
    EXPECT_LE(lb, arc->cost + tol) << what << ": arc to node " << to;
    if (!(key >> 63)) {
      const double row = cache.lower_bound(NodeIndex(from), NodeIndex(to));
      EXPECT_LE(row, arc->cost + tol) << what << ": arc " << from << " -> " << to;
    }
    worst = std::max(worst, lb / arc->length);
    sum += lb / arc->length;
    ++checked;
  }
  // Arcs the plan did not ask for: between nodes some way apart, in seeded start headings.
  Rng rng(11);
  std::size_t extra = 0;
  for (int k = 0; k < 400 && extra < 40; ++k) {
    const auto n = static_cast<std::uint64_t>(nodes.size());
    const Vec2d a = nodes[rng.below(n)], b = nodes[rng.below(n)];
    if ((b - a).norm() < 3.0) continue;
    const ArcResult arc = hybrid.plan({Pose2{a.x(), a.y(), rng.uniform(-3.14, 3.14)}, b, {}},
                                      StopCondition::never().with_iterations(200000));
    if (!arc.found()) continue;
    ++extra;
    const double lb = hybrid.lower_bound(a, b);
    EXPECT_LE(lb, arc.length * (1 + 1e-9)) << what << ": an arc of length " << arc.length;
    worst = std::max(worst, lb / arc.length);
    sum += lb / arc.length;
    ++checked;
  }
  std::cout << what << ": " << checked << " arcs, bound / length mean "
            << sum / static_cast<double>(std::max<std::size_t>(1, checked)) << ", at most " << worst
            << "\n";
  return checked;
}

TEST(ArcBounds, NoArcOfTheBundledScenesIsShorterThanItsBound) {
  for (const std::string scene : {"cross-room", "nine-rooms"}) {
    const std::string base = std::string(SCANTOUR_SOURCE_DIR) + "/datasets/" + scene;
    auto sc = io::read_scenario(base + ".scenario.yaml");
    ASSERT_TRUE(sc.ok()) << sc.status().message();
    Planner planner(*sc, PlannerOptions{});
    auto plan = planner.plan(base + ".ply");
    ASSERT_TRUE(plan.ok()) << plan.status().message();
    EXPECT_GT(check_arcs(planner, scene), 40u);
  }
}

TEST(ArcBounds, NoArcOfADistrictIsShorterThanItsBound) {
  synthetic::DistrictParams dp;
  dp.blocks = 2;
  dp.pois = 30;
  auto d = synthetic::make_district(dp);
  ASSERT_TRUE(d.ok()) << d.status().message();
  cloud::PointCloud cloud;
  cloud.source = "district 2 x 2";
  cloud.points = synthetic::sample_district(*d);
  for (const Vec3f& p : cloud.points) cloud.bounds.extend(p.cast<double>());
  Planner planner(d->scenario, PlannerOptions{});
  auto plan = planner.plan(cloud);
  ASSERT_TRUE(plan.ok()) << plan.status().message();
  EXPECT_GT(check_arcs(planner, "district"), 50u);
}

}  // namespace
}  // namespace scantour::planner
