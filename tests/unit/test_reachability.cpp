// Issue 28, items 1 and 6: the start checked with the drive planner's own collision model, the
// visibility stage's "reachable" against the hybrid A*'s drives, and reasons that point at the
// fix (not_reachable where positions in range exist but cannot be reached; no no_standing_room
// in drive mode; no_drive naming the viewpoint and the blocking cell).

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "scantour/io/plan_files.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/motion/hybrid_astar.hpp"
#include "scantour/planner/map_job.hpp"
#include "scantour/planner/planner.hpp"
#include "test_helpers.hpp"

namespace scantour {
namespace {

using test::dataset;
using test::have_real;
using test::real;

std::string fr079() {
  return real("fr079-corridor/geb079.bt");
}

/// datasets/fr079.scenario.yaml with issue 13's car (2.0 x 1.6 m), started at (0, y, yaw 0).
Scenario fr079_car(double y) {
  auto sc = io::read_scenario(dataset("fr079.scenario.yaml"));
  EXPECT_TRUE(sc.ok()) << sc.status().message();
  Scenario s = *sc;
  s.vehicle.length = 2.0;
  s.vehicle.width = 1.6;
  s.start.y = y;
  return s;
}

planner::PlannerOptions quick() {
  planner::PlannerOptions o;
  o.time_limit = 60.0;
  o.tour_seconds = 10.0;
  return o;
}

TEST(StartPose, StartInCollisionIsAnInputErrorNamingTheNearestFreePoses) {
  if (!have_real()) GTEST_SKIP() << "no ../shared/data/real";
  const Scenario sc = fr079_car(0.1);
  // The drive planner's own check says the start is in collision...
  auto job = planner::run_map_job(fr079(), sc, {});
  ASSERT_TRUE(job.ok()) << job.status().message();
  const motion::HybridAStar astar(*job->grid, sc.vehicle);
  const Pose2 local{sc.start.x - job->origin.x(), sc.start.y - job->origin.y(), sc.start.yaw};
  ASSERT_FALSE(astar.checker().free(local.x, local.y, local.yaw));
  // ... so plan refuses it before any work, as invalid input, naming free poses.
  planner::Planner p(sc, quick());
  auto plan = p.plan(fr079());
  ASSERT_FALSE(plan.ok()) << "a start in collision was planned from";
  EXPECT_EQ(plan.status().code(), StatusCode::kInvalidInput) << plan.status().message();
  const std::string& m = plan.status().message();
  EXPECT_NE(m.find("in collision"), std::string::npos) << m;
  EXPECT_NE(m.find("nearest free poses"), std::string::npos) << m;
  ASSERT_NE(p.job(), nullptr);
  ASSERT_FALSE(p.job()->start_suggestions.empty()) << m;
  // Every pose it names fits, by the same check, and the nearest is near.
  const Vec2d first = p.job()->start_suggestions.front();
  EXPECT_TRUE(astar.checker().free(first.x(), first.y(), sc.start.yaw)) << m;
  EXPECT_LT((first - Vec2d(local.x, local.y)).norm(), 0.5) << m;
  // Started there, the same scenario is accepted (whether the car gets anywhere from so tight
  // a pose is the tour's to say).
  Scenario moved = sc;
  moved.start.x = first.x() + job->origin.x();
  moved.start.y = first.y() + job->origin.y();
  planner::Planner q(moved, quick());
  auto ok = q.plan(fr079());
  ASSERT_TRUE(ok.ok()) << ok.status().message();
}

TEST(StartPose, TheIssuesFreeStartStillPlans) {
  if (!have_real()) GTEST_SKIP() << "no ../shared/data/real";
  planner::Planner p(fr079_car(-0.12), quick());
  auto plan = p.plan(fr079());
  ASSERT_TRUE(plan.ok()) << plan.status().message();
  EXPECT_GE(plan->stops.size(), 1u);
}

// ---- reasons ---------------------------------------------------------------------------------

std::map<std::string, planner::UnobservedPoi> by_id(const planner::Plan& plan) {
  std::map<std::string, planner::UnobservedPoi> m;
  for (const auto& u : plan.unobserved) m.emplace(u.id, u);
  return m;
}

TEST(Reasons, PositionsInRangeThatCannotBeReachedAreNotReachableNotOutOfRange) {
  if (!have_real()) GTEST_SKIP() << "no ../shared/data/real";
  planner::Planner p(fr079_car(-0.12), quick());
  auto plan = p.plan(fr079());
  ASSERT_TRUE(plan.ok()) << plan.status().message();
  const auto& vs = *p.job()->viewpoints;
  int not_reachable = 0;
  for (const auto& u : vs.unobserved) {
    // out_of_range only when no standable position lies in range: the message says so, and
    // names the nearest position the vehicle can reach.
    if (u.reason == visibility::Unobservable::kOutOfRange) {
      EXPECT_EQ(u.message.find("cannot be reached"), std::string::npos) << u.message;
      EXPECT_NE(u.message.find("can reach"), std::string::npos) << u.message;
    }
    if (u.reason == visibility::Unobservable::kNotReachable) {
      ++not_reachable;
      EXPECT_NE(u.message.find("the nearest position the vehicle can reach is"), std::string::npos)
          << u.message;
    }
  }
  // F6, F7 and F8 (offices the car cannot enter) were out_of_range before issue 28.
  const auto m = by_id(*plan);
  for (const char* id : {"F6", "F7", "F8"}) {
    ASSERT_TRUE(m.count(id)) << id;
    EXPECT_EQ(m.at(id).reason, planner::UnobservedReason::kNotReachable)
        << id << ": " << m.at(id).message;
  }
  EXPECT_GE(not_reachable, 3);
}

TEST(Reasons, NoStandingRoomIsNeverGivenInDriveMode) {
  if (!have_real()) GTEST_SKIP() << "no ../shared/data/real";
  // In stops mode the car cannot stand near F5 (the issue's case: no_standing_room)...
  {
    planner::Planner p(fr079_car(-0.12), quick());
    auto plan = p.plan(fr079());
    ASSERT_TRUE(plan.ok()) << plan.status().message();
    const auto m = by_id(*plan);
    ASSERT_TRUE(m.count("F5"));
    EXPECT_EQ(m.at("F5").reason, planner::UnobservedReason::kNoStandingRoom);
  }
  // ... in drive mode it need not stand: F5 is seen from ground the car passes, or occluded.
  auto o = quick();
  o.observe = ObserveMode::kDrive;
  planner::Planner p(fr079_car(-0.12), o);
  auto plan = p.plan(fr079());
  ASSERT_TRUE(plan.ok()) << plan.status().message();
  for (const auto& u : plan->unobserved)
    EXPECT_NE(u.reason, planner::UnobservedReason::kNoStandingRoom) << u.id << ": " << u.message;
}

// ---- the map's "reachable" against the drive planner's ----------------------------------------

struct Scene {
  const char* name;
  std::string scan;
  std::string scenario;
  bool real_data;
};

/// Every viewpoint the visibility stage calls reachable (at most 12 per scene and mode, evenly
/// spaced in the viewpoints' order) has a drive from the start by the hybrid A* (the plan's own
/// options), in stops and in drive mode. Returns the viewpoints checked.
int check_reachability(const std::vector<Scene>& scenes) {
  int checked = 0;
  for (const Scene& s : scenes) {
    if (s.real_data && !have_real()) continue;
    auto sc = io::read_scenario(s.scenario);
    EXPECT_TRUE(sc.ok()) << sc.status().message();
    if (!sc.ok()) continue;
    for (ObserveMode mode : {ObserveMode::kStops, ObserveMode::kDrive}) {
      planner::MapJobOptions mo;
      mo.observe = mode;
      auto job = planner::run_map_job(s.scan, *sc, mo);
      EXPECT_TRUE(job.ok()) << s.name << ": " << job.status().message();
      if (!job.ok()) continue;
      const planner::PlannerOptions po;
      const motion::HybridAStar astar(*job->grid, sc->vehicle, po.hybrid_astar);
      const auto& vps = job->viewpoints->viewpoints;
      const std::size_t n = vps.size(), take = std::min<std::size_t>(n, 12);
      const Pose2 start{sc->start.x - job->origin.x(), sc->start.y - job->origin.y(),
                        sc->start.yaw};
      for (std::size_t k = 0; k < take; ++k) {
        const auto& v = vps[k * n / take];
        ArcQuery q{start, v.sensor.head<2>(), std::nullopt};
        const auto arc = astar.plan(q, StopCondition::after_seconds(30.0));
        ++checked;
        EXPECT_EQ(arc.status, ArcStatus::kFound)
            << s.name << " (" << to_string(mode) << "): viewpoint " << k * n / take << " at ("
            << (v.sensor.x() + job->origin.x()) << ", " << (v.sensor.y() + job->origin.y())
            << ") is reachable by the map but the drive planner says " << arc.message;
      }
    }
  }
  return checked;
}

TEST(Reachability, EveryViewpointTheMapCallsReachableHasADriveFromTheStart) {
  const int checked = check_reachability(
      {{"cross-room", dataset("cross-room.pcd"), dataset("cross-room.scenario.yaml"), false},
       {"nine-rooms", dataset("nine-rooms.pcd"), dataset("nine-rooms.scenario.yaml"), false},
       {"fr079", fr079(), dataset("fr079.scenario.yaml"), true}});
  EXPECT_GT(checked, 0);
}

// KITTI 00 has a notch at (8.25, -5.85) that the grid calls reachable (the start's component of
// cells with room for half the width) but that the car cannot drive into (its footprint and
// turning radius): the map's shut-in check (planner::drop_shut_in) takes its viewpoint out.
TEST(Reachability, Kitti00EveryViewpointTheMapCallsReachableHasADrive) {
  const int checked =
      check_reachability({{"kitti00", real("kitti00/frames0-5_merged_voxel10cm.pcd"),
                           dataset("kitti00.scenario.yaml"), true}});
  if (checked == 0) GTEST_SKIP() << "no ../shared/data/real";
}

// The notch's POI in both modes: not_reachable, listed once, though in drive mode a pass-by
// candidate there would see it too (the candidates get the same check); no POI is listed twice
// or both observed and unobserved.
TEST(Reachability, KittiNotchPoiIsNotReachableOnceInBothModes) {
  if (!have_real()) GTEST_SKIP() << "no ../shared/data/real";
  auto sc = io::read_scenario(std::string(SCANTOUR_SOURCE_DIR) +
                              "/tests/data/kitti00-20pois.scenario.yaml");
  ASSERT_TRUE(sc.ok()) << sc.status().message();
  for (ObserveMode mode : {ObserveMode::kStops, ObserveMode::kDrive}) {
    planner::PlannerOptions o = quick();
    o.observe = mode;
    planner::Planner p(*sc, o);
    auto plan = p.plan(real("kitti00/frames0-5_merged_voxel10cm.pcd"));
    ASSERT_TRUE(plan.ok()) << plan.status().message();
    std::map<std::string, int> listed;
    for (const auto& u : plan->unobserved) ++listed[u.id];
    for (const auto& [id, n] : listed) EXPECT_EQ(n, 1) << to_string(mode) << ": " << id;
    for (const auto& st : plan->stops)
      for (const auto& id : st.observes)
        EXPECT_EQ(listed.count(id), 0u) << to_string(mode) << ": " << id << " observed and not";
    for (const auto& ob : plan->observations)
      EXPECT_EQ(listed.count(ob.poi), 0u) << to_string(mode) << ": " << ob.poi;
    const auto m = by_id(*plan);
    ASSERT_TRUE(m.count("K4")) << to_string(mode);
    EXPECT_EQ(m.at("K4").reason, planner::UnobservedReason::kNotReachable)
        << to_string(mode) << ": " << m.at("K4").message;
    EXPECT_NE(m.at("K4").message.find("cannot drive into"), std::string::npos)
        << m.at("K4").message;
  }
}

// Issue 27, item 4: the cells of the notch's pocket (the shut-in check's exhausted search) are
// in the grid's reachable component, include the notch, and have no drive from the start; the
// map picture's drawing marks them (reachable 2) and no other cell.
TEST(Reachability, KittiPocketCellsHaveNoDriveAndThePictureMarksThem) {
  if (!have_real()) GTEST_SKIP() << "no ../shared/data/real";
  auto sc = io::read_scenario(std::string(SCANTOUR_SOURCE_DIR) +
                              "/tests/data/kitti00-20pois.scenario.yaml");
  ASSERT_TRUE(sc.ok()) << sc.status().message();
  auto job = planner::run_map_job(real("kitti00/frames0-5_merged_voxel10cm.pcd"), *sc, {});
  ASSERT_TRUE(job.ok()) << job.status().message();
  const auto& cells = job->viewpoints->pocket_cells;
  ASSERT_FALSE(cells.empty());
  EXPECT_TRUE(std::is_sorted(cells.begin(), cells.end()));
  const GridGeometry& g = job->grid->geometry();
  const Vec2d o = job->origin.head<2>();
  const auto notch = g.cell_of(8.25 - o.x(), -5.85 - o.y());
  ASSERT_TRUE(notch);
  EXPECT_TRUE(std::binary_search(cells.begin(), cells.end(),
                                 static_cast<std::uint32_t>(g.index(notch->first, notch->second))));
  const Pose2 start{sc->start.x - o.x(), sc->start.y - o.y(), sc->start.yaw};
  const auto sc0 = g.cell_of(start.x, start.y);
  ASSERT_TRUE(sc0);
  const int comp = job->grid->component(sc0->first, sc0->second);
  const planner::PlannerOptions po;
  const motion::HybridAStar astar(*job->grid, sc->vehicle, po.hybrid_astar);
  const std::size_t n = cells.size(), take = std::min<std::size_t>(n, 16);
  for (std::size_t k = 0; k < take; ++k) {
    const std::uint32_t c = cells[k * n / take];
    const int i = static_cast<int>(c % static_cast<std::uint32_t>(g.width));
    const int j = static_cast<int>(c / static_cast<std::uint32_t>(g.width));
    EXPECT_EQ(job->grid->component(i, j), comp) << "cell " << i << ", " << j;
    const Vec2d at(g.x0 + (i + 0.5) * g.resolution, g.y0 + (j + 0.5) * g.resolution);
    const auto arc = astar.plan({start, at, std::nullopt}, StopCondition::after_seconds(30.0));
    EXPECT_NE(arc.status, ArcStatus::kFound)
        << "pocket cell (" << at.x() + o.x() << ", " << at.y() + o.y() << ") has a drive";
  }
  const io::MapDrawing d = io::map_drawing(*job);
  ASSERT_EQ(d.reachable.size(), g.size());
  std::size_t marked = 0;
  for (std::size_t k = 0; k < d.reachable.size(); ++k)
    if (d.reachable[k] == 2) {
      ++marked;
      EXPECT_TRUE(std::binary_search(cells.begin(), cells.end(), static_cast<std::uint32_t>(k)));
    }
  EXPECT_EQ(marked, n);
}

}  // namespace
}  // namespace scantour
