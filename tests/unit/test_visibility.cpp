// Density and visibility on the synthetic scenes (against their analytic solids) and on real
// scans (Embree against the voxel ray-marcher).

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>

#include "scantour/cloud/cloud.hpp"
#include "scantour/core/random.hpp"
#include "scantour/density/navigability.hpp"
#include "scantour/io/map_io.hpp"
#include "scantour/io/plan_files.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/planner/map_job.hpp"
#include "scantour/synthetic/scenes.hpp"
#include "scantour/tour/coverage_state.hpp"
#include "test_helpers.hpp"
#include "test_scenes.hpp"

namespace scantour {
namespace {

using visibility::ViewpointKind;

using test::dataset;
using test::have_real;
using test::real;
using test::run_scene;

/// Every entry of the computed visibility matrix against the analytic walls.
void expect_matrix_matches_analytic(const synthetic::Scene& scene, const planner::MapJob& job) {
  const auto& vs = *job.viewpoints;
  const Scenario& sc = job.scenario;
  for (std::size_t v = 0; v < vs.viewpoints.size(); ++v) {
    const Vec3d eye = vs.viewpoints[v].sensor + job.origin;
    for (std::size_t p = 0; p < sc.pois.size(); ++p) {
      const Vec3d& q = sc.pois[p].position;
      const bool analytic =
          (q - eye).norm() <= sc.sensor.max_range && !synthetic::segment_blocked(scene, eye, q);
      EXPECT_EQ(vs.matrix.sees(ViewpointId(v), PoiId(p)), analytic)
          << scene.name << ": viewpoint " << v << " at (" << eye.x() << ", " << eye.y()
          << ") and POI " << sc.pois[p].id;
    }
  }
}

TEST(Visibility, CrossRoomMatchesTheAnalyticWalls) {
  const auto scene = synthetic::cross_room();
  const auto job = run_scene(scene);
  const auto& vs = *job.viewpoints;
  EXPECT_TRUE(vs.unobserved.empty());
  ASSERT_EQ(vs.viewpoints.size(), 4u);  // no position sees two POIs: direct viewpoints only
  for (const auto& v : vs.viewpoints) {
    EXPECT_EQ(v.kind, ViewpointKind::kDirect);
    EXPECT_EQ(v.sees.size(), 1u);
  }
  expect_matrix_matches_analytic(scene, job);
}

TEST(Visibility, NineRoomsMatchesTheAnalyticWallsAndThePaper) {
  const auto scene = synthetic::nine_rooms();
  const auto job = run_scene(scene);
  const auto& vs = *job.viewpoints;
  EXPECT_TRUE(vs.unobserved.empty());
  expect_matrix_matches_analytic(scene, job);
  // About 15 nodes (the paper): 8 direct + one indirect per gap that sees two POIs.
  EXPECT_GE(vs.viewpoints.size(), 13u);
  EXPECT_LE(vs.viewpoints.size(), 16u);
  std::set<std::set<std::string>> pairs;
  for (const auto& v : vs.viewpoints) {
    if (v.kind != ViewpointKind::kIndirect) continue;
    ASSERT_EQ(v.sees.size(), 2u);
    std::set<std::string> ids;
    for (PoiId p : v.sees) ids.insert(job.scenario.pois[p.index()].id);
    pairs.insert(ids);
    EXPECT_LT(v.sensor.y() + job.origin.y(), 40.0)
        << "an indirect viewpoint along the northern wall";
  }
  const std::set<std::set<std::string>> expected = {{"SW", "S"}, {"S", "SE"}, {"SE", "E"},
                                                    {"E", "NE"}, {"NW", "W"}, {"W", "SW"}};
  EXPECT_EQ(pairs, expected);
  // The weights are the row sums, and Algorithm 2 takes them to zero.
  tour::CoverageState st(vs.matrix, tour::CoverageState::Update::kExact);
  EXPECT_EQ(st.total_weight(), 8 + 12);
}

TEST(Visibility, ViewpointsAreDeterministicWithOneOrTwoThreads) {
  auto sc = io::read_scenario(dataset("nine-rooms.scenario.yaml"));
  ASSERT_TRUE(sc.ok());
  planner::MapJobOptions one, two;
  one.threads = 1;
  two.threads = 2;
  auto a = planner::run_map_job(dataset("nine-rooms.ply"), *sc, one);
  auto b = planner::run_map_job(dataset("nine-rooms.ply"), *sc, two);
  ASSERT_TRUE(a.ok() && b.ok());
  auto strip = [](std::string s) { return s.substr(0, s.find("\"stats\"")); };
  EXPECT_EQ(strip(io::viewpoints_json(*a)), strip(io::viewpoints_json(*b)));
}

/// Random segments inside a map's bounds.
std::vector<visibility::Segment> random_segments(const density::OccupancyMap& map, std::size_t n,
                                                 std::uint64_t seed) {
  const Box3d b = map.occupied_bounds();
  Rng rng(seed);
  std::vector<visibility::Segment> segs(n);
  // Short segments (0.1 to 3 m) in random directions: about half meet a voxel, and many pass
  // close to one, which is where two exact implementations can differ.
  for (auto& s : segs) {
    Vec3d a, dir;
    for (int k = 0; k < 3; ++k) a[k] = rng.uniform(b.min[k], b.max[k]);
    do {
      dir = Vec3d(rng.normal(), rng.normal(), rng.normal());
    } while (dir.norm() < 1e-6);
    s.from = a.cast<float>();
    s.to = (a + dir.normalized() * rng.uniform(0.1, 3.0)).cast<float>();
  }
  return segs;
}

/// Each Embree geometry's answers for `segs`, with the geometry's name (none for a geometry that
/// cannot be built: a failure).
std::vector<std::pair<std::string, std::vector<std::uint8_t>>> embree_answers(
    const density::OccupancyMap& map, const std::vector<visibility::Segment>& segs) {
  std::vector<std::pair<std::string, std::vector<std::uint8_t>>> out;
  for (auto geometry :
       {visibility::EmbreeGeometry::kExposedQuads, visibility::EmbreeGeometry::kUserBoxes}) {
    visibility::EmbreeOptions eo;
    eo.geometry = geometry;
    auto embree = visibility::make_embree_occlusion(map, eo);
    if (!embree.ok()) {
      ADD_FAILURE() << embree.status().message();
      continue;
    }
    std::vector<std::uint8_t> got(segs.size());
    (*embree)->occluded(segs, got);
    out.emplace_back((*embree)->name(), std::move(got));
  }
  return out;
}

TEST(Occlusion, EmbreeAgreesWithTheVoxelMarchOnARealScan) {
  if (!have_real()) GTEST_SKIP() << "no ../shared/data/real";
  auto map = density::OccupancyMap::read_bt(real("fr079-corridor/geb079.bt"));
  ASSERT_TRUE(map.ok()) << map.status().message();
  const auto segs = random_segments(*map, 1000000, 5);
  auto march = visibility::make_voxel_march(*map);
  std::vector<std::uint8_t> ref(segs.size());
  march->occluded(segs, ref);
  const auto plain = embree_answers(*map, segs);
  EXPECT_EQ(plain.size(), 2u);
  for (const auto& [name, got] : plain) {
    std::size_t agree = 0, blocked = 0;
    for (std::size_t i = 0; i < segs.size(); ++i) {
      agree += got[i] == ref[i];
      blocked += ref[i];
    }
    const double rate = static_cast<double>(agree) / static_cast<double>(segs.size());
    RecordProperty(name + "_agreement", std::to_string(rate));
    std::cout << name << " agrees with the voxel march on " << agree << " of " << segs.size()
              << " segments (" << rate * 100 << "%); " << blocked << " blocked\n";
    EXPECT_GE(rate, 0.999) << name;
    EXPECT_GT(blocked, segs.size() / 10) << "the rays must meet walls to test anything";
    EXPECT_LT(blocked, segs.size() * 9 / 10) << "and miss them too";
  }
  // With a surface tolerance on every segment (0 to 1 m, sensor.surface_tolerance): the same
  // agreement, and the tolerance clears some segments the plain ones found blocked.
  std::vector<visibility::Segment> tol(segs.begin(), segs.begin() + 200000);
  Rng rng(6);
  for (auto& s : tol) s.tolerance = static_cast<float>(rng.uniform(0.0, 1.0));
  std::vector<std::uint8_t> tref(tol.size());
  march->occluded(tol, tref);
  std::size_t cleared = 0;
  for (std::size_t i = 0; i < tol.size(); ++i) cleared += ref[i] && !tref[i];
  EXPECT_GT(cleared, tol.size() / 100) << "the tolerance must decide some segments";
  const auto tolerant = embree_answers(*map, tol);
  EXPECT_EQ(tolerant.size(), 2u);
  for (const auto& [name, got] : tolerant) {
    std::size_t agree = 0;
    for (std::size_t i = 0; i < tol.size(); ++i) agree += got[i] == tref[i];
    std::cout << name << " with tolerances agrees on " << agree << " of " << tol.size()
              << " segments (" << cleared << " cleared by the tolerance)\n";
    EXPECT_GE(static_cast<double>(agree) / static_cast<double>(tol.size()), 0.999) << name;
  }
}

TEST(Occlusion, ContractEdgeCases) {
  auto sc = io::read_scenario(dataset("cross-room.scenario.yaml"));
  ASSERT_TRUE(sc.ok());
  auto job = planner::run_map_job(dataset("cross-room.ply"), *sc, {});
  ASSERT_TRUE(job.ok());
  auto embree = visibility::make_embree_occlusion(*job->map);
  ASSERT_TRUE(embree.ok());
  auto march = visibility::make_voxel_march(*job->map);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<visibility::Segment> segs = {
      {Vec3f(nan, 0, 1), Vec3f(1, 1, 1)},  // non-finite: occluded
      {Vec3f(2, 2, 1), Vec3f(2, 2, 1)},    // zero length in free space
      {Vec3f(2, 2, 1), Vec3f(2, -2, 1)},   // through the west-east arm
      {Vec3f(2, 2, 1), Vec3f(4, 4, 1)},    // free
  };
  // Inside one occupied voxel: the voxel holding `from` counts.
  const density::VoxelIndex v =
      density::unpack(job->map->occupied()[job->map->occupied().size() / 2]);
  const Vec3f c = job->map->center_of(v).cast<float>();
  segs.push_back({c, c + Vec3f(0.01f, 0.0f, 0.0f)});
  for (const auto* q : {embree->get(), march.get()}) {
    std::vector<std::uint8_t> out(segs.size());
    q->occluded(segs, out);
    EXPECT_EQ(out, (std::vector<std::uint8_t>{1, 0, 1, 0, 1})) << q->name();
  }
}

TEST(BadInput, SceneWithoutGroundPoiInsideAWallStartInAnObstacle) {
  test::TempDir tmp;
  // A vertical wall and nothing else: no ground.
  std::string xyz;
  for (int i = 0; i < 50; ++i)
    for (int k = 0; k < 20; ++k)
      xyz += std::to_string(i * 0.1) + " 0 " + std::to_string(k * 0.1) + "\n";
  test::write_bytes(tmp.file("wall.xyz"), xyz);
  auto no_ground = planner::run_map_job(tmp.file("wall.xyz"), std::nullopt, {});
  ASSERT_FALSE(no_ground.ok());
  EXPECT_NE(no_ground.status().message().find("no drivable ground"), std::string::npos)
      << no_ground.status().message();

  auto sc = io::read_scenario(dataset("cross-room.scenario.yaml"));
  ASSERT_TRUE(sc.ok());
  Scenario inside = *sc;
  // Half a metre under the floor: every sight line crosses the floor. (A POI in a voxel of a
  // surface is seen when a sight line reaches that voxel: see visibility::sight_line.)
  inside.pois.push_back({"under-floor", Vec3d(3.0, 3.0, -0.5)});
  // Outside the room's corner and above it: more than 3.5 m from every standable position.
  inside.pois.push_back({"sky", Vec3d(9.7, 9.7, 3.7)});
  auto job = planner::run_map_job(dataset("cross-room.ply"), inside, {});
  ASSERT_TRUE(job.ok()) << job.status().message();
  std::map<std::string, visibility::Unobservable> reasons;
  for (const auto& u : job->viewpoints->unobserved)
    reasons[inside.pois[u.poi.index()].id] = u.reason;
  ASSERT_EQ(reasons.size(), 2u);
  EXPECT_EQ(reasons["under-floor"], visibility::Unobservable::kOccluded);
  EXPECT_EQ(reasons["sky"], visibility::Unobservable::kOutOfRange);
  EXPECT_EQ(job->viewpoints->viewpoints.size(), 4u);  // the other four are planned as before

  Scenario blocked = *sc;
  blocked.start = {0.0, -7.0, 0.0};  // inside the screen
  auto bad = planner::run_map_job(dataset("cross-room.ply"), blocked, {});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("not on navigable ground"), std::string::npos)
      << bad.status().message();
}

TEST(Occlusion, MergedFacesAnswerAsOneQuadPerFace) {
  // Coplanar exposed faces merged into rectangles cover the same surface: the answers agree
  // with one quad per face and with the voxel march (up to grazing segments).
  const auto job = run_scene(synthetic::nine_rooms());
  const auto segs = random_segments(*job.map, 200000, 9);
  visibility::EmbreeOptions merged, single;
  single.merge_faces = false;
  auto a = visibility::make_embree_occlusion(*job.map, merged);
  auto b = visibility::make_embree_occlusion(*job.map, single);
  ASSERT_TRUE(a.ok() && b.ok());
  auto march = visibility::make_voxel_march(*job.map);
  std::vector<std::uint8_t> ra(segs.size()), rb(segs.size()), rm(segs.size());
  (*a)->occluded(segs, ra);
  (*b)->occluded(segs, rb);
  march->occluded(segs, rm);
  std::size_t same = 0, with_march = 0, blocked = 0;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    same += ra[i] == rb[i];
    with_march += ra[i] == rm[i];
    blocked += rm[i];
  }
  EXPECT_GE(same, segs.size() - segs.size() / 10000) << "merged and single quads disagree";
  EXPECT_GE(with_march, segs.size() - segs.size() / 1000);
  EXPECT_GT(blocked, segs.size() / 20) << "the segments must meet walls to test anything";
  // And the viewpoints of the scene come out the same.
  std::vector<Vec3d> pois;
  for (const Poi& p : job.scenario.pois) pois.push_back(p.position - job.origin);
  const Vec2d start = Vec2d(job.scenario.start.x, job.scenario.start.y) - job.origin.head<2>();
  const auto vo = visibility::ViewpointOptions::from_scenario(job.scenario);
  auto va = visibility::compute_viewpoints(*job.grid, *job.map, **a, pois, start, vo);
  auto vb = visibility::compute_viewpoints(*job.grid, *job.map, **b, pois, start, vo);
  ASSERT_TRUE(va.ok() && vb.ok());
  ASSERT_EQ(va->viewpoints.size(), vb->viewpoints.size());
  for (std::size_t v = 0; v < va->viewpoints.size(); ++v)
    EXPECT_EQ(va->viewpoints[v].sees, vb->viewpoints[v].sees) << "viewpoint " << v;
}

}  // namespace
}  // namespace scantour
