// Tiles of a larger scan (planner/tile.hpp, `scantour tile`): a district cut into four tiles
// gives, in each tile's trusted zone, the untiled run's grid cells and, for each POI the tile
// owns, the untiled run's visibility row; every POI is owned once; a halo thinner than the
// formula's breaks it (so the comparison can fail); the tile folder is the same bytes when run
// again, and a rerun reads every stage back.

#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "scantour/io/files.hpp"
#include "scantour/planner/tile.hpp"
#include "scantour/synthetic/district.hpp"
#include "test_helpers.hpp"

namespace scantour::planner {
namespace {

struct District {
  std::string scan;
  Scenario scenario;
  double xmid = 0.0, ymid = 0.0;
};

/// A 3 x 3-block district with a 15 m sensor (halos of about 50 m), as a PLY file.
District district(const test::TempDir& tmp) {
  synthetic::DistrictParams p;
  p.blocks = 3;
  p.pois = 80;
  p.seed = 5;
  auto d = synthetic::make_district(p);
  EXPECT_TRUE(d.ok()) << d.status().message();
  District out{tmp.file("district.ply"), d->scenario};
  out.scenario.sensor.max_range = 15.0;
  test::write_bytes(out.scan, io::encode_ply_binary(synthetic::sample_district(*d), "district"));
  out.xmid = 0.5 * (d->extent.min.x() + d->extent.max.x());
  out.ymid = 0.5 * (d->extent.min.y() + d->extent.max.y());
  return out;
}

TileOptions box(double x0, double y0, double x1, double y1, double halo = -1.0) {
  TileOptions t;
  t.xmin = x0;
  t.ymin = y0;
  t.xmax = x1;
  t.ymax = y1;
  t.halo = halo;
  return t;
}

/// The four quarters of the plane around (xmid, ymid).
std::vector<TileOptions> quarters(const District& d, double halo = -1.0) {
  const double f = 1e4;
  return {box(-f, -f, d.xmid, d.ymid, halo), box(d.xmid, -f, f, d.ymid, halo),
          box(-f, d.ymid, d.xmid, f, halo), box(d.xmid, d.ymid, f, f, halo)};
}

using Cell = std::pair<std::int64_t, std::int64_t>;

/// A POI's visibility row: the global cells and kinds of the viewpoints that see it, by id.
std::map<std::string, std::set<std::pair<Cell, int>>> rows(const TileResult& r,
                                                           const Scenario& sc) {
  std::map<std::string, std::set<std::pair<Cell, int>>> out;
  const double res = r.job.map->resolution();
  for (const auto& v : r.job.viewpoints->viewpoints)
    for (PoiId q : v.sees)
      out[sc.pois[r.pois[q.index()].index].id].insert(
          {global_cell(v.sensor.head<2>(), res), static_cast<int>(v.kind)});
  return out;
}

/// The owned POIs whose rows differ from the untiled run's (and, counted in `owners`, how
/// many tiles own each POI).
std::size_t row_differences(const TileResult& tile, const TileResult& all, const Scenario& sc,
                            std::map<std::string, int>& owners) {
  const auto mine = rows(tile, sc), theirs = rows(all, sc);
  std::size_t bad = 0;
  for (const TilePoi& p : tile.pois) {
    if (!p.owned) continue;
    const std::string& id = sc.pois[p.index].id;
    ++owners[id];
    const auto a = mine.find(id), b = theirs.find(id);
    const bool same =
        (a == mine.end()) == (b == theirs.end()) && (a == mine.end() || a->second == b->second);
    bad += same ? 0 : 1;
  }
  return bad;
}

/// The cells of `all` whose centres lie in `zone` (core grown by `grow`), compared with the
/// tile's cells of the same global index: state, ground, clearance, utility, passability and
/// standing. Returns the number that differ; `compared` counts them all.
std::size_t cell_differences(const TileResult& tile, const TileResult& all, const TileOptions& t,
                             double grow, std::size_t& compared) {
  const auto& ga = *all.job.grid;
  const auto& gt = *tile.job.grid;
  const GridGeometry& a = ga.geometry();
  const GridGeometry& b = gt.geometry();
  const Vec3d& o = all.job.origin;
  const long di = std::lround((a.x0 - b.x0) / a.resolution);
  const long dj = std::lround((a.y0 - b.y0) / a.resolution);
  std::size_t bad = 0;
  for (int j = 0; j < a.height; ++j)
    for (int i = 0; i < a.width; ++i) {
      const Vec2d c = a.center(i, j) + o.head<2>();
      if (c.x() < t.xmin - grow || c.x() >= t.xmax + grow || c.y() < t.ymin - grow ||
          c.y() >= t.ymax + grow)
        continue;
      ++compared;
      const int ti = i + static_cast<int>(di), tj = j + static_cast<int>(dj);
      if (!b.contains(ti, tj)) {
        bad += ga.state(i, j) != density::Traversability::kUnknown;
        continue;
      }
      const float g1 = ga.ground(i, j), g2 = gt.ground(ti, tj);
      const bool same =
          ga.state(i, j) == gt.state(ti, tj) && (g1 == g2 || (std::isnan(g1) && std::isnan(g2))) &&
          ga.clearance(i, j) == gt.clearance(ti, tj) && ga.utility(i, j) == gt.utility(ti, tj) &&
          ga.passable(i, j) == gt.passable(ti, tj) && ga.standable(i, j) == gt.standable(ti, tj);
      bad += same ? 0 : 1;
    }
  return bad;
}

TEST(Tiles, FourTilesGiveTheUntiledCellsAndRowsInTheirTrustedZones) {
  test::TempDir tmp;
  const District d = district(tmp);
  PlannerOptions po;
  auto all = run_tile(d.scan, d.scenario, po, box(-1e4, -1e4, 1e4, 1e4, 0.0), tmp.file("all"));
  ASSERT_TRUE(all.ok()) << all.status().message();
  ASSERT_GT(all->job.viewpoints->viewpoints.size(), 50u);
  std::map<std::string, int> owners;
  int t = 0;
  for (const TileOptions& q : quarters(d)) {
    SCOPED_TRACE("tile " + std::to_string(t));
    auto tile = run_tile(d.scan, d.scenario, po, q, tmp.file("tile" + std::to_string(t++)));
    ASSERT_TRUE(tile.ok()) << tile.status().message();
    EXPECT_NEAR(tile->halo, default_halo(d.scenario, d.scenario.sensor.max_range), 1e-12);
    EXPECT_LT(tile->job.grid->geometry().size(), all->job.grid->geometry().size() * 3 / 4);
    EXPECT_EQ(row_differences(*tile, *all, d.scenario, owners), 0u);
    // The trusted zone of the grid: the core grown by half the halo.
    std::size_t compared = 0;
    EXPECT_EQ(cell_differences(*tile, *all, q, 0.5 * tile->halo, compared), 0u);
    EXPECT_GT(compared, all->job.grid->geometry().size() / 4);
  }
  EXPECT_EQ(owners.size(), d.scenario.pois.size());
  for (const auto& [id, n] : owners) EXPECT_EQ(n, 1) << id << " owned by " << n << " tiles";
}

TEST(Tiles, AHaloThinnerThanTheFormulaChangesRows) {
  test::TempDir tmp;
  const District d = district(tmp);
  PlannerOptions po;
  auto all = run_tile(d.scan, d.scenario, po, box(-1e4, -1e4, 1e4, 1e4, 0.0), tmp.file("all"));
  ASSERT_TRUE(all.ok()) << all.status().message();
  std::map<std::string, int> owners;
  std::size_t bad = 0, bad_cells = 0, compared = 0;
  int t = 0;
  for (const TileOptions& q : quarters(d, 8.0)) {
    auto tile = run_tile(d.scan, d.scenario, po, q, tmp.file("thin" + std::to_string(t++)));
    ASSERT_TRUE(tile.ok()) << tile.status().message();
    bad += row_differences(*tile, *all, d.scenario, owners);
    // Out to the tile's edge, the edge's effects show (clearance, standing room).
    bad_cells += cell_differences(*tile, *all, q, tile->halo, compared);
  }
  EXPECT_GT(bad, 0u) << "an 8 m halo should cut some POIs' seers off";
  EXPECT_GT(bad_cells, 0u) << "cells at a tile's edge should differ";
}

TEST(Tiles, ATileRunAgainIsTheSameBytesAndReadsEveryStageBack) {
  test::TempDir tmp;
  const District d = district(tmp);
  PlannerOptions po;
  const TileOptions q = quarters(d)[3];
  auto a = run_tile(d.scan, d.scenario, po, q, tmp.file("t"));
  ASSERT_TRUE(a.ok()) << a.status().message();
  const std::string json = test::read_bytes(tmp.file("t/tile.json"));
  const std::string grid = test::read_bytes(tmp.file("t/map/navigability.grid"));
  const std::string arcs = test::read_bytes(tmp.file("t/arcs/arcs.bin"));
  auto b = run_tile(d.scan, d.scenario, po, q, tmp.file("t"));
  ASSERT_TRUE(b.ok()) << b.status().message();
  for (const auto& s : b->stages) EXPECT_TRUE(s.reused) << s.stage;
  EXPECT_EQ(test::read_bytes(tmp.file("t/tile.json")), json);
  auto c = run_tile(d.scan, d.scenario, po, q, tmp.file("u"));  // a fresh folder
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(test::read_bytes(tmp.file("u/tile.json")), json);
  EXPECT_EQ(test::read_bytes(tmp.file("u/map/navigability.grid")), grid);
  EXPECT_EQ(test::read_bytes(tmp.file("u/arcs/arcs.bin")), arcs);
  // Bad bounds are refused by name.
  auto bad = run_tile(d.scan, d.scenario, po, box(10, 10, 5, 20), tmp.file("v"));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("xmin < xmax"), std::string::npos);
}

}  // namespace
}  // namespace scantour::planner

namespace scantour::planner {
namespace {

/// Every file of a plan folder but timings.json, by name.
std::map<std::string, std::string> folder(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().filename() != "timings.json")
      out[e.path().filename().string()] = test::read_bytes(e.path().string());
  return out;
}

/// As a user runs them: `plan --artefacts`, then `plan --from` in another process: the same
/// files, plan.svg included; then `tile` and its usage errors.
TEST(StagesCli, PlanFromStoredStagesWritesTheSameFilesAndTileRefusesBadBounds) {
  test::TempDir tmp;
  const std::string scan = test::dataset("nine-rooms.ply");
  const std::string sc = test::dataset("nine-rooms.scenario.yaml");
  auto a = test::run_cli("plan " + scan + " --scenario " + sc + " -o " + tmp.file("a") +
                             " --artefacts " + tmp.file("store") + " --observe drive -q",
                         tmp);
  ASSERT_EQ(a.code, 0) << a.err;
  auto b = test::run_cli(
      "plan --from " + tmp.file("store") + " -o " + tmp.file("b") + " --observe drive -q", tmp);
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(folder(tmp.file("a")), folder(tmp.file("b")));
  EXPECT_TRUE(std::filesystem::exists(tmp.file("store/scenario.yaml")));
  // Neither a scan nor --from; both; --from with --artefacts: usage errors (exit 2).
  EXPECT_EQ(test::run_cli("plan -o " + tmp.file("c"), tmp).code, 2);
  auto both =
      test::run_cli("plan " + scan + " --from " + tmp.file("store") + " -o " + tmp.file("c"), tmp);
  EXPECT_EQ(both.code, 2);
  EXPECT_NE(both.err.find("not both"), std::string::npos) << both.err;
  auto tile = test::run_cli("tile " + scan + " --scenario " + sc +
                                " --bounds 0,0,22.5,45 --halo 20 -o " + tmp.file("t") + " --json",
                            tmp);
  ASSERT_EQ(tile.code, 0) << tile.err;
  EXPECT_NE(tile.out.find("\"owned\""), std::string::npos) << tile.out;
  EXPECT_TRUE(std::filesystem::exists(tmp.file("t/tile.json")));
  auto inverted = test::run_cli(
      "tile " + scan + " --scenario " + sc + " --bounds 30,0,10,45 -o " + tmp.file("u"), tmp);
  EXPECT_EQ(inverted.code, 2);
  EXPECT_NE(inverted.err.find("xmin < xmax"), std::string::npos) << inverted.err;
  EXPECT_FALSE(std::filesystem::exists(tmp.file("u")));
  auto voxel = test::run_cli(
      "tile " + scan + " --scenario " + sc + " --bounds 0,0,10,10 --voxel 0.2 -o " + tmp.file("w"),
      tmp);
  EXPECT_EQ(voxel.code, 1);
  EXPECT_NE(voxel.err.find("voxel"), std::string::npos) << voxel.err;
}

}  // namespace
}  // namespace scantour::planner

namespace scantour::planner {
namespace {

/// Ctrl-C during the tour's refinement: `scantour plan` writes the best plan so far (its
/// tour_status "cancelled") and exits 130.
TEST(StagesCli, CtrlCDuringTheTourWritesTheBestPlanAndExits130) {
  test::TempDir tmp;
  auto d = test::run_cli("dataset district --blocks 2 --pois 40 --seed 5 -o " + tmp.file("d"), tmp);
  ASSERT_EQ(d.code, 0) << d.err;
  const std::string err = tmp.file("stderr.txt");
  setenv("SCANTOUR_PROGRESS", "frames", 1);  // the frames, with the search's detail
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::freopen(err.c_str(), "w", stderr);
    std::freopen("/dev/null", "w", stdout);
    execl(SCANTOUR_CLI, SCANTOUR_CLI, "plan", tmp.file("d/district.ply").c_str(), "--scenario",
          tmp.file("d/district.scenario.yaml").c_str(), "-o", tmp.file("p").c_str(), "--time-limit",
          "300", static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait for the refinement's first tour on real arcs ("real arcs, best C" with C > 0).
  bool refining = false;
  for (int k = 0; k < 6000 && !refining; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const std::string text = test::read_bytes(err);
    const auto at = text.rfind("real arcs, best ");
    refining = at != std::string::npos && text.compare(at, 19, "real arcs, best 0.0") != 0;
    int st = 0;
    if (waitpid(pid, &st, WNOHANG) == pid) FAIL() << "the plan ended before the refinement";
  }
  ASSERT_TRUE(refining) << test::read_bytes(err);
  kill(pid, SIGINT);
  int st = 0;
  ASSERT_EQ(waitpid(pid, &st, 0), pid);
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 130) << test::read_bytes(err);
  const auto plan = nlohmann::json::parse(test::read_bytes(tmp.file("p/plan.json")));
  EXPECT_EQ(plan["tour_status"], "cancelled");
  EXPECT_FALSE(plan["stops"].empty());
  EXPECT_TRUE(std::filesystem::exists(tmp.file("p/plan.png")));
}

}  // namespace
}  // namespace scantour::planner
