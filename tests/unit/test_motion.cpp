// Hybrid A*, curves and the arc cache on small built maps and on the synthetic scenes.

#include <gtest/gtest.h>

#include <atomic>
#include <iostream>
#include <numbers>
#include <numeric>
#include <queue>
#include <thread>

#include "scantour/core/random.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/motion/curves.hpp"
#include "scantour/motion/hybrid_astar.hpp"
#include "scantour/motion/smoother.hpp"
#include "scantour/planner/map_job.hpp"
#include "scantour/tour/arc_cache.hpp"

namespace scantour {
namespace {

using motion::HybridAStar;

/// A floor with walls around it, as a point cloud: floor [x0,x1] x [y0,y1], walls 2 m high.
std::vector<Vec3f> box_room(double x0, double y0, double x1, double y1,
                            const std::vector<Box3d>& inner = {}) {
  std::vector<Vec3f> pts;
  const double s = 0.05;
  auto in_inner = [&](double x, double y) {
    for (const auto& b : inner)
      if (x >= b.min.x() && x <= b.max.x() && y >= b.min.y() && y <= b.max.y()) return true;
    return false;
  };
  for (double y = y0 + s / 2; y < y1; y += s)
    for (double x = x0 + s / 2; x < x1; x += s)
      if (!in_inner(x, y)) pts.emplace_back(static_cast<float>(x), static_cast<float>(y), 0.0f);
  auto wall = [&](double ax, double ay, double bx, double by) {
    const double len = std::hypot(bx - ax, by - ay);
    for (double t = 0; t <= len; t += s)
      for (double z = 0; z <= 2.0; z += s)
        pts.emplace_back(static_cast<float>(ax + (bx - ax) * t / len),
                         static_cast<float>(ay + (by - ay) * t / len), static_cast<float>(z));
  };
  wall(x0 - 0.05, y0 - 0.05, x1 + 0.05, y0 - 0.05);
  wall(x0 - 0.05, y1 + 0.05, x1 + 0.05, y1 + 0.05);
  wall(x0 - 0.05, y0 - 0.05, x0 - 0.05, y1 + 0.05);
  wall(x1 + 0.05, y0 - 0.05, x1 + 0.05, y1 + 0.05);
  for (const auto& b : inner) {
    wall(b.min.x(), b.min.y(), b.max.x(), b.min.y());
    wall(b.min.x(), b.max.y(), b.max.x(), b.max.y());
    wall(b.min.x(), b.min.y(), b.min.x(), b.max.y());
    wall(b.max.x(), b.min.y(), b.max.x(), b.max.y());
  }
  return pts;
}

struct World {
  std::optional<density::OccupancyMap> map;
  std::optional<density::NavigabilityGrid> grid;
};

World make_world(const std::vector<Vec3f>& pts, const VehicleParams& v) {
  World w;
  auto m = density::OccupancyMap::from_points(pts, 0.1);
  EXPECT_TRUE(m.ok()) << m.status().message();
  w.map.emplace(std::move(m).value());
  Scenario sc;
  sc.vehicle = v;
  auto g = density::NavigabilityGrid::build(
      *w.map, pts, density::NavigabilityOptions::from_scenario(sc, Vec3d::Zero()));
  EXPECT_TRUE(g.ok()) << g.status().message();
  w.grid.emplace(std::move(g).value());
  return w;
}

/// Independent check: every cell under the footprint (sampled densely) is free.
bool footprint_on_free_cells(const density::NavigabilityGrid& g, const VehicleParams& v,
                             const PathPose& p) {
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  for (double a = -v.length / 2; a <= v.length / 2 + 1e-9; a += 0.025)
    for (double b = -v.width / 2; b <= v.width / 2 + 1e-9; b += 0.025) {
      const auto cell = g.geometry().cell_of(p.x + a * c - b * s, p.y + a * s + b * c);
      if (!cell || g.state(cell->first, cell->second) != density::Traversability::kFree)
        return false;
    }
  return true;
}

void expect_path_on_free_ground(const density::NavigabilityGrid& g, const VehicleParams& v,
                                const ArcResult& r) {
  for (std::size_t i = 0; i < r.path.size(); ++i) {
    ASSERT_TRUE(footprint_on_free_cells(g, v, r.path[i]))
        << "pose " << i << " at " << r.path[i].x << ", " << r.path[i].y;
    if (i > 0) {
      // Poses at most a cell apart (the planner's collision-check spacing).
      ASSERT_LT(std::hypot(r.path[i].x - r.path[i - 1].x, r.path[i].y - r.path[i - 1].y),
                1.1 * g.geometry().resolution);
    }
  }
}

/// The reference: the full Dijkstra over passable cells (8-connected, float sums) from a cell,
/// written as the hybrid A* computed its heuristic before fields were grown lazily.
std::vector<float> full_dijkstra(const density::NavigabilityGrid& grid, int gi, int gj) {
  const GridGeometry& g = grid.geometry();
  std::vector<float> dist(g.size(), INFINITY);
  using Item = std::pair<float, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> pq;
  dist[g.index(gi, gj)] = 0.0f;
  pq.emplace(0.0f, static_cast<std::uint32_t>(g.index(gi, gj)));
  const float r = static_cast<float>(g.resolution);
  const float diag = r * std::sqrt(2.0f);
  while (!pq.empty()) {
    auto [d, k] = pq.top();
    pq.pop();
    if (d > dist[k]) continue;
    const int i = static_cast<int>(k % static_cast<std::uint32_t>(g.width)),
              j = static_cast<int>(k / static_cast<std::uint32_t>(g.width));
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        if (!di && !dj) continue;
        const int ni = i + di, nj = j + dj;
        if (!g.contains(ni, nj) || !grid.passable(ni, nj)) continue;
        const float nd = d + ((di && dj) ? diag : r);
        const std::size_t nk = g.index(ni, nj);
        if (nd < dist[nk]) {
          dist[nk] = nd;
          pq.emplace(nd, static_cast<std::uint32_t>(nk));
        }
      }
  }
  return dist;
}

/// A random cell's centre where the vehicle stands in any heading (the queries below start
/// there at random headings; standable() alone asks for some heading).
Vec2d random_standable(const density::NavigabilityGrid& g, Rng& rng) {
  while (true) {
    const int i = static_cast<int>(rng.below(static_cast<std::uint64_t>(g.geometry().width)));
    const int j = static_cast<int>(rng.below(static_cast<std::uint64_t>(g.geometry().height)));
    if (g.standable(i, j) && g.clearance(i, j) >= g.options().stand_radius)
      return g.geometry().center(i, j);
  }
}

/// Everything plan() returns but the time it took.
void expect_same_arc(const ArcResult& a, const ArcResult& b, const std::string& what) {
  EXPECT_EQ(a.status, b.status) << what;
  EXPECT_EQ(a.cost, b.cost) << what;
  EXPECT_EQ(a.length, b.length) << what;
  EXPECT_EQ(a.expansions, b.expansions) << what;
  EXPECT_EQ(a.gear_changes, b.gear_changes) << what;
  ASSERT_EQ(a.path.size(), b.path.size()) << what;
  for (std::size_t k = 0; k < a.path.size(); ++k) {
    EXPECT_EQ(a.path[k].x, b.path[k].x) << what << " pose " << k;
    EXPECT_EQ(a.path[k].y, b.path[k].y) << what << " pose " << k;
    EXPECT_EQ(a.path[k].yaw, b.path[k].yaw) << what << " pose " << k;
    EXPECT_EQ(a.path[k].reverse, b.path[k].reverse) << what << " pose " << k;
  }
}

TEST(Curves, StraightAndQuarterTurnHaveClosedFormLengths) {
  const auto straight = motion::shortest_curve({1, 2, 0}, {6, 2, 0}, 1.5, true);
  EXPECT_NEAR(straight.total, 5.0, 1e-9);
  const auto quarter =
      motion::shortest_curve({0, 0, 0}, {1.5, 1.5, std::numbers::pi / 2}, 1.5, true);
  EXPECT_NEAR(quarter.total, 1.5 * std::numbers::pi / 2, 1e-9);
  const auto back = motion::shortest_curve({0, 0, 0}, {-3, 0, 0}, 1.5, true);
  EXPECT_NEAR(back.total, 3.0, 1e-9);  // straight back in reverse
  const auto dubins_back = motion::shortest_curve({0, 0, 0}, {-3, 0, 0}, 1.5, false);
  EXPECT_GT(dubins_back.total, 3.0 + 1.5 * std::numbers::pi);  // must turn round forwards
  // Sampled curves end where they should.
  std::vector<PathPose> pts;
  motion::sample_curve({0, 0, 0}, quarter, 1.5, 0.05, pts);
  EXPECT_NEAR(pts.back().x, 1.5, 1e-9);
  EXPECT_NEAR(pts.back().y, 1.5, 1e-9);
}

TEST(HybridAStar, StraightLineAndSingleTurnInTheOpen) {
  VehicleParams v;
  World w = make_world(box_room(0, 0, 20, 20), v);
  HybridAStar planner(*w.grid, v);
  auto r = planner.plan({{3, 10, 0}, {13, 10}, 0.0}, StopCondition::after_seconds(5));
  ASSERT_TRUE(r.found()) << r.message;
  EXPECT_NEAR(r.length, 10.0, 0.02);
  EXPECT_NEAR(r.cost, 10.0, 0.02);
  EXPECT_EQ(r.gear_changes, 0);
  expect_path_on_free_ground(*w.grid, v, r);
  auto t = planner.plan(
      {{5, 5, 0}, {5 + v.min_turning_radius, 5 + v.min_turning_radius}, std::numbers::pi / 2},
      StopCondition::after_seconds(5));
  ASSERT_TRUE(t.found()) << t.message;
  EXPECT_NEAR(t.length, v.min_turning_radius * std::numbers::pi / 2, 0.02);
  EXPECT_NEAR(t.arrival.yaw, std::numbers::pi / 2, 1e-6);
}

TEST(HybridAStar, UTurnInANarrowCorridorNeedsReversing) {
  // A closed corridor 2.4 m wide: narrower than the turning circle (3 m).
  VehicleParams v;
  const auto pts = box_room(0, 0, 14, 2.4);
  World w = make_world(pts, v);
  HybridAStar planner(*w.grid, v);
  auto r =
      planner.plan({{4, 1.2, 0}, {6, 1.2}, std::numbers::pi}, StopCondition::after_seconds(10));
  ASSERT_TRUE(r.found()) << r.message;
  EXPECT_GE(r.gear_changes, 1);
  EXPECT_NEAR(std::abs(wrap_angle(r.arrival.yaw - std::numbers::pi)), 0.0, 1e-6);
  expect_path_on_free_ground(*w.grid, v, r);
  bool reversed = false;
  for (const auto& p : r.path) reversed = reversed || p.reverse;
  EXPECT_TRUE(reversed);

  // A budget that cannot suffice says so, and is not mistaken for "no path".
  auto budget =
      planner.plan({{4, 1.2, 0}, {6, 1.2}, std::numbers::pi}, StopCondition::after_iterations(3));
  EXPECT_EQ(budget.status, ArcStatus::kBudgetSpent);
  EXPECT_LE(budget.expansions, 3u);

  VehicleParams forward_only = v;
  forward_only.can_reverse = false;
  HybridAStar fwd(*w.grid, forward_only);
  auto n = fwd.plan({{4, 1.2, 0}, {6, 1.2}, std::numbers::pi}, StopCondition::after_seconds(30));
  EXPECT_EQ(n.status, ArcStatus::kExhausted) << to_string(n.status) << " " << n.message;
  EXPECT_LT(n.seconds, 10.0);
}

TEST(HybridAStar, StatusesForImpossibleQueries) {
  VehicleParams v;
  // Two rooms with no door between them.
  auto pts = box_room(0, 0, 10, 10);
  auto other = box_room(12, 0, 22, 10);
  pts.insert(pts.end(), other.begin(), other.end());
  World w = make_world(pts, v);
  HybridAStar planner(*w.grid, v);
  auto far = planner.plan({{5, 5, 0}, {17, 5}, std::nullopt}, StopCondition::after_seconds(10));
  EXPECT_EQ(far.status, ArcStatus::kExhausted) << far.message;
  EXPECT_LT(far.seconds, 1.0);  // known at once from the 2-D distances
  // ... from the grid's components: the goal's field was not grown at all (its root only).
  EXPECT_EQ(far.expansions, 0u);
  EXPECT_EQ(planner.heuristic_cache_stats().fields, 1u);
  EXPECT_EQ(planner.heuristic_cache_stats().settled_cells, 1u);
  EXPECT_EQ(planner.lower_bound({5, 5}, {17, 5}), INFINITY);
  EXPECT_EQ(planner.lower_bound({17, 5}, {5, 5}), INFINITY);
  EXPECT_EQ(planner.grid_distance({17, 5}, {5, 5}), INFINITY);
  // Three fields, none grown past its root: the search's 8-connected one of the goal and the
  // bounds' 16-connected ones of both ends.
  EXPECT_EQ(planner.heuristic_cache_stats().fields, 3u);
  EXPECT_EQ(planner.heuristic_cache_stats().settled_cells, 3u);
  auto wall_goal =
      planner.plan({{5, 5, 0}, {10.0, 5}, std::nullopt}, StopCondition::after_seconds(10));
  EXPECT_EQ(wall_goal.status, ArcStatus::kGoalInCollision) << wall_goal.message;
  auto wall_start =
      planner.plan({{0.1, 5, 0}, {5, 5}, std::nullopt}, StopCondition::after_seconds(10));
  EXPECT_EQ(wall_start.status, ArcStatus::kStartInCollision);
  auto nan = planner.plan({{NAN, 5, 0}, {5, 5}, std::nullopt}, StopCondition::after_seconds(10));
  EXPECT_NE(nan.status, ArcStatus::kFound);
}

/// Every stretch a path drives in reverse (m): summed chords between consecutive poses marked
/// reverse (a pose's mark is the gear of the step ending at it). Written here, apart from
/// motion::longest_reverse, as the check.
std::vector<double> reverse_stretches(const std::vector<PathPose>& path) {
  std::vector<double> out;
  for (std::size_t i = 1; i < path.size(); ++i) {
    if (!path[i].reverse) continue;
    if (!path[i - 1].reverse || i == 1) out.push_back(0.0);
    out.back() += std::hypot(path[i].x - path[i - 1].x, path[i].y - path[i - 1].y);
  }
  return out;
}

double longest(const std::vector<double>& v) {
  return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
}

double total(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0);
}

/// A hall in the west, one in the east, joined by two corridors 1.4 m wide (too narrow to turn
/// in): the car stands 2 m into the southern corridor facing east, the goal lies in the west
/// hall. The short way backs 5 m out of the corridor into the hall; the way forward goes round
/// through the east hall and back up the northern corridor (about 40 m).
struct ReverseOrRound {
  VehicleParams v;
  World w;
  ArcQuery q{{8.0, 5.3, 0.0}, {3.0, 5.3}, std::nullopt};
  ReverseOrRound()
      : w(make_world(
            box_room(0, 0, 24, 12,
                     {Box3d{{6, 0, -1}, {18, 4.6, 3}}, Box3d{{6, 6.0, -1}, {18, 10.6, 3}}}),
            v)) {}
  ArcResult plan(const VehicleParams& vehicle) const {
    HybridAStar planner(*w.grid, vehicle);
    return planner.plan(q, StopCondition::after_seconds(60));
  }
};

TEST(HybridAStar, MaxReverseBoundsEveryStretchWhereTheShortWayBacksOutFar) {
  const ReverseOrRound m;
  const ArcResult free = m.plan(m.v);
  ASSERT_TRUE(free.found()) << free.message;
  expect_path_on_free_ground(*m.w.grid, m.v, free);
  const double free_longest = longest(reverse_stretches(free.path));
  EXPECT_GT(free_longest, 4.0) << "the unlimited search should back out of the corridor";
  EXPECT_NEAR(motion::longest_reverse(free.path), free_longest, 1e-9);

  for (double limit : {3.0, 1.0}) {
    VehicleParams v = m.v;
    v.max_reverse = limit;
    const ArcResult r = m.plan(v);
    ASSERT_TRUE(r.found()) << "max_reverse " << limit << ": " << r.message;
    expect_path_on_free_ground(*m.w.grid, v, r);
    const auto stretches = reverse_stretches(r.path);
    for (std::size_t k = 0; k < stretches.size(); ++k)
      EXPECT_LE(stretches[k], limit + 1e-6) << "max_reverse " << limit << ", stretch " << k;
    EXPECT_GE(r.cost, free.cost - 1e-9) << "a limit can only make the drive dearer";
    EXPECT_NEAR(r.arrival.x, m.q.to.x(), 1e-6);
    EXPECT_NEAR(r.arrival.y, m.q.to.y(), 1e-6);
  }

  // A limit below one search step still lets analytic curves reverse within it, never more.
  VehicleParams tiny = m.v;
  tiny.max_reverse = 0.05;
  const ArcResult t = m.plan(tiny);
  if (t.found()) {
    EXPECT_LE(longest(reverse_stretches(t.path)), 0.05 + 1e-6);
  }

  // The cost of reversing: dearer reversing drives fewer metres in reverse; free reversing
  // costs a reversed metre what a forward one does.
  VehicleParams dear = m.v;
  dear.reverse_cost = 20.0;
  const ArcResult d = m.plan(dear);
  ASSERT_TRUE(d.found()) << d.message;
  EXPECT_LT(total(reverse_stretches(d.path)), total(reverse_stretches(free.path)));
  VehicleParams cheap = m.v;
  cheap.reverse_cost = 0.0;
  const ArcResult c = m.plan(cheap);
  ASSERT_TRUE(c.found()) << c.message;
  EXPECT_LT(c.cost, free.cost);
}

TEST(HybridAStar, UnsetReverseLimitsPlanAsBefore) {
  // The defaults (no max_reverse, reverse_cost 1) are the search without the limit: the same
  // arcs as a vehicle whose limit is longer than any drive on the map (the limit changes only
  // the pruning buckets, which then never split a state).
  const ReverseOrRound m;
  VehicleParams v = m.v;
  const ArcResult a = m.plan(v);
  v.reverse_cost = 1.0;
  const ArcResult b = m.plan(v);
  expect_same_arc(a, b, "reverse_cost 1 given");
  ASSERT_TRUE(a.found());
  // f_d = 1 + reverse_cost: reverse_cost 1 is the search's former factor 2, so a straight
  // reversal of 3 m costs 6 m-equivalent on full utility.
  World open = make_world(box_room(0, 0, 20, 20), m.v);
  HybridAStar planner(*open.grid, m.v);
  const ArcResult back = planner.plan({{10, 10, 0}, {7, 10}, 0.0}, StopCondition::after_seconds(5));
  ASSERT_TRUE(back.found()) << back.message;
  EXPECT_NEAR(back.length, 3.0, 0.02);
  EXPECT_NEAR(back.cost, 6.0, 0.04);
}

TEST(Curves, LongestReverseJoinsConsecutiveReverseSegmentsAndTheLead) {
  motion::Curve c;
  c.segments = 4;
  c.type = {'L', 'S', 'R', 'S', 0};
  c.length = {-1.0, -2.0, 0.5, -0.75, 0.0};
  EXPECT_DOUBLE_EQ(motion::longest_reverse(c), 3.0);
  EXPECT_DOUBLE_EQ(motion::longest_reverse(c, 4.0), 7.0);  // begins in reverse: joins the lead
  c.length = {1.0, -2.0, -0.5, 0.0, 0.0};
  EXPECT_DOUBLE_EQ(motion::longest_reverse(c, 4.0), 2.5);  // begins forward: the lead ends
  c.length = {1.0, 2.0, 0.5, 1.0, 0.0};
  EXPECT_DOUBLE_EQ(motion::longest_reverse(c, 4.0), 0.0);
  const auto back = motion::shortest_curve({0, 0, 0}, {-3, 0, 0}, 1.5, true);
  EXPECT_NEAR(motion::longest_reverse(back), 3.0, 1e-9);
  std::vector<PathPose> path = {
      {0, 0, 0, false}, {-1, 0, 0, true}, {-2, 0, 0, true}, {-1, 0, 0, false}, {-1.5, 0, 0, true}};
  EXPECT_DOUBLE_EQ(motion::longest_reverse(path), 2.0);
}

class HybridAStarScene : public ::testing::TestWithParam<std::string> {};

TEST_P(HybridAStarScene, LowerBoundsHoldOnRandomQueries) {
  const std::string scene = std::string(SCANTOUR_SOURCE_DIR) + "/datasets/" + GetParam();
  auto sc = io::read_scenario(scene + ".scenario.yaml");
  ASSERT_TRUE(sc.ok());
  auto job = planner::run_map_job(scene + ".ply", *sc, {});
  ASSERT_TRUE(job.ok());
  const auto& g = *job->grid;
  HybridAStar hybrid(g, sc->vehicle);
  // The same bound truncated at a short radius: weaker, still valid.
  motion::HybridAStarOptions short_radius;
  short_radius.lower_bound_radius = 4.0;
  HybridAStar truncated(g, sc->vehicle, short_radius);
  motion::CurveArcPlanner rs(sc->vehicle.min_turning_radius, true);
  EuclideanArcPlanner euclid;
  Rng rng(17);
  int found = 0, beyond_line = 0, cut = 0, tighter = 0, looser = 0;
  double asymmetry = 0.0, sum_new = 0.0, sum_old = 0.0;
  for (int k = 0; k < 40; ++k) {
    auto pick = [&]() {
      while (true) {
        const int i = static_cast<int>(rng.below(static_cast<std::uint64_t>(g.geometry().width)));
        const int j = static_cast<int>(rng.below(static_cast<std::uint64_t>(g.geometry().height)));
        if (g.standable(i, j) && g.clearance(i, j) >= g.options().stand_radius)
          return g.geometry().center(i, j);
      }
    };
    const Vec2d a = pick(), b = pick();
    const ArcQuery q{{a.x(), a.y(), rng.uniform(-3.14, 3.14)}, b, std::nullopt};
    const auto h = hybrid.plan(q, StopCondition::after_seconds(5));
    if (!h.found()) continue;
    ++found;
    const auto r = rs.plan(q, StopCondition::after_seconds(1));
    const auto e = euclid.plan(q, StopCondition::after_seconds(1));
    EXPECT_LE(e.cost, r.cost + 1e-9);
    EXPECT_LE(r.cost, h.length + 1e-6) << "query " << k;
    EXPECT_LE(h.length, h.cost + 1e-9);
    // The grid bound the tour layer prunes with: above the line, below every arc found.
    const double lb = hybrid.lower_bound(a, b);
    EXPECT_GE(lb, e.cost - 1e-9);
    EXPECT_LE(lb, h.length + 1e-6) << "query " << k;
    beyond_line += lb > e.cost + 1.0;
    // Against the 8-connected bound it replaces ((d8 - 2 sqrt 2 r) / 1.0824 on the search's
    // field, at least the line): tighter where walls make it count.
    const double d8 = hybrid.grid_distance(a, b);
    const double old = std::max(
        e.cost, (d8 - 2.0 * std::sqrt(2.0) * g.geometry().resolution) / 1.0823922002923938);
    sum_new += lb;
    sum_old += old;
    tighter += lb > old + 1e-6;
    looser += lb < old - 1e-6;
    // From the other end's field (the grid distance is symmetric up to float rounding): valid.
    const double back = hybrid.lower_bound(b, a);
    EXPECT_GE(back, e.cost - 1e-9);
    EXPECT_LE(back, h.length + 1e-6) << "query " << k;
    asymmetry = std::max(asymmetry, std::abs(back - lb));
    const double lt = truncated.lower_bound(a, b);
    EXPECT_GE(lt, e.cost - 1e-9);
    EXPECT_LE(lt, lb + 1e-12) << "query " << k;
    cut += lt < lb - 1e-9;
    EXPECT_NEAR(h.arrival.x, b.x(), 1e-6);
    EXPECT_NEAR(h.arrival.y, b.y(), 1e-6);
    expect_path_on_free_ground(g, sc->vehicle, h);
  }
  EXPECT_GE(found, 30);
  EXPECT_GE(beyond_line, 3) << "walls should make the grid bound stronger than the line";
  std::cout << GetParam() << ": the 16-connected bound above the 8-connected one on " << tighter
            << " queries, below on " << looser << "; sums " << sum_new << " against " << sum_old
            << "\n";
  EXPECT_GT(tighter, 2 * looser);
  EXPECT_GT(sum_new, sum_old);
  EXPECT_GE(cut, 3) << "a 4 m radius should cut some bounds";
  EXPECT_LT(asymmetry, 1e-3);
}

TEST_P(HybridAStarScene, BatchedLowerBoundsEqualSingleOnesAndTheCacheRows) {
  const std::string scene = std::string(SCANTOUR_SOURCE_DIR) + "/datasets/" + GetParam();
  auto sc = io::read_scenario(scene + ".scenario.yaml");
  ASSERT_TRUE(sc.ok());
  auto job = planner::run_map_job(scene + ".ply", *sc, {});
  ASSERT_TRUE(job.ok());
  const auto& g = *job->grid;
  Rng rng(5);
  std::vector<Vec2d> pts;
  for (int k = 0; k < 60; ++k) pts.push_back(random_standable(g, rng));
  // Off passable ground and off the grid too.
  pts.push_back(g.geometry().center(0, 0));
  pts.push_back(Vec2d(g.geometry().x0 - 5.0, g.geometry().y0 - 5.0));
  for (double radius : {static_cast<double>(INFINITY), 6.0}) {
    motion::HybridAStarOptions o;
    o.lower_bound_radius = radius;
    auto single = std::make_shared<HybridAStar>(g, sc->vehicle, o);
    HybridAStar batched(g, sc->vehicle, o);
    std::vector<double> row(pts.size());
    for (std::size_t a = 0; a < pts.size(); a += 7) {
      batched.lower_bounds(pts[a], pts, row);
      for (std::size_t b = 0; b < pts.size(); ++b)
        EXPECT_EQ(row[b], single->lower_bound(pts[a], pts[b])) << a << " -> " << b;
    }
    EXPECT_THROW(batched.lower_bounds(pts[0], pts, std::span<double>(row.data(), 3)),
                 std::invalid_argument);
    // The cache's rows, filled from four threads at once, hold the same numbers.
    tour::ArcCache cache(single, pts);
    std::vector<std::thread> pool;
    std::atomic<int> wrong{0};
    for (int t = 0; t < 4; ++t)
      pool.emplace_back([&, t] {
        for (std::size_t a = 0; a < pts.size(); ++a)
          for (std::size_t b = 0; b < pts.size(); ++b) {
            const std::size_t aa = (a + static_cast<std::size_t>(t) * 13) % pts.size();
            const double expect = aa == b ? 0.0 : single->lower_bound(pts[aa], pts[b]);
            if (cache.lower_bound(NodeIndex(static_cast<int>(aa)),
                                  NodeIndex(static_cast<int>(b))) != expect)
              ++wrong;
          }
      });
    for (auto& th : pool) th.join();
    EXPECT_EQ(wrong.load(), 0);
    EXPECT_EQ(cache.bound_rows(), pts.size());
  }
  // The default batch (one call per target) for planners without their own.
  motion::CurveArcPlanner rs(sc->vehicle.min_turning_radius, true);
  std::vector<double> row(pts.size());
  rs.lower_bounds(pts[1], pts, row);
  for (std::size_t b = 0; b < pts.size(); ++b) EXPECT_EQ(row[b], rs.lower_bound(pts[1], pts[b]));
}

TEST_P(HybridAStarScene, LazyFieldEqualsTheFullDijkstraOnEveryCell) {
  const std::string scene = std::string(SCANTOUR_SOURCE_DIR) + "/datasets/" + GetParam();
  auto sc = io::read_scenario(scene + ".scenario.yaml");
  ASSERT_TRUE(sc.ok());
  auto job = planner::run_map_job(scene + ".ply", *sc, {});
  ASSERT_TRUE(job.ok());
  const auto& g = *job->grid;
  const GridGeometry& geo = g.geometry();
  Rng rng(11);
  std::vector<Vec2d> goals;
  for (int k = 0; k < 3; ++k) goals.push_back(random_standable(g, rng));
  // A goal off passable ground beside passable cells: its field starts from a closed cell.
  for (int j = 1; j + 1 < geo.height && goals.size() < 4; ++j)
    for (int i = 1; i + 1 < geo.width && goals.size() < 4; ++i)
      if (!g.passable(i, j) && g.passable(i + 1, j)) goals.push_back(geo.center(i, j));
  ASSERT_EQ(goals.size(), 4u);
  std::vector<std::size_t> order(geo.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  for (const Vec2d& goal : goals) {
    const auto c = geo.cell_of(goal.x(), goal.y());
    const auto ref = full_dijkstra(g, c->first, c->second);
    std::size_t finite = 0;
    for (float v : ref) finite += std::isfinite(v);
    EXPECT_GT(finite, 100u);
    // One thread, cells asked in a random order (the field grows in many resumptions).
    {
      HybridAStar planner(g, sc->vehicle);
      for (std::size_t k = order.size(); k > 1; --k) std::swap(order[k - 1], order[rng.below(k)]);
      std::size_t wrong = 0;
      for (std::size_t k : order) {
        const int i = static_cast<int>(k % static_cast<std::size_t>(geo.width)),
                  j = static_cast<int>(k / static_cast<std::size_t>(geo.width));
        const double d = planner.grid_distance(goal, geo.center(i, j));
        wrong += !(d == static_cast<double>(ref[k]));
      }
      EXPECT_EQ(wrong, 0u);
    }
    // Two threads reading and growing one field at once, each in its own random order.
    {
      HybridAStar planner(g, sc->vehicle);
      std::atomic<std::size_t> wrong{0};
      std::vector<std::thread> pool;
      for (int t = 0; t < 2; ++t)
        pool.emplace_back([&, t] {
          Rng r(100 + static_cast<std::uint64_t>(t));
          std::vector<std::size_t> mine = order;
          for (std::size_t k = mine.size(); k > 1; --k) std::swap(mine[k - 1], mine[r.below(k)]);
          for (std::size_t k : mine) {
            const int i = static_cast<int>(k % static_cast<std::size_t>(geo.width)),
                      j = static_cast<int>(k / static_cast<std::size_t>(geo.width));
            if (!(planner.grid_distance(goal, geo.center(i, j)) == static_cast<double>(ref[k])))
              ++wrong;
          }
        });
      for (auto& th : pool) th.join();
      EXPECT_EQ(wrong.load(), 0u);
    }
  }
}

TEST_P(HybridAStarScene, ArcsDoNotDependOnTheCacheOrOnThreads) {
  const std::string scene = std::string(SCANTOUR_SOURCE_DIR) + "/datasets/" + GetParam();
  auto sc = io::read_scenario(scene + ".scenario.yaml");
  ASSERT_TRUE(sc.ok());
  auto job = planner::run_map_job(scene + ".ply", *sc, {});
  ASSERT_TRUE(job.ok());
  const auto& g = *job->grid;
  Rng rng(23);
  // A few goals, each asked from several starts (as the tour asks arcs), in a fixed order.
  std::vector<Vec2d> goals;
  for (int k = 0; k < 4; ++k) goals.push_back(random_standable(g, rng));
  std::vector<ArcQuery> queries;
  for (int k = 0; k < 24; ++k) {
    const Vec2d a = random_standable(g, rng);
    queries.push_back({{a.x(), a.y(), rng.uniform(-3.14, 3.14)},
                       goals[static_cast<std::size_t>(k) % goals.size()],
                       std::nullopt});
  }
  auto stop = [] { return StopCondition::after_iterations(200'000); };
  HybridAStar big(g, sc->vehicle);
  std::vector<ArcResult> ref;
  for (const auto& q : queries) ref.push_back(big.plan(q, stop()));
  int found = 0;
  for (const auto& r : ref) found += r.found();
  EXPECT_GE(found, 12);
  EXPECT_EQ(big.heuristic_cache_stats().evicted, 0u);
  EXPECT_EQ(big.heuristic_cache_stats().fields, goals.size());

  // No field kept between calls: every plan grows its goal's field anew.
  motion::HybridAStarOptions none;
  none.heuristic_cache_bytes = 0;
  HybridAStar tiny(g, sc->vehicle, none);
  for (std::size_t k = queries.size(); k-- > 0;) {  // and in the reverse order
    expect_same_arc(tiny.plan(queries[k], stop()), ref[k], "budget 0, query " + std::to_string(k));
    EXPECT_EQ(tiny.heuristic_cache_stats().bytes, 0u);
  }
  EXPECT_GE(tiny.heuristic_cache_stats().evicted, queries.size() - 1);

  // Two threads on one planner with a budget of about one field, so that fields are dropped
  // while the other thread still uses them.
  motion::HybridAStarOptions one;
  one.heuristic_cache_bytes = big.heuristic_cache_stats().bytes / goals.size();
  for (std::size_t budget : {one.heuristic_cache_bytes, std::size_t{512} << 20}) {
    motion::HybridAStarOptions o;
    o.heuristic_cache_bytes = budget;
    HybridAStar shared(g, sc->vehicle, o);
    std::vector<ArcResult> got(queries.size());
    std::vector<std::thread> pool;
    for (int t = 0; t < 2; ++t)
      pool.emplace_back([&, t] {
        for (std::size_t k = static_cast<std::size_t>(t); k < queries.size(); k += 2)
          got[k] = shared.plan(queries[k], stop());
      });
    for (auto& th : pool) th.join();
    for (std::size_t k = 0; k < queries.size(); ++k)
      expect_same_arc(got[k], ref[k], "2 threads, query " + std::to_string(k));
    EXPECT_LE(shared.heuristic_cache_stats().bytes, budget);
  }
}

TEST_P(HybridAStarScene, HeuristicCacheStaysWithinItsBudget) {
  const std::string scene = std::string(SCANTOUR_SOURCE_DIR) + "/datasets/" + GetParam();
  auto sc = io::read_scenario(scene + ".scenario.yaml");
  ASSERT_TRUE(sc.ok());
  auto job = planner::run_map_job(scene + ".ply", *sc, {});
  ASSERT_TRUE(job.ok());
  const auto& g = *job->grid;
  Rng rng(31);
  std::vector<Vec2d> pts;
  for (int k = 0; k < 40; ++k) pts.push_back(random_standable(g, rng));
  // Unbounded: one field per source, all kept.
  HybridAStar all(g, sc->vehicle);
  std::vector<double> row(pts.size());
  for (const Vec2d& p : pts) all.lower_bounds(p, pts, row);
  const auto full = all.heuristic_cache_stats();
  EXPECT_EQ(full.fields, pts.size());
  EXPECT_EQ(full.evicted, 0u);
  EXPECT_GT(full.bytes, 0u);
  // A quarter of that: never more than the budget once a call returns.
  motion::HybridAStarOptions o;
  o.heuristic_cache_bytes = full.bytes / 4;
  HybridAStar part(g, sc->vehicle, o);
  for (std::size_t k = 0; k < pts.size(); ++k) {
    part.lower_bounds(pts[k], pts, row);
    (void)part.plan({{pts[k].x(), pts[k].y(), 0.0}, pts[(k + 1) % pts.size()], std::nullopt},
                    StopCondition::after_iterations(20'000));
    const auto s = part.heuristic_cache_stats();
    EXPECT_LE(s.bytes, o.heuristic_cache_bytes) << "after call " << k;
    EXPECT_GE(s.fields, 1u);
  }
  const auto s = part.heuristic_cache_stats();
  EXPECT_GT(s.evicted, 0u);
  EXPECT_LT(s.fields, pts.size());
  EXPECT_GE(s.peak_bytes, s.bytes);
  // Options are checked.
  motion::HybridAStarOptions bad;
  bad.lower_bound_radius = 0.0;
  EXPECT_FALSE(bad.validate().ok());
  bad.lower_bound_radius = NAN;
  EXPECT_FALSE(bad.validate().ok());
  bad.lower_bound_radius = INFINITY;
  EXPECT_TRUE(bad.validate().ok());
}

INSTANTIATE_TEST_SUITE_P(Scenes, HybridAStarScene, ::testing::Values("cross-room", "nine-rooms"),
                         [](const auto& param_info) {
                           std::string s = param_info.param;
                           std::replace(s.begin(), s.end(), '-', '_');
                           return s;
                         });

// ---- Smoothing of the drive (motion/smoother.hpp) ----

/// A drive along y = yc + a sin(2 pi x / wl), x from x0 to x1, poses `ds` apart, headings along
/// the curve: the lattice wobble the smoother must iron out.
std::vector<PathPose> wobbly_drive(double x0, double x1, double yc, double a, double wl,
                                   double ds) {
  std::vector<PathPose> p;
  for (double x = x0; x <= x1 + 1e-9; x += ds) {
    const double k = 2.0 * std::numbers::pi / wl;
    p.push_back({x, yc + a * std::sin(k * x), std::atan(a * k * std::cos(k * x)), false});
  }
  return p;
}

/// The smoother's rules, checked independently of its own code: the ends and the cusps (and
/// their neighbours) as they were, every pose and every midpoint on free cells, the curvature
/// within the vehicle's (or what it was), no pose nearer than its floor.
void expect_smoothing_rules(const density::NavigabilityGrid& g, const VehicleParams& v,
                            const std::vector<PathPose>& before, const std::vector<PathPose>& after,
                            const motion::SmootherOptions& opt) {
  ASSERT_EQ(before.size(), after.size());
  const std::size_t n = before.size();
  auto same = [](const PathPose& a, const PathPose& b) {
    return a.x == b.x && a.y == b.y && a.yaw == b.yaw && a.reverse == b.reverse;
  };
  for (std::size_t i : {std::size_t{0}, std::size_t{1}, n - 2, n - 1})
    EXPECT_TRUE(same(before[i], after[i])) << "end pose " << i << " moved";
  double min0 = INFINITY;
  for (const auto& p : before) min0 = std::min(min0, motion::interpolated_clearance(g, p.x, p.y));
  for (std::size_t i = 1; i + 1 < n; ++i) {
    EXPECT_EQ(before[i].reverse, after[i].reverse) << "gear changed at " << i;
    if (before[i].reverse != before[i + 1].reverse) {
      for (std::size_t k = i - 1; k <= i + 1; ++k)
        EXPECT_TRUE(same(before[k], after[k])) << "cusp pose " << k << " moved";
    }
  }
  const double kmax = 1.02 / v.min_turning_radius + 1e-9;
  for (std::size_t i = 0; i < n; ++i) {
    const PathPose& p = after[i];
    ASSERT_TRUE(footprint_on_free_cells(g, v, p)) << "pose " << i << " at " << p.x << ", " << p.y;
    if (same(before[i], p)) continue;
    EXPECT_LE(std::hypot(p.x - before[i].x, p.y - before[i].y), opt.max_shift + 1e-9);
    const double c0 = motion::interpolated_clearance(g, before[i].x, before[i].y);
    EXPECT_GE(motion::interpolated_clearance(g, p.x, p.y) + 1e-9,
              std::min(c0, std::max(min0, opt.comfort_clearance)))
        << "pose " << i << " came nearer to an obstacle";
    for (std::size_t s : {i, i + 1}) {
      if (s < 1 || s >= n) continue;
      const PathPose &a = after[s - 1], &b = after[s];
      const double chord = std::hypot(b.x - a.x, b.y - a.y);
      const double k = std::abs(wrap_angle(b.yaw - a.yaw)) / chord;
      const double k0 = std::abs(wrap_angle(before[s].yaw - before[s - 1].yaw)) /
                        std::hypot(before[s].x - before[s - 1].x, before[s].y - before[s - 1].y);
      EXPECT_LE(k, std::max(kmax, k0 + 1e-9)) << "segment " << s;
      PathPose mid{0.5 * (a.x + b.x), 0.5 * (a.y + b.y),
                   wrap_angle(a.yaw + 0.5 * wrap_angle(b.yaw - a.yaw)), b.reverse};
      EXPECT_TRUE(footprint_on_free_cells(g, v, mid)) << "between poses " << s - 1 << " and " << s;
    }
  }
}

TEST(Smoother, IronsOutAWobbleInTheOpenAndKeepsTheEnds) {
  VehicleParams v;
  World w = make_world(box_room(0, 0, 20, 20), v);
  motion::FootprintChecker checker(*w.grid, v);
  const auto before = wobbly_drive(2.0, 18.0, 10.0, 0.15, 4.0, 0.1);
  auto after = before;
  motion::SmootherOptions opt;
  const auto st = motion::smooth_path(after, checker, opt);
  expect_smoothing_rules(*w.grid, v, before, after, opt);
  EXPECT_NEAR(st.heading_change_before, motion::heading_change(before), 1e-12);
  EXPECT_NEAR(st.heading_change_after, motion::heading_change(after), 1e-12);
  // The wobble's heading swings (about 16 m / 4 m x 4 x 0.23 rad = 3.7 rad) mostly gone.
  EXPECT_GT(st.heading_change_before, 3.0);
  EXPECT_LT(st.heading_change_after, 0.25 * st.heading_change_before);
  EXPECT_LT(st.length_after, st.length_before);
  EXPECT_GT(st.moved, before.size() / 2);
  // Off: nothing moves.
  auto off = before;
  opt.enabled = false;
  const auto none = motion::smooth_path(off, checker, opt);
  EXPECT_EQ(none.moved, 0u);
  for (std::size_t i = 0; i < off.size(); ++i) EXPECT_EQ(off[i].y, before[i].y);
}

TEST(Smoother, NeverComesNearerToAWallThanItWas) {
  // A corridor 1.6 m wide for a 0.8 m wide vehicle, and a wobble that brushes both walls:
  // straightening it must not take a pose nearer a wall than the wobble's own nearest pass.
  VehicleParams v;
  World w = make_world(box_room(0, 0, 16, 1.6), v);
  motion::FootprintChecker checker(*w.grid, v);
  const auto before = wobbly_drive(2.0, 14.0, 0.8, 0.12, 3.0, 0.1);
  for (const auto& p : before) ASSERT_TRUE(checker.free(p.x, p.y, p.yaw));
  auto after = before;
  motion::SmootherOptions opt;
  const auto st = motion::smooth_path(after, checker, opt);
  expect_smoothing_rules(*w.grid, v, before, after, opt);
  EXPECT_GE(st.min_clearance_after + 1e-9, st.min_clearance_before);
  EXPECT_LT(st.heading_change_after, st.heading_change_before);
}

TEST(Smoother, HybridAStarDrivesGetSmootherAndStayValid) {
  // Arcs around a block and a U-turn with reversing: the rules hold on the search's own poses,
  // the cusps stay where they are, and the summed heading change never grows.
  VehicleParams v;
  World w = make_world(box_room(0, 0, 20, 12, {Box3d{{8, 4, 0}, {12, 8, 2}}}), v);
  HybridAStar planner(*w.grid, v);
  World corridor = make_world(box_room(0, 0, 14, 2.4), v);
  HybridAStar narrow(*corridor.grid, v);
  struct Case {
    const World* world;
    const HybridAStar* planner;
    ArcQuery query;
  };
  const std::vector<Case> cases = {
      {&w, &planner, {{2, 2, 0}, {18, 10}, std::nullopt}},
      {&w, &planner, {{2, 10, 0}, {18, 2}, 0.0}},
      {&w, &planner, {{18, 6, std::numbers::pi}, {2, 6}, std::nullopt}},
      {&corridor, &narrow, {{4, 1.2, 0}, {6, 1.2}, std::numbers::pi}}};
  double sum_before = 0.0, sum_after = 0.0;
  for (const Case& c : cases) {
    auto r = c.planner->plan(c.query, StopCondition::after_seconds(10));
    ASSERT_TRUE(r.found()) << r.message;
    auto after = r.path;
    motion::SmootherOptions opt;
    const auto st = motion::smooth_path(after, c.planner->checker(), opt);
    expect_smoothing_rules(*c.world->grid, v, r.path, after, opt);
    EXPECT_LE(st.heading_change_after, st.heading_change_before + 1e-9);
    sum_before += st.heading_change_before;
    sum_after += st.heading_change_after;
  }
  // These drives are arcs at full steer and straight lines already: little to iron out, but
  // never more turning than before.
  EXPECT_LE(sum_after, sum_before + 1e-9);
}

}  // namespace
}  // namespace scantour

#include "scantour/tour/search.hpp"
#include "scantour/tour/solvers.hpp"

namespace scantour {
namespace {

TEST(TourOnRealArcs, HeadingDependentArcsThroughTheCache) {
  // Eight nodes on a 20 m square, each seeing one POI, two indirect ones seeing two; arcs are
  // Reeds-Shepp curves (heading-dependent), served lazily through the ArcCache.
  Rng rng(3);
  std::vector<Vec2d> nodes = {Vec2d(0, 0)};
  for (int k = 0; k < 8; ++k) nodes.emplace_back(rng.uniform(0, 20), rng.uniform(0, 20));
  std::vector<std::vector<PoiId>> rows = {{PoiId(0)},           {PoiId(1)}, {PoiId(2)},
                                          {PoiId(3)},           {PoiId(4)}, {PoiId(0), PoiId(1)},
                                          {PoiId(2), PoiId(3)}, {PoiId(4)}};
  auto cache =
      std::make_shared<tour::ArcCache>(std::make_shared<motion::CurveArcPlanner>(1.5, true), nodes);
  tour::PlannerOracle oracle(cache, 0.0, 1.0);
  tour::CoverageProblem p{VisibilityMatrix(5, rows), &oracle};
  const auto paper = tour::solve_paper(p, {tour::CoverageState::Update::kExact});
  ASSERT_TRUE(paper.feasible());
  const std::size_t planned_by_paper = paper.arcs_planned;
  EXPECT_LT(planned_by_paper, 9u * 8u);  // lazily: far fewer than all arcs
  tour::SearchOptions so;
  so.iterations = 100;
  const auto ours = tour::search(p, so, StopCondition::after_seconds(10), &paper);
  const auto best = tour::exhaustive(p, {}, StopCondition::after_seconds(60));
  ASSERT_EQ(best.status, tour::TourStatus::kOptimal);
  EXPECT_LE(ours.cost, paper.cost + 1e-9);
  EXPECT_GE(ours.cost, best.cost - 1e-9);
  EXPECT_TRUE(tour::covers(p, ours.nodes));
  // The costs are real: re-evaluating the tour leg by leg gives the same cost, and each leg is
  // at least its Euclidean length.
  const auto again = tour::evaluate(p, ours.nodes);
  EXPECT_NEAR(again.cost, ours.cost, 1e-9);
  for (std::size_t k = 0; k < again.legs.size(); ++k) {
    const int a = k == 0 ? 0 : ours.nodes[k - 1];
    const int b = k == ours.nodes.size() ? 0 : ours.nodes[k];
    EXPECT_GE(again.legs[k].cost + 1e-9, oracle.lower_bound(a, b));
  }
}

}  // namespace
}  // namespace scantour
