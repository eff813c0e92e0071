// The density layer: the occupancy map (.bt files read, checked and written as OctoMap does,
// free space from rays) and the navigability grid (distance transform, passable floor, keep-out
// zones, the map server's PGM orientation).

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "scantour/cloud/cloud.hpp"
#include "scantour/core/random.hpp"
#include "scantour/density/navigability.hpp"
#include "scantour/density/occupancy_map.hpp"
#include "scantour/io/map_io.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/planner/map_job.hpp"
#include "scantour/synthetic/scenes.hpp"
#include "test_helpers.hpp"
#include "test_scenes.hpp"

namespace scantour {
namespace {

using test::dataset;
using test::have_real;
using test::real;
using test::run_scene;

TEST(BadInput, BtFilesThatAreTruncatedOrLie) {
  if (!have_real()) GTEST_SKIP() << "no ../shared/data/real";
  const std::string good = test::read_bytes(real("fr079-corridor/geb079.bt"));
  ASSERT_TRUE(density::check_bt_bytes(good, "good.bt").ok());
  const auto data = good.find("data\n") + 5;
  struct Case {
    std::string name, bytes, expect;
  };
  std::string wild = good;
  wild.replace(wild.find("size "), std::string("size 532566").size(), "size 99999999999");
  std::string small = good;
  small.replace(small.find("size "), std::string("size 532566").size(), "size 532565");
  std::string deep = good.substr(0, data) + std::string(64, '\xff');
  std::string badres = good;
  badres.replace(badres.find("res "), 8, "res -0.1");
  const std::vector<Case> cases = {
      {"truncated", good.substr(0, good.size() / 2), "truncated"},
      {"header only", good.substr(0, data), "impossible"},
      {"wild count", wild, "impossible"},
      {"off by one", small, "more nodes"},
      {"too deep", deep, ""},
      {"bad resolution", badres, "resolution"},
      {"trailing bytes", good + "xx", "follow"},
      {"no signature", "hello", "signature"},
  };
  test::TempDir tmp;
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const Status s = density::check_bt_bytes(c.bytes, c.name);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.message().find(c.expect), std::string::npos) << s.message();
    test::write_bytes(tmp.file("x.bt"), c.bytes);
    auto m = density::OccupancyMap::read_bt(tmp.file("x.bt"));
    EXPECT_FALSE(m.ok());
  }
}

// A .bt tree of one pruned occupied leaf at `depth` (a chain of inner nodes down to it): it
// stands for 8^(16 - depth) voxels in 2 x depth bytes of stream.
std::string bt_single_leaf(int depth, const std::string& header_extra = "res 0.1\n") {
  std::string s = "# Octomap OcTree binary file\nid OcTree\nsize " + std::to_string(depth + 1) +
                  "\n" + header_extra + "data\n";
  for (int d = 1; d < depth; ++d) s += std::string("\x03\x00", 2);
  return s + std::string("\x02\x00", 2);
}

TEST(BadInput, BtVoxelsAreCountedBeforeTheyAreMadeAndCapped) {
  test::TempDir tmp;
  // Depth 9: 2^21 voxels, within the default budget (4 Mi for a small file).
  test::write_bytes(tmp.file("d9.bt"), bt_single_leaf(9));
  auto ok = density::OccupancyMap::read_bt(tmp.file("d9.bt"));
  ASSERT_TRUE(ok.ok()) << ok.status().message();
  EXPECT_EQ(ok->occupied().size(), std::size_t{1} << 21);
  EXPECT_TRUE(std::is_sorted(ok->occupied().begin(), ok->occupied().end()));
  // The same tree under a user's cap of 1000 voxels: refused, naming the cap.
  auto capped = density::OccupancyMap::read_bt(tmp.file("d9.bt"), {1000});
  ASSERT_FALSE(capped.ok());
  EXPECT_NE(capped.status().message().find("map.max_voxels"), std::string::npos)
      << capped.status().message();
  // Depth 7 (2^27 voxels, 1 GB as keys) and the bare root (2^48): refused by the file-size
  // budget at once, before a voxel is made.
  for (int depth : {0, 1, 7}) {
    SCOPED_TRACE(depth);
    const std::string bytes =
        depth == 0 ? "# Octomap OcTree binary file\nid OcTree\nsize 1\nres 0.1\ndata\n" +
                         std::string(2, '\0')
                   : bt_single_leaf(depth);
    test::write_bytes(tmp.file("deep.bt"), bytes);
    const auto t0 = std::chrono::steady_clock::now();
    auto m = density::OccupancyMap::read_bt(tmp.file("deep.bt"));
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_FALSE(m.ok());
    EXPECT_NE(m.status().message().find("the budget for a file of " + std::to_string(bytes.size()) +
                                        " bytes"),
              std::string::npos)
        << m.status().message();
    EXPECT_NE(m.status().message().find("at depth " + std::to_string(depth) + " of 16"),
              std::string::npos)
        << m.status().message();
    EXPECT_LT(secs, 0.5);
  }
  EXPECT_EQ(density::bt_voxel_budget(100), density::kBtMinVoxels);
  EXPECT_EQ(density::bt_voxel_budget(std::uint64_t{1} << 19), density::kBtVoxelsPerByte << 19);
  // Issue 28: never past the cap, whatever the file's size or the user's map.max_voxels.
  EXPECT_EQ(density::bt_voxel_budget(std::uint64_t{1} << 30), density::kBtMaxVoxels);
  test::write_bytes(tmp.file("d4.bt"), bt_single_leaf(4));
  auto at_cap = density::OccupancyMap::read_bt(tmp.file("d4.bt"), {density::kBtMaxVoxels});
  ASSERT_FALSE(at_cap.ok());
  EXPECT_NE(at_cap.status().message().find("expands to more than 67108864"), std::string::npos)
      << at_cap.status().message();
}

TEST(BadInput, BtHeaderKeysOnceEachAndParsedInFull) {
  struct Case {
    std::string header, expect;
  };
  const std::vector<Case> cases = {
      {"res abc\nres 0.1\n", "res 'abc' is not a number"},  // used to throw from std::stod
      {"res 0.1\nres 0.2\n", "gives 'res' a second time (first at line 4)"},
      {"res 0.1x\n", "res '0.1x' is not a number"},
      {"res 0.1 0.2\n", "'res' takes one value"},
      {"res 0.1\nsize 17\n", "gives 'size' a second time"},
      {"res 0.1\nid OcTree\n", "gives 'id' a second time"},
      {"res nan\n", "not a number"},
      {"res 1e999\n", "not a number"},
      {"", "no 'res' line"},
      {"res 0.1\nresolution 0.1\n", "is not id, size, res, data or a comment"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.header);
    const Status s = density::check_bt_bytes(bt_single_leaf(16, c.header), "h.bt");
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.message().find(c.expect), std::string::npos) << s.message();
  }
  // Comments and blank lines between the keys are fine; the header's resolution is the map's.
  test::TempDir tmp;
  test::write_bytes(tmp.file("ok.bt"), bt_single_leaf(16, "# a comment\n\nres 0.25\n"));
  auto m = density::OccupancyMap::read_bt(tmp.file("ok.bt"));
  ASSERT_TRUE(m.ok()) << m.status().message();
  EXPECT_EQ(m->resolution(), 0.25);
  EXPECT_EQ(m->occupied().size(), 1u);
}

TEST(Navigability, DistanceTransformMatchesBruteForce) {
  Rng rng(9);
  const int w = 37, h = 23;
  std::vector<char> site(static_cast<std::size_t>(w) * h);
  for (auto& s : site) s = rng.uniform() < 0.05;
  const auto d = density::distance_transform(site, w, h);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      double best = INFINITY;
      for (int jj = 0; jj < h; ++jj)
        for (int ii = 0; ii < w; ++ii)
          if (site[static_cast<std::size_t>(jj) * w + ii])
            best = std::min(best, std::hypot(ii - i, jj - j));
      ASSERT_NEAR(d[static_cast<std::size_t>(j) * w + i], best, 1e-4) << i << "," << j;
    }
}

TEST(Navigability, SyntheticFloorIsPassableAndWallsAreNot) {
  const auto scene = synthetic::cross_room();
  const auto job = run_scene(scene);
  const auto& g = *job.grid;
  const GridGeometry& geo = g.geometry();
  std::size_t checked = 0, wrong = 0;
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i) {
      const Vec2d c = geo.center(i, j) + job.origin.head<2>();
      double clear = INFINITY;  // analytic clearance to solids and the room's walls
      clear = std::min({clear, c.x() - scene.interior.min.x(), scene.interior.max.x() - c.x(),
                        c.y() - scene.interior.min.y(), scene.interior.max.y() - c.y()});
      for (const auto& s : scene.solids) {
        const double dx = std::max({s.box.min.x() - c.x(), 0.0, c.x() - s.box.max.x()});
        const double dy = std::max({s.box.min.y() - c.y(), 0.0, c.y() - s.box.max.y()});
        clear = std::min(clear, std::hypot(dx, dy));
      }
      // Passable means a 0.8 m wide vehicle fits: clearance 0.4 m. Voxel edges and noise blur
      // the walls by a cell either way.
      if (clear > 0.25 && clear < 0.6) continue;
      ++checked;
      const bool passable = g.passable(i, j);
      if (passable != (clear >= 0.6) && wrong < 10)
        ADD_FAILURE() << "cell " << i << "," << j << " at " << c.transpose() << " clear " << clear
                      << " state " << static_cast<int>(g.state(i, j)) << " ground "
                      << g.ground(i, j);
      wrong += passable != (clear >= 0.6);
    }
  EXPECT_GT(checked, 20000u);
  EXPECT_LT(static_cast<double>(wrong) / static_cast<double>(checked), 0.001)
      << wrong << " of " << checked;
  // The start's component holds the whole room: every POI's surroundings are reachable.
  const auto sc = geo.cell_of(0.0, -8.5);
  ASSERT_TRUE(sc);
  const int comp = g.component(sc->first, sc->second);
  ASSERT_GE(comp, 0);
  for (const auto& v : job.viewpoints->viewpoints) EXPECT_EQ(g.component(v.cell_i, v.cell_j), comp);
}

TEST(Navigability, KeepOutZoneBlocksCellsAndSplitsTheRoom) {
  auto sc = io::read_scenario(dataset("cross-room.scenario.yaml"));
  ASSERT_TRUE(sc.ok());
  Scenario s = *sc;
  // A band across the whole room north of the start screen: the start is cut off from the POIs.
  s.zones.push_back(
      {"band", 0.0, {Vec2d(-9, -6.0), Vec2d(9, -6.0), Vec2d(9, -5.5), Vec2d(-9, -5.5)}});
  auto job = planner::run_map_job(dataset("cross-room.ply"), s, {});
  ASSERT_TRUE(job.ok()) << job.status().message();
  const auto cell = job->grid->geometry().cell_of(3.0, -5.75);
  ASSERT_TRUE(cell);
  EXPECT_EQ(job->grid->state(cell->first, cell->second), density::Traversability::kObstacle);
  EXPECT_EQ(job->grid->utility(cell->first, cell->second), 0.0f);
  ASSERT_EQ(job->viewpoints->unobserved.size(), 4u);
  for (const auto& u : job->viewpoints->unobserved)
    EXPECT_EQ(u.reason, visibility::Unobservable::kNotReachable) << visibility::to_string(u.reason);
}

TEST(Navigability, MapServerPgmOrientation) {
  GridGeometry geo;
  geo.width = 3;
  geo.height = 2;
  geo.resolution = 0.5;
  geo.x0 = 1.0;
  geo.y0 = 2.0;
  // Row 0 (south): free, obstacle, unknown; row 1 (north): all free.
  using C = io::CellClass;
  const std::vector<C> cells = {C::kFree,      C::kObstacle, C::kUnknown,
                                C::kStandable, C::kFree,     C::kFree};
  const std::string pgm = io::encode_pgm(geo, cells);
  const std::string body = pgm.substr(pgm.size() - 6);
  // The image's first row is the northern one.
  EXPECT_EQ(body, std::string("\xfe\xfe\xfe\xfe\x00\xcd", 6));
  const std::string yaml = io::encode_map_yaml("m.pgm", geo, Vec3d(100, 200, 0));
  EXPECT_NE(yaml.find("origin: [101.0, 202.0, 0.0]"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("resolution: 0.5"), std::string::npos);
}

TEST(Occupancy, RayInsertionRecordsFreeSpace) {
  // A wall at x = 5 seen from the origin: the space between is free, behind it unknown.
  std::vector<Vec3f> pts;
  for (int j = -10; j <= 10; ++j)
    for (int k = 0; k <= 10; ++k)
      pts.emplace_back(5.05f, 0.1f * static_cast<float>(j), 0.1f * static_cast<float>(k));
  auto m = density::OccupancyMap::from_rays(pts, Vec3f(0, 0, 0.5f), 0.1);
  ASSERT_TRUE(m.ok()) << m.status().message();
  EXPECT_TRUE(m->knows_free_space());
  EXPECT_EQ(m->query(Vec3d(2.5, 0.0, 0.5)), density::OccupancyMap::Cell::kFree);
  EXPECT_EQ(m->query(Vec3d(5.05, 0.0, 0.5)), density::OccupancyMap::Cell::kOccupied);
  EXPECT_EQ(m->query(Vec3d(7.0, 0.0, 0.5)), density::OccupancyMap::Cell::kUnknown);
  auto o = density::OccupancyMap::from_points(pts, 0.1);
  ASSERT_TRUE(o.ok());
  EXPECT_FALSE(o->knows_free_space());
  EXPECT_EQ(o->query(Vec3d(2.5, 0.0, 0.5)), density::OccupancyMap::Cell::kUnknown);
  // The same occupied voxels either way, and a .bt round trip keeps them.
  EXPECT_EQ(m->occupied(), o->occupied());
  test::TempDir tmp;
  test::write_bytes(tmp.file("o.bt"), o->to_bt());
  auto back = density::OccupancyMap::read_bt(tmp.file("o.bt"));
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->occupied(), o->occupied());
  // The .bt written without the OctoMap tree is the one OctoMap writes for the tree it reads
  // back, and its node count is that of the tree OctoMap builds from the points.
  EXPECT_TRUE(back->to_bt() == o->to_bt());
  const std::string bt = o->to_bt();
  const auto at = bt.find("\nsize ") + 6;
  EXPECT_EQ(std::stoull(bt.substr(at, bt.find('\n', at) - at)), o->num_octree_nodes());
}

TEST(OccupancyMap, BtWrittenFromVoxelsIsOctoMapsOwnOnAScene) {
  auto c = cloud::load_cloud(dataset("nine-rooms.ply"));
  ASSERT_TRUE(c.ok()) << c.status().message();
  auto m = density::OccupancyMap::from_points(c->points, 0.2);
  ASSERT_TRUE(m.ok());
  const std::string bt = m->to_bt();
  test::TempDir tmp;
  test::write_bytes(tmp.file("n.bt"), bt);
  auto back = density::OccupancyMap::read_bt(tmp.file("n.bt"));
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->occupied(), m->occupied());
  EXPECT_TRUE(back->to_bt() == bt) << "the .bt differs from what OctoMap writes for its tree";
  EXPECT_EQ(back->num_octree_nodes(), m->num_octree_nodes());
}

}  // namespace
}  // namespace scantour
