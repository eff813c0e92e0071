// scantour::Planner end to end on the synthetic scenes, checked independently of the planner's
// own code: the drive against the grid cells under the footprint, the observations against the
// analytic walls, and reproducibility.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <set>

#include "scantour/io/scenario_io.hpp"
#include "scantour/planner/planner.hpp"
#include "scantour/synthetic/scenes.hpp"
#include "test_helpers.hpp"

namespace scantour {
namespace {

std::string ds(const std::string& f) {
  return std::string(SCANTOUR_SOURCE_DIR) + "/datasets/" + f;
}

bool footprint_free(const density::NavigabilityGrid& g, const VehicleParams& v, const PathPose& p) {
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  for (double a = -v.length / 2; a <= v.length / 2 + 1e-9; a += 0.05)
    for (double b = -v.width / 2; b <= v.width / 2 + 1e-9; b += 0.05) {
      const auto cell = g.geometry().cell_of(p.x + a * c - b * s, p.y + a * s + b * c);
      if (!cell || g.state(cell->first, cell->second) != density::Traversability::kFree)
        return false;
    }
  return true;
}

TEST(Plan, NineRoomsDriveIsDrivableAndObservationsAreReal) {
  const auto scene = synthetic::nine_rooms();
  auto sc = io::read_scenario(ds("nine-rooms.scenario.yaml"));
  ASSERT_TRUE(sc.ok());
  test::TempDir tmp;
  for (int threads : {2}) {
    PlannerOptions po;
    po.threads = threads;
    Planner planner(*sc, po);
    auto plan = planner.plan(ds("nine-rooms.ply"));
    ASSERT_TRUE(plan.ok()) << plan.status().message();
    ASSERT_TRUE(plan->complete());
    EXPECT_GE(plan->stops.size(), 5u);
    EXPECT_LT(plan->length, 170.0);
    EXPECT_LT(plan->arcs_planned, 1000u);
    // Every pose of the drive: the footprint on free cells (sampled every 5 cm).
    for (std::size_t i = 0; i < plan->drive.size(); ++i)
      ASSERT_TRUE(footprint_free(*planner.job()->grid, sc->vehicle, plan->drive[i]))
          << "pose " << i;
    // It starts at the start and comes back.
    EXPECT_NEAR(plan->drive.front().x, sc->start.x, 1e-6);
    EXPECT_NEAR(plan->drive.back().x, sc->start.x, 1e-6);
    EXPECT_NEAR(plan->drive.back().y, sc->start.y, 1e-6);
    // Every POI observed, each from a stop that really sees it (analytic walls, range).
    std::set<std::string> observed;
    for (const auto& stop : plan->stops)
      for (const auto& id : stop.observes) {
        observed.insert(id);
        const auto it = std::find_if(sc->pois.begin(), sc->pois.end(),
                                     [&](const Poi& p) { return p.id == id; });
        ASSERT_NE(it, sc->pois.end());
        EXPECT_LE((it->position - stop.sensor).norm(), sc->sensor.max_range);
        EXPECT_FALSE(synthetic::segment_blocked_marched(scene, stop.sensor, it->position)) << id;
      }
    EXPECT_EQ(observed.size(), sc->pois.size());
    const std::string dir = tmp.file("lib");
    ASSERT_TRUE(write_plan(*plan, *planner.job(), dir, io::Overwrite::kNo).ok());
    EXPECT_NE(test::read_bytes(dir + "/plan.svg").find("<svg"), std::string::npos);
  }
}

TEST(Plan, OutputsAreByteIdenticalWithOneOrTwoThreads) {
  // Two processes, as a user runs them (cairo numbers SVG ids per process).
  test::TempDir tmp;
  for (int threads : {1, 2}) {
    const std::string cmd = std::string(SCANTOUR_CLI) + " -q plan " + ds("nine-rooms.ply") +
                            " --scenario " + ds("nine-rooms.scenario.yaml") + " --threads " +
                            std::to_string(threads) + " -o " +
                            tmp.file("t" + std::to_string(threads)) + " 2>" + tmp.file("e.txt");
    ASSERT_EQ(std::system(cmd.c_str()), 0) << test::read_bytes(tmp.file("e.txt"));
  }
  for (const char* f : {"plan.json", "waypoints.csv", "route.geojson", "plan.png", "plan.svg"}) {
    const std::string a = test::read_bytes(tmp.file("t1/") + f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == test::read_bytes(tmp.file("t2/") + f))
        << f << " differs between 1 and 2 threads";
  }
}

TEST(Plan, UnreachablePoiGivesExit3AndTheRestIsPlanned) {
  test::TempDir tmp;
  std::string sc = test::read_bytes(ds("cross-room.scenario.yaml"));
  sc += "  - {id: outside, x: 8.6, y: 0.0, z: 1.0}\n";  // behind the east wall
  test::write_bytes(tmp.file("s.yaml"), sc);
  const std::string cmd = std::string(SCANTOUR_CLI) + " plan " + ds("cross-room.ply") +
                          " --scenario " + tmp.file("s.yaml") + " -o " + tmp.file("out") + " >" +
                          tmp.file("o.txt") + " 2>" + tmp.file("e.txt");
  const int st = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 3) << test::read_bytes(tmp.file("e.txt"));
  const std::string out = test::read_bytes(tmp.file("o.txt"));
  EXPECT_NE(out.find("unobserved outside"), std::string::npos) << out;
  const std::string plan = test::read_bytes(tmp.file("out/plan.json"));
  EXPECT_NE(plan.find("\"partial\""), std::string::npos);
  EXPECT_NE(plan.find("A4"), std::string::npos);  // the other POIs are planned
}

TEST(Plan, OptionsAreValidated) {
  PlannerOptions po;
  po.threads = 0;
  EXPECT_FALSE(po.validate().ok());
  po = {};
  po.arc_seconds = -1;
  EXPECT_NE(po.validate().message().find("arc_seconds"), std::string::npos);
}

}  // namespace
}  // namespace scantour
