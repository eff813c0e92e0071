// POIs on surfaces and the reasons of unobservable POIs, on small constructed scenes: a floor
// of 0.1 m voxels with walls, poles and boxes. Each reason is checked against what it claims
// (by brute force over the standable cells with the reference voxel march), and against the
// same scene changed so that the cause is gone (then the POI is observed).

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <iterator>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "scantour/cloud/cloud.hpp"
#include "scantour/density/navigability.hpp"
#include "scantour/density/occupancy_map.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/planner/map_job.hpp"
#include "scantour/planner/planner.hpp"
#include "scantour/visibility/occlusion.hpp"
#include "scantour/visibility/viewpoints.hpp"

namespace scantour {
namespace {

using visibility::Unobservable;
constexpr double kRes = 0.1;

/// Voxel-centre points of axis-aligned boxes [lo, hi) at 0.1 m.
struct SceneBuilder {
  std::vector<Vec3f> points;
  void box(const Vec3d& lo, const Vec3d& hi) {
    for (double x = lo.x() + kRes / 2; x < hi.x(); x += kRes)
      for (double y = lo.y() + kRes / 2; y < hi.y(); y += kRes)
        for (double z = lo.z() + kRes / 2; z < hi.z(); z += kRes)
          points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
  }
  /// A hollow box with walls (and lid and bottom) `t` thick.
  void hollow(const Vec3d& lo, const Vec3d& hi, double t) {
    box(lo, {hi.x(), hi.y(), lo.z() + t});
    box({lo.x(), lo.y(), hi.z() - t}, hi);
    box(lo, {lo.x() + t, hi.y(), hi.z()});
    box({hi.x() - t, lo.y(), lo.z()}, hi);
    box(lo, {hi.x(), lo.y() + t, hi.z()});
    box({lo.x(), hi.y() - t, lo.z()}, hi);
  }
  /// The floor: 12 x 8 m, its top at z = 0.1.
  SceneBuilder() { box({0, 0, 0}, {12, 8, 0.1}); }
};

struct Scene {
  density::OccupancyMap map;
  density::NavigabilityGrid grid;
};

Scene build(const SceneBuilder& b) {
  auto map = density::OccupancyMap::from_points(b.points, kRes);
  EXPECT_TRUE(map.ok()) << map.status().message();
  auto grid = density::NavigabilityGrid::build(*map, b.points, {});
  EXPECT_TRUE(grid.ok()) << grid.status().message();
  return {std::move(map).value(), std::move(grid).value()};
}

struct Outcome {
  bool observed = false;
  std::optional<visibility::UnobservedPoi> why;
};

/// The POI's outcome with Embree (quads and boxes) and with the voxel march; all must agree.
Outcome observe(const Scene& s, const Vec3d& poi, const Vec2d& start, double range = 30.0) {
  SCOPED_TRACE("POI (" + std::to_string(poi.x()) + ", " + std::to_string(poi.y()) + ", " +
               std::to_string(poi.z()) + ")");
  visibility::ViewpointOptions o;
  o.max_range = range;
  o.threads = 1;
  std::vector<std::unique_ptr<visibility::OcclusionQuery>> queries;
  queries.push_back(visibility::make_voxel_march(s.map));
  for (auto g :
       {visibility::EmbreeGeometry::kExposedQuads, visibility::EmbreeGeometry::kUserBoxes}) {
    visibility::EmbreeOptions eo;
    eo.geometry = g;
    auto q = visibility::make_embree_occlusion(s.map, eo);
    EXPECT_TRUE(q.ok()) << q.status().message();
    queries.push_back(std::move(q).value());
  }
  std::optional<Outcome> first;
  for (const auto& q : queries) {
    auto vs = visibility::compute_viewpoints(s.grid, s.map, *q, {&poi, 1}, start, o);
    EXPECT_TRUE(vs.ok()) << vs.status().message();
    if (!vs.ok()) return {};
    Outcome r;
    r.observed = vs->unobserved.empty();
    if (!r.observed) r.why = vs->unobserved.front();
    if (!first) {
      first = r;
    } else {
      EXPECT_EQ(r.observed, first->observed) << q->name();
      if (r.why && first->why) {
        EXPECT_EQ(r.why->reason, first->why->reason) << q->name();
      }
    }
  }
  return *first;
}

/// Brute force over the standable cells: in range of the POI, reachable from `start`, and with
/// a clear line to the POI's voxel by the voxel march (the first occupied voxel met on the way
/// to the POI is none or the POI's own).
struct Census {
  int in_range_reachable = 0, in_range_unreachable = 0;
  int clear_reachable = 0, clear_unreachable = 0;
};
Census census(const Scene& s, const Vec3d& poi, const Vec2d& start, double range = 30.0) {
  const auto& geo = s.grid.geometry();
  const auto sc = geo.cell_of(start.x(), start.y());
  EXPECT_TRUE(sc);
  const int comp = s.grid.component(sc->first, sc->second);
  const density::VoxelIndex pv = s.map.voxel_of(poi);
  Census c;
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i) {
      if (!s.grid.standable(i, j)) continue;
      const Vec2d xy = geo.center(i, j);
      const Vec3d eye(xy.x(), xy.y(), s.grid.ground(i, j) + 1.2);
      if ((poi - eye).norm() > range) continue;
      const bool reach = s.grid.component(i, j) == comp;
      (reach ? c.in_range_reachable : c.in_range_unreachable)++;
      const auto hit = visibility::first_occupied_voxel(
          s.map, visibility::Segment{eye.cast<float>(), poi.cast<float>()});
      if (!hit || *hit == pv) (reach ? c.clear_reachable : c.clear_unreachable)++;
    }
  return c;
}

const Vec2d kStart(2.0, 4.0);

TEST(SurfacePoi, PointsOnAWallFaceAreObservedAsTheVoxelMarchSays) {
  SceneBuilder b;
  b.box({8.0, 2.0, 0.1}, {8.2, 6.0, 3.0});  // a wall facing the start, 0.2 m thick
  const Scene s = build(b);
  int observed = 0, n = 0;
  // Points of the scan on the wall's west face: inside its first voxel layer, at every depth
  // of that layer, at heights above and below the sensor, and far to the sides (grazing lines).
  for (double depth : {0.001, 0.05, 0.099})
    for (double y = 2.05; y < 6.0; y += 0.65)
      for (double z : {0.25, 1.03, 2.17, 2.93}) {
        const Vec3d poi(8.0 + depth, y, z);
        ASSERT_TRUE(s.map.is_occupied(s.map.voxel_of(poi)));
        const Outcome r = observe(s, poi, kStart);
        const Census c = census(s, poi, kStart);
        ++n;
        observed += r.observed;
        EXPECT_TRUE(r.observed) << "POI (" << poi.transpose()
                                << "): " << (r.why ? r.why->message : "");
        EXPECT_GT(c.clear_reachable, 0) << "the reference sees (" << poi.transpose() << ")";
      }
  EXPECT_EQ(observed, n);
}

TEST(SurfacePoi, ThePoiOwnVoxelIsNotAnOccluderButAVoxelInFrontIs) {
  SceneBuilder b;
  b.box({8.0, 2.0, 0.1}, {8.2, 6.0, 3.0});
  const Scene s = build(b);
  // The far (east) face's voxel of the wall, seen from the west only: the wall's first layer
  // lies in front of it. There is ground east of the wall, reachable round its ends.
  const Vec3d back(8.15, 4.0, 1.0);
  const Outcome r = observe(s, back, kStart);
  const Census c = census(s, back, kStart);
  EXPECT_EQ(r.observed, c.clear_reachable > 0);
  EXPECT_GT(c.clear_reachable, 0) << "seen from the ground east of the wall";
  // Its sight line from a west position is blocked by the first layer, not by its own voxel.
  const Vec3d eye(6.0, 4.0, 1.3);
  const auto seg = visibility::sight_line(eye, back, kRes, true);
  const auto hit = visibility::first_occupied_voxel(s.map, seg);
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->x, 80);  // the wall's west layer, x in [8.0, 8.1)
  const auto front = visibility::sight_line(eye, Vec3d(8.05, 4.0, 1.0), kRes, true);
  EXPECT_FALSE(visibility::first_occupied_voxel(s.map, front));
}

TEST(Unobservable, OutOfRangeIsTrue) {
  SceneBuilder b;
  b.box({9.0, 3.9, 0.1}, {9.2, 4.1, 3.0});  // a pole
  const Scene s = build(b);
  const Vec3d poi(2.0, 4.0, 8.5);  // 7.2 m above the sensor at the start
  const Outcome r = observe(s, poi, kStart, 5.0);
  ASSERT_FALSE(r.observed);
  EXPECT_EQ(r.why->reason, Unobservable::kOutOfRange) << r.why->message;
  const Census c = census(s, poi, kStart, 5.0);
  EXPECT_EQ(c.in_range_reachable, 0) << "out_of_range, yet a reachable position is in range";
  // With the range it needs, it is observed: range was the cause.
  EXPECT_TRUE(observe(s, poi, kStart, 10.0).observed);
}

TEST(Unobservable, AHugeRangeCoversTheWholeMapWithoutOverflow) {
  // The search window of a POI is +-range around it: 1e9 m at 0.1 m cells is 1e10 cells, more
  // than an int holds. The window is clamped to the grid before it becomes a cell number, so
  // the POI is observed as with any range that covers the map (it used to be out_of_range).
  SceneBuilder b;
  b.box({9.0, 3.9, 0.1}, {9.2, 4.1, 3.0});  // a pole
  const Scene s = build(b);
  const Vec3d poi(2.0, 4.0, 8.5);
  ASSERT_TRUE(observe(s, poi, kStart, 10.0).observed);
  for (double range : {1e4, 1e9, 1e15}) {
    SCOPED_TRACE("range " + std::to_string(range));
    const Outcome r = observe(s, poi, kStart, range);
    EXPECT_TRUE(r.observed) << (r.why ? r.why->message : std::string());
  }
}

TEST(Unobservable, NoStandingRoomIsTrue) {
  // A dead-end corridor 1.2 m wide between solid blocks: the vehicle (0.8 m wide) passes, but
  // a viewpoint needs 0.72 m of clearance all round. The POI at its end is 3 m from anything
  // else.
  auto corridor = [](double width) {
    SceneBuilder b;
    b.box({5.0, 0.0, 0.1}, {12.0, 4.1 - width / 2, 2.5});
    b.box({5.0, 4.1 + width / 2, 0.1}, {12.0, 8.0, 2.5});
    return build(b);
  };
  const Vec3d poi(11.5, 4.1, 1.0);
  const Scene narrow = corridor(1.2);
  const Outcome r = observe(narrow, poi, kStart, 3.0);
  ASSERT_FALSE(r.observed);
  EXPECT_EQ(r.why->reason, Unobservable::kNoStandingRoom) << r.why->message;
  ASSERT_TRUE(r.why->nearest_position);
  // True: no reachable standable cell in range, reachable ground in range.
  const Census c = census(narrow, poi, kStart, 3.0);
  EXPECT_EQ(c.in_range_reachable, 0);
  const auto& geo = narrow.grid.geometry();
  const auto cell = geo.cell_of(r.why->nearest_position->x(), r.why->nearest_position->y());
  ASSERT_TRUE(cell);
  EXPECT_TRUE(narrow.grid.passable(cell->first, cell->second));
  EXPECT_FALSE(narrow.grid.standable(cell->first, cell->second));
  // A corridor 2 m wide leaves room to stand: then it is observed.
  EXPECT_TRUE(observe(corridor(2.0), poi, kStart, 3.0).observed);
}

TEST(Unobservable, NotReachableIsTrue) {
  SceneBuilder b;
  b.box({6.0, 0.0, 0.1}, {6.3, 8.0, 2.5});  // a wall across the room: two components
  b.box({9.0, 3.9, 0.1}, {9.2, 4.1, 2.0});  // a pole in the eastern part
  const Scene s = build(b);
  const Vec3d poi(9.01, 4.0, 1.0);  // on the pole's west face
  const Outcome r = observe(s, poi, kStart);
  ASSERT_FALSE(r.observed);
  EXPECT_EQ(r.why->reason, Unobservable::kNotReachable) << r.why->message;
  ASSERT_TRUE(r.why->nearest_position);
  EXPECT_GT(r.why->nearest_position->x(), 6.3) << "the position that would see it lies east";
  const Census c = census(s, poi, kStart);
  EXPECT_EQ(c.clear_reachable, 0);
  EXPECT_GT(c.clear_unreachable, 0);
  // Starting in the eastern part, it is observed: reachability was the cause.
  EXPECT_TRUE(observe(s, poi, Vec2d(10.5, 6.0)).observed);
}

TEST(Unobservable, OccludedIsTrueAndNamesTheOccluder) {
  SceneBuilder b;
  b.hollow({8.0, 3.0, 0.1}, {9.0, 5.0, 1.1}, 0.2);  // a closed crate, walls 0.2 m thick
  const Scene s = build(b);
  for (const Vec3d& poi : {Vec3d(8.5, 4.0, 0.6),      // in the crate's empty inside
                           Vec3d(8.85, 4.0, 0.6)}) {  // on the inner face of its east wall
    SCOPED_TRACE(poi.transpose());
    const Outcome r = observe(s, poi, kStart);
    ASSERT_FALSE(r.observed);
    EXPECT_EQ(r.why->reason, Unobservable::kOccluded) << r.why->message;
    ASSERT_TRUE(r.why->blocked_at);
    EXPECT_TRUE(s.map.is_occupied(s.map.voxel_of(*r.why->blocked_at)));
    EXPECT_NE(s.map.voxel_of(*r.why->blocked_at), s.map.voxel_of(poi));
    EXPECT_NE(r.why->message.find("blocked"), std::string::npos);
    const Census c = census(s, poi, kStart);
    EXPECT_GT(c.in_range_reachable, 0);
    EXPECT_EQ(c.clear_reachable + c.clear_unreachable, 0);
    // The nudge it is given (to the crate's outside, within a metre) is observed.
    ASSERT_TRUE(r.why->nudge_to);
    EXPECT_LE((*r.why->nudge_to - poi).norm(), 1.0 + 1e-9);
    EXPECT_TRUE(observe(s, *r.why->nudge_to, kStart).observed);
  }
  // Without the crate the same point is observed: the crate was the cause.
  const Scene open = build(SceneBuilder{});
  EXPECT_TRUE(observe(open, Vec3d(8.5, 4.0, 0.6), kStart).observed);
}

TEST(Unobservable, InsideObstacleOnlyWhenEnclosed) {
  SceneBuilder b;
  b.box({8.0, 3.0, 0.1}, {9.0, 4.0, 1.1});  // a solid block, 1 m on each side
  const Scene s = build(b);
  const Vec3d buried(8.55, 3.55, 0.65);
  ASSERT_TRUE(visibility::poi_enclosed(s.map, buried));
  const Outcome r = observe(s, buried, kStart);
  ASSERT_FALSE(r.observed);
  EXPECT_EQ(r.why->reason, Unobservable::kInsideObstacle) << r.why->message;
  // Its nudge is the block's surface, and a POI there is observed.
  ASSERT_TRUE(r.why->nudge_to);
  EXPECT_FALSE(visibility::poi_enclosed(s.map, *r.why->nudge_to));
  EXPECT_LE((*r.why->nudge_to - buried).norm(), 0.6);
  EXPECT_TRUE(observe(s, *r.why->nudge_to, kStart).observed);
  // Every voxel of the block's surface layer that faces the room is observed (not inside).
  for (const Vec3d& face :
       {Vec3d(8.05, 3.55, 0.65), Vec3d(8.55, 3.05, 0.65), Vec3d(8.55, 3.95, 0.65),
        Vec3d(8.95, 3.55, 0.65), Vec3d(8.55, 3.55, 1.05)}) {
    ASSERT_FALSE(visibility::poi_enclosed(s.map, face));
    const Outcome f = observe(s, face, kStart);
    EXPECT_TRUE(f.observed) << face.transpose() << ": " << (f.why ? f.why->message : "");
  }
}

TEST(SurfacePoi, SightLineEndsOutsideThePoiVoxelOnTheSideFacingTheEye) {
  const Vec3d poi(1.05, 2.07, 0.33);  // voxel (10, 20, 3)
  for (const Vec3d& eye : {Vec3d(-3, 2.5, 1.2), Vec3d(5, -1, 0.1), Vec3d(1.0, 2.0, 5.0)}) {
    const auto seg = visibility::sight_line(eye, poi, kRes, true);
    const Vec3d end = seg.to.cast<double>();
    const Vec3d lo(1.0, 2.0, 0.3), hi(1.1, 2.1, 0.4);
    const Vec3d near = eye.cwiseMax(lo).cwiseMin(hi);
    EXPECT_LT((end - near).norm(), kRes / 32) << eye.transpose();
    const bool inside = (end.array() >= lo.array()).all() && (end.array() < hi.array()).all();
    EXPECT_FALSE(inside) << "the segment must end outside the POI's own voxel";
  }
  // A POI in a free voxel is judged by the segment to the POI itself.
  const auto free = visibility::sight_line(Vec3d(0, 0, 1), poi, kRes, false);
  EXPECT_EQ(free.to, poi.cast<float>());
  EXPECT_EQ(free.tolerance, 0.0f);
  // It carries the surface tolerance; a POI in an occupied voxel's segments carry none.
  EXPECT_EQ(visibility::sight_line(Vec3d(0, 0, 1), poi, kRes, false, 0.25).tolerance, 0.25f);
  EXPECT_EQ(visibility::sight_line(Vec3d(0, 0, 1), poi, kRes, true, 0.25).tolerance, 0.0f);
}

// ---- Real scans: POIs taken from the clouds' own points --------------------------------------

std::string real(const std::string& rel) {
  return std::string(SCANTOUR_SHARED_DIR) + "/data/real/" + rel;
}

struct RealCase {
  std::string name, file;
  double resolution;
};
void PrintTo(const RealCase& c, std::ostream* os) {
  *os << c.name;
}

/// Points of the cloud on vertical structures (walls, poles, kerb faces) around `start`: the
/// point's voxel has an occupied voxel above or below it and a free horizontal neighbour (a
/// surface, not inside a solid), it lies 3 to 40 m from the start horizontally and 0.1 to 2.5 m
/// above the start's ground. One per (azimuth bin of 10 degrees, height band), the nearest to
/// the start: deterministic, spread around the start. At most `max_pois`.
std::vector<Vec3d> surface_pois(const planner::MapJob& job, const Vec2d& start, double ground,
                                std::size_t max_pois) {
  const auto& map = *job.map;
  std::map<int, std::pair<double, Vec3d>> best;
  for (const Vec3f& pf : job.cloud->points) {
    const Vec3d p = pf.cast<double>();
    const double r = (p.head<2>() - start).norm(), h = p.z() - ground;
    if (r < 3.0 || r > 40.0 || h < 0.1 || h > 2.5) continue;
    const density::VoxelIndex v = map.voxel_of(p);
    const bool vertical =
        map.is_occupied({v.x, v.y, v.z + 1}) || map.is_occupied({v.x, v.y, v.z - 1});
    const bool surface =
        !map.is_occupied({v.x + 1, v.y, v.z}) || !map.is_occupied({v.x - 1, v.y, v.z}) ||
        !map.is_occupied({v.x, v.y + 1, v.z}) || !map.is_occupied({v.x, v.y - 1, v.z});
    if (!vertical || !surface) continue;
    const double az = std::atan2(p.y() - start.y(), p.x() - start.x());
    const int bin = static_cast<int>(std::floor((az + M_PI) / (M_PI / 18.0))) * 3 + (h < 0.5   ? 0
                                                                                     : h < 1.5 ? 1
                                                                                               : 2);
    auto it = best.find(bin);
    if (it == best.end() || r < it->second.first) best[bin] = {r, p};
  }
  std::vector<Vec3d> out;
  for (const auto& [bin, rp] : best) out.push_back(rp.second);
  // Every other one when there are too many (keeps the spread).
  while (out.size() > max_pois) {
    std::vector<Vec3d> half;
    for (std::size_t i = 0; i < out.size(); i += 2) half.push_back(out[i]);
    out = half;
  }
  return out;
}

class RealScanSurfacePois : public ::testing::TestWithParam<RealCase> {};

TEST_P(RealScanSurfacePois, ObservedWhereverTheVoxelMarchReachesTheirVoxel) {
  const RealCase& rc = GetParam();
  if (!std::filesystem::exists(real(rc.file))) GTEST_SKIP() << "no " << real(rc.file);
  planner::MapJobOptions mo;
  mo.resolution = rc.resolution;
  mo.viewpoints = false;
  auto job = planner::run_map_job(real(rc.file), std::nullopt, mo);
  ASSERT_TRUE(job.ok()) << job.status().message();
  const auto& grid = *job->grid;
  const auto& geo = grid.geometry();
  // The start: the standable cell nearest the scanner in the scanner's passable component (the
  // local origin of these scans is the sensor's frame or near it).
  std::map<int, std::size_t> sizes;
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i)
      if (grid.component(i, j) >= 0) ++sizes[grid.component(i, j)];
  if (sizes.empty())
    GTEST_SKIP() << "the navigability grid has no passable cell on this scan (the ground model "
                    "on sparse sweeps, issue 13 item 1): nothing to observe from";
  // The scanner's own piece of passable ground (the one nearest it), where a vehicle that
  // scanned from there stands: with the ground model on sweeps it is the street around it.
  const Vec2d scanner = -job->origin.head<2>();
  int comp = -1;
  double cd = INFINITY;
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i)
      if (grid.component(i, j) >= 0 && (geo.center(i, j) - scanner).norm() < cd) {
        cd = (geo.center(i, j) - scanner).norm();
        comp = grid.component(i, j);
      }
  std::optional<std::pair<int, int>> sc;
  double sd = INFINITY;
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i)
      if (grid.component(i, j) == comp && grid.standable(i, j) &&
          (geo.center(i, j) - scanner).norm() < sd) {
        sd = (geo.center(i, j) - scanner).norm();
        sc = {i, j};
      }
  if (!sc)
    GTEST_SKIP() << "the largest passable piece (" << sizes[comp]
                 << " cells) has no standable cell";
  const Vec2d start = geo.center(sc->first, sc->second);
  const double ground = grid.ground(sc->first, sc->second);
  const std::vector<Vec3d> pois = surface_pois(*job, start, ground, 40);
  ASSERT_GE(pois.size(), 20u) << "too few surface points around the start";

  visibility::ViewpointOptions vo;
  vo.max_range = 12.0;
  vo.stride = 2;
  auto embree = visibility::make_embree_occlusion(*job->map);
  ASSERT_TRUE(embree.ok()) << embree.status().message();
  auto vs = visibility::compute_viewpoints(grid, *job->map, **embree, pois, start, vo);
  ASSERT_TRUE(vs.ok()) << vs.status().message();
  // The same with the reference voxel march as the occlusion query: the same POIs observed,
  // for the same reasons.
  const auto march_query = visibility::make_voxel_march(*job->map);
  auto vs_march = visibility::compute_viewpoints(grid, *job->map, *march_query, pois, start, vo);
  ASSERT_TRUE(vs_march.ok()) << vs_march.status().message();
  ASSERT_EQ(vs_march->unobserved.size(), vs->unobserved.size());
  for (std::size_t k = 0; k < vs->unobserved.size(); ++k) {
    EXPECT_EQ(vs_march->unobserved[k].poi, vs->unobserved[k].poi);
    EXPECT_EQ(vs_march->unobserved[k].reason, vs->unobserved[k].reason);
  }
  std::vector<char> observed(pois.size(), 1);
  std::map<Unobservable, int> reasons;
  for (const auto& u : vs->unobserved) {
    observed[u.poi.index()] = 0;
    ++reasons[u.reason];
  }

  // The reference, per POI: the standable reachable cells of the same stride within range from
  // which the voxel march's first occupied voxel towards the POI is none or the POI's own; and,
  // for the figure before this rule, the old one (a segment ending one voxel short of the POI).
  const double res = job->map->resolution();
  const auto& march = march_query;
  int ref_observed = 0, old_observed = 0, got_observed = 0, missed = 0;
  for (std::size_t p = 0; p < pois.size(); ++p) {
    const Vec3d& q = pois[p];
    const density::VoxelIndex pv = job->map->voxel_of(q);
    bool ref = false, old = false;
    for (int j = 0; j < geo.height && !(ref && old); j += vo.stride)
      for (int i = 0; i < geo.width && !(ref && old); i += vo.stride) {
        if (!grid.standable(i, j) || grid.component(i, j) != comp) continue;
        const Vec2d xy = geo.center(i, j);
        const Vec3d eye(xy.x(), xy.y(), grid.ground(i, j) + vo.sensor_height);
        const double dist = (q - eye).norm();
        if (dist > vo.max_range) continue;
        if (!ref) {
          const auto hit = visibility::first_occupied_voxel(
              *job->map, visibility::Segment{eye.cast<float>(), q.cast<float>()});
          ref = !hit || *hit == pv;
        }
        if (!old) {
          const visibility::Segment seg{eye.cast<float>(),
                                        Vec3d(q - (q - eye) / dist * res).cast<float>()};
          std::uint8_t b = 1;
          march->occluded({&seg, 1}, {&b, 1});
          old = b == 0;
        }
      }
    ref_observed += ref;
    old_observed += old;
    got_observed += observed[p];
    if (ref && !observed[p]) {
      ++missed;
      ADD_FAILURE() << rc.name << ": POI " << p << " at (" << q.transpose()
                    << ") has a clear line to its voxel but is unobserved";
    }
  }
  std::cout << rc.name << ": " << pois.size() << " surface POIs around (" << start.transpose()
            << "), largest piece " << sizes[comp] << " cells; observed " << got_observed
            << ", reference (clear line to the voxel) " << ref_observed
            << ", old rule (one voxel short) " << old_observed << "; unobserved:";
  for (const auto& [r, n] : reasons) std::cout << " " << visibility::to_string(r) << " " << n;
  std::cout << "\n";
  RecordProperty("observed", got_observed);
  RecordProperty("reference", ref_observed);
  RecordProperty("old_rule", old_observed);
  EXPECT_EQ(missed, 0);
  // Every unobserved one was judged inside_obstacle only when enclosed.
  for (const auto& u : vs->unobserved)
    if (u.reason == Unobservable::kInsideObstacle) {
      EXPECT_TRUE(visibility::poi_enclosed(*job->map, pois[u.poi.index()]));
    }
}

INSTANTIATE_TEST_SUITE_P(
    Shared, RealScanSurfacePois,
    ::testing::Values(RealCase{"kitti00_merged", "kitti00/frames0-5_merged_voxel10cm.pcd", 0.1},
                      RealCase{"kitti00_sweep", "kitti00/000000.pcd", 0.1},
                      RealCase{"pjlab_street",
                               "pjlab-street/top_center_lidar_2021-10-26-16-21-29-468.pcd", 0.1},
                      RealCase{"smrt_velodyne", "smrt-velodyne/merged_2frames.pcd", 0.1},
                      RealCase{"pjlab_hall", "pjlab-indoor-hall/factory_calib_1.pcd", 0.1},
                      RealCase{"pcl_room", "pcl-room/room_scan1.pcd", 0.1},
                      RealCase{"fr079", "fr079-corridor/geb079_occupied_voxels.pcd", 0.08}),
    [](const auto& param_info) { return param_info.param.name; });

}  // namespace
}  // namespace scantour

namespace scantour {
namespace {

// ---- FR-079: the .bt and the PCD of its occupied voxels are the same floor -------------------

TEST(Fr079, BtAndPcdGiveTheSameVoxelsAndTheSameObservablePois) {
  const std::string bt = real("fr079-corridor/geb079.bt"),
                    pcd = real("fr079-corridor/geb079_occupied_voxels.pcd");
  if (!std::filesystem::exists(bt) || !std::filesystem::exists(pcd))
    GTEST_SKIP() << "no FR-079 scans in ../shared/data/real";
  auto sc = io::read_scenario(std::string(SCANTOUR_SOURCE_DIR) + "/datasets/fr079.scenario.yaml");
  ASSERT_TRUE(sc.ok()) << sc.status().message();
  auto a = planner::run_map_job(bt, *sc, {});
  ASSERT_TRUE(a.ok()) << a.status().message();
  auto b = planner::run_map_job(pcd, *sc, {});  // at the scenario's resolution, 0.08 m
  ASSERT_TRUE(b.ok()) << b.status().message();
  EXPECT_EQ(a->map->resolution(), b->map->resolution());
  const auto& va = a->map->occupied();
  const auto& vb = b->map->occupied();
  std::vector<std::uint64_t> only_a, only_b;
  std::set_difference(va.begin(), va.end(), vb.begin(), vb.end(), std::back_inserter(only_a));
  std::set_difference(vb.begin(), vb.end(), va.begin(), va.end(), std::back_inserter(only_b));
  std::cout << "FR-079: .bt " << va.size() << " occupied voxels, PCD " << vb.size()
            << "; only in .bt " << only_a.size() << ", only in PCD " << only_b.size() << "\n";
  for (std::size_t k = 0; k < std::min<std::size_t>(only_a.size(), 3); ++k) {
    const auto v = density::unpack(only_a[k]);
    std::cout << "  only .bt: " << a->map->center_of(v).transpose() << "\n";
  }
  for (std::size_t k = 0; k < std::min<std::size_t>(only_b.size(), 3); ++k) {
    const auto v = density::unpack(only_b[k]);
    std::cout << "  only PCD: " << b->map->center_of(v).transpose() << "\n";
  }
  EXPECT_EQ(only_a.size() + only_b.size(), 0u);

  // The same ground, the same viewpoints, the same unobserved POIs for the same reasons.
  const auto& ga = *a->grid;
  const auto& gb = *b->grid;
  ASSERT_EQ(ga.geometry().width, gb.geometry().width);
  ASSERT_EQ(ga.geometry().height, gb.geometry().height);
  std::size_t ground_differs = 0, state_differs = 0;
  for (int j = 0; j < ga.geometry().height; ++j)
    for (int i = 0; i < ga.geometry().width; ++i) {
      state_differs += ga.state(i, j) != gb.state(i, j);
      const float za = ga.ground(i, j), zb = gb.ground(i, j);
      ground_differs += !(za == zb || (std::isnan(za) && std::isnan(zb)));
    }
  EXPECT_EQ(state_differs, 0u);
  EXPECT_EQ(ground_differs, 0u) << "cells whose ground height differs";
  const auto& pa = *a->viewpoints;
  const auto& pb = *b->viewpoints;
  ASSERT_EQ(pa.viewpoints.size(), pb.viewpoints.size());
  for (std::size_t v = 0; v < pa.viewpoints.size(); ++v) {
    EXPECT_EQ(pa.viewpoints[v].cell_i, pb.viewpoints[v].cell_i) << v;
    EXPECT_EQ(pa.viewpoints[v].cell_j, pb.viewpoints[v].cell_j) << v;
    EXPECT_EQ(pa.viewpoints[v].sees, pb.viewpoints[v].sees) << v;
  }
  ASSERT_EQ(pa.unobserved.size(), pb.unobserved.size());
  for (std::size_t k = 0; k < pa.unobserved.size(); ++k) {
    EXPECT_EQ(pa.unobserved[k].poi, pb.unobserved[k].poi);
    EXPECT_EQ(pa.unobserved[k].reason, pb.unobserved[k].reason);
  }

  // And POIs on the floor's surfaces, taken from the PCD's points around the start: observed
  // alike from either.
  const Vec2d start = Vec2d(sc->start.x, sc->start.y) - b->origin.head<2>();
  const auto cell = gb.geometry().cell_of(start.x(), start.y());
  ASSERT_TRUE(cell);
  const auto pois = surface_pois(*b, start, gb.ground(cell->first, cell->second), 40);
  ASSERT_GE(pois.size(), 20u);
  auto vo = visibility::ViewpointOptions::from_scenario(*sc);
  std::vector<std::vector<PoiId>> unobserved;
  for (const auto* job : {&*a, &*b}) {
    auto occ = visibility::make_embree_occlusion(*job->map);
    ASSERT_TRUE(occ.ok());
    auto vs = visibility::compute_viewpoints(*job->grid, *job->map, **occ, pois, start, vo);
    ASSERT_TRUE(vs.ok()) << vs.status().message();
    std::vector<PoiId> ids;
    for (const auto& u : vs->unobserved) ids.push_back(u.poi);
    unobserved.push_back(ids);
  }
  EXPECT_EQ(unobserved[0], unobserved[1]);

  // The car of issue 13 (2.0 x 1.6 m) in the corridor: the same answers from either file, and
  // viewpoints in the corridor (it stands where its footprint fits along the corridor).
  Scenario car = *sc;
  car.vehicle.length = 2.0;
  car.vehicle.width = 1.6;
  auto ca = planner::run_map_job(bt, car, {});
  auto cb = planner::run_map_job(pcd, car, {});
  ASSERT_EQ(ca.ok(), cb.ok()) << (ca.ok() ? cb.status().message() : ca.status().message());
  ASSERT_TRUE(ca.ok()) << ca.status().message();
  EXPECT_GE(ca->viewpoints->viewpoints.size(), 2u) << "no viewpoint for the car in the corridor";
  EXPECT_LT(ca->viewpoints->unobserved.size(), sc->pois.size());
  if (ca.ok()) {
    ASSERT_EQ(ca->viewpoints->viewpoints.size(), cb->viewpoints->viewpoints.size());
    ASSERT_EQ(ca->viewpoints->unobserved.size(), cb->viewpoints->unobserved.size());
    for (std::size_t k = 0; k < ca->viewpoints->unobserved.size(); ++k) {
      EXPECT_EQ(ca->viewpoints->unobserved[k].poi, cb->viewpoints->unobserved[k].poi);
      EXPECT_EQ(ca->viewpoints->unobserved[k].reason, cb->viewpoints->unobserved[k].reason);
    }
  }
  std::cout << "FR-079 surface POIs: " << pois.size() << ", unobserved from the .bt "
            << unobserved[0].size() << ", from the PCD " << unobserved[1].size() << "\n";
}

}  // namespace
}  // namespace scantour
