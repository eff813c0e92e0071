// The synthetic city district: its layout against the description (sizes, alleys, cars,
// POIs in front of street-facing facades), its determinism, what the map stage makes of a small
// one, and the command line.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <set>
#include <unordered_set>

#include "scantour/density/navigability.hpp"
#include "scantour/density/occupancy_map.hpp"
#include "scantour/io/files.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/synthetic/district.hpp"
#include "scantour/visibility/occlusion.hpp"
#include "scantour/visibility/viewpoints.hpp"
#include "test_helpers.hpp"

namespace scantour::synthetic {
namespace {

DistrictParams params(int blocks, int pois, std::uint64_t seed) {
  DistrictParams p;
  p.blocks = blocks;
  p.pois = pois;
  p.seed = seed;
  return p;
}

District make(int blocks, int pois, std::uint64_t seed) {
  auto d = make_district(params(blocks, pois, seed));
  EXPECT_TRUE(d.ok()) << d.status().message();
  return std::move(d).value();
}

bool overlap_xy(const Box3d& a, const Box3d& b, double eps) {
  return a.min.x() < b.max.x() - eps && b.min.x() < a.max.x() - eps &&
         a.min.y() < b.max.y() - eps && b.min.y() < a.max.y() - eps;
}

TEST(District, SameSeedGivesTheSameBytesAnotherSeedOthers) {
  const District a = make(2, 30, 7), b = make(2, 30, 7), c = make(2, 30, 8);
  const auto pa = sample_district(a), pb = sample_district(b), pc = sample_district(c);
  ASSERT_GT(pa.size(), 100000u);
  EXPECT_TRUE(io::encode_ply_binary(pa, "x") == io::encode_ply_binary(pb, "x"));
  EXPECT_EQ(io::format_scenario(a.scenario, "x"), io::format_scenario(b.scenario, "x"));
  EXPECT_FALSE(io::encode_ply_binary(pa, "x") == io::encode_ply_binary(pc, "x"));
  EXPECT_NE(io::format_scenario(a.scenario, "x"), io::format_scenario(c.scenario, "x"));
}

TEST(District, HasTheBlocksAndPoisAskedFor) {
  for (auto [n, k] : {std::pair{1, 1}, std::pair{2, 30}, std::pair{3, 7}, std::pair{5, 400}}) {
    const District d = make(n, k, 3);
    ASSERT_EQ(d.blocks.size(), static_cast<std::size_t>(n * n)) << n;
    std::set<std::pair<int, int>> cells;
    for (const Block& b : d.blocks) cells.insert({b.bx, b.by});
    EXPECT_EQ(cells.size(), static_cast<std::size_t>(n * n));
    ASSERT_EQ(d.scenario.pois.size(), static_cast<std::size_t>(k));
    ASSERT_EQ(d.poi_facade.size(), static_cast<std::size_t>(k));
    std::set<std::string> ids;
    for (const Poi& p : d.scenario.pois) ids.insert(p.id);
    EXPECT_EQ(ids.size(), static_cast<std::size_t>(k)) << "POI ids repeat";
    ASSERT_EQ(d.street_x0.size(), static_cast<std::size_t>(n + 1));
    for (std::size_t s = 0; s <= static_cast<std::size_t>(n); ++s) {
      EXPECT_GE(d.street_x1[s] - d.street_x0[s], d.params.street_min - 1e-9);
      EXPECT_LE(d.street_x1[s] - d.street_x0[s], d.params.street_max + 1e-9);
      EXPECT_GE(d.street_y1[s] - d.street_y0[s], d.params.street_min - 1e-9);
    }
    EXPECT_TRUE(d.scenario.validate().ok());
  }
  // 10 x 10 blocks make about a square kilometre (layout only: no points here).
  const District big = make(10, 1000, 1);
  EXPECT_GT(big.extent.size().x(), 850.0);
  EXPECT_LT(big.extent.size().x(), 1150.0);
  EXPECT_GT(big.extent.size().y(), 850.0);
  EXPECT_LT(big.extent.size().y(), 1150.0);
}

TEST(District, PoisStandInFrontOfStreetFacingFacadesAndOutsideSolids) {
  const District d = make(2, 30, 11);
  std::set<int> blocks_with_poi;
  for (std::size_t k = 0; k < d.scenario.pois.size(); ++k) {
    const Vec3d& q = d.scenario.pois[k].position;
    const Facade& f = d.facades[static_cast<std::size_t>(d.poi_facade[k])];
    ASSERT_GE(f.footprint, 0) << "POI on a facade outside the district";
    blocks_with_poi.insert(d.footprints[static_cast<std::size_t>(f.footprint)].block);
    const Wall& w = f.wall;
    const int a = w.axis, u = 1 - w.axis;
    // In front of the facade by the offset (coordinates are rounded to millimetres).
    EXPECT_NEAR((q[a] - w.plane) * w.normal, d.params.poi_offset, 1.5e-3) << k;
    EXPECT_GE(q[u], w.u0 - 1e-3);
    EXPECT_LE(q[u], w.u1 + 1e-3);
    EXPECT_GE(q.z(), d.params.poi_z_min - 1e-3);
    EXPECT_LE(q.z(), std::min(d.params.poi_z_max, w.z1) + 1e-3);
    EXPECT_FALSE(inside_solid(d, q)) << d.scenario.pois[k].id;
    // The facade faces a street or an alley: open ground in front of it, inside the district.
    const Vec3d ahead = w.at(q[u], 0.5, 2.0);
    EXPECT_FALSE(in_footprint(d, ahead.x(), ahead.y())) << d.scenario.pois[k].id;
    EXPECT_TRUE(d.extent.contains(Vec3d(ahead.x(), ahead.y(), 0.0)));
  }
  // Spread over the district: every block has some.
  EXPECT_EQ(blocks_with_poi.size(), d.blocks.size());
}

TEST(District, SomeBlocksAreSplitByAlleysNarrowerThan8m) {
  for (std::uint64_t seed : {1, 2, 3, 4}) {
    const District d = make(2, 10, seed);
    int alleys = 0;
    for (const Block& b : d.blocks) {
      if (!b.has_alley) continue;
      ++alleys;
      const int across = b.alley_axis == 0 ? 0 : 1;
      const double width = b.alley.max[across] - b.alley.min[across];
      EXPECT_LT(width, 8.0);
      EXPECT_GE(width, d.params.alley_min - 1e-9);
      // It runs through the block from street to street.
      EXPECT_DOUBLE_EQ(b.alley.min[1 - across], b.box.min[1 - across]);
      EXPECT_DOUBLE_EQ(b.alley.max[1 - across], b.box.max[1 - across]);
      EXPECT_FALSE(in_footprint(d, b.alley.min.x() + 1.0, b.alley.min.y() + 1.0));
    }
    EXPECT_GE(alleys, 1) << "seed " << seed;
  }
}

TEST(District, ParkedCarsStandInParkingLanesAlongTheKerbs) {
  const District d = make(3, 10, 5);
  ASSERT_GT(d.cars.size(), 20u);
  for (const ParkedCar& c : d.cars) {
    const Vec3d s = c.box.size();
    EXPECT_NEAR(std::max(s.x(), s.y()), 4.5, 0.31);
    EXPECT_NEAR(std::min(s.x(), s.y()), 1.8, 0.051);
    EXPECT_NEAR(s.z(), 1.5, 0.101);
    for (const Box3d& w : d.sidewalks) EXPECT_FALSE(overlap_xy(c.box, w, 1e-9));
    for (const Footprint& f : d.footprints) EXPECT_FALSE(overlap_xy(c.box, f.box, 1e-9));
    for (const Block& b : d.blocks) {
      if (b.has_alley) {
        EXPECT_FALSE(overlap_xy(c.box, b.alley, 1e-9));
      }
    }
    // Within 2 m of a kerb: the carriageway's middle stays free.
    const int across = s.x() > s.y() ? 1 : 0;  // a car along x stands across y from its kerb
    const auto& s0 = across == 1 ? d.street_y0 : d.street_x0;
    const auto& s1 = across == 1 ? d.street_y1 : d.street_x1;
    const auto& sw = across == 1 ? d.sidewalk_y : d.sidewalk_x;
    bool in_lane = false;
    for (std::size_t t = 0; t < s0.size(); ++t) {
      const double lo = s0[t] + sw[t], hi = s1[t] - sw[t];
      in_lane = in_lane || (c.box.min[across] >= lo - 1e-9 && c.box.max[across] <= lo + 2.0) ||
                (c.box.max[across] <= hi + 1e-9 && c.box.min[across] >= hi - 2.0);
    }
    EXPECT_TRUE(in_lane) << "a car stands in the carriageway's middle";
  }
  EXPECT_GT(d.posts.size(), 20u);
}

TEST(District, SamplesCoverTheVisibleSurfacesOnly) {
  const District d = make(1, 5, 9);
  const auto pts = sample_district(d);
  const double r = d.params.resolution, tol = 3 * d.params.noise_sigma + 1e-4;
  auto key = [r](const Vec3d& p) {
    const auto i = static_cast<std::int64_t>(std::floor(p.x() / r));
    const auto j = static_cast<std::int64_t>(std::floor(p.y() / r));
    const auto k = static_cast<std::int64_t>(std::floor(p.z() / r));
    return static_cast<std::uint64_t>((i << 42) ^ (j << 21) ^ (k + 1024));
  };
  std::unordered_set<std::uint64_t> voxels;
  for (const Vec3f& p : pts) voxels.insert(key(p.cast<double>()));
  // Every voxel on every facade holds a point (the one on the plane or its neighbour along the
  // normal, which noise may have reached instead). Probes stay a voxel edge inside the facade
  // segment: a voxel that meets a segment's edge in a sliver narrower than two strata may hold
  // no point of that segment.
  std::size_t probes = 0, missed = 0;
  for (const Facade& f : d.facades) {
    const Wall& w = f.wall;
    for (double u = w.u0 + r; u < w.u1 - r; u += r / 3)
      for (double z = w.z0 + r; z < w.z1 - r; z += r / 3) {
        ++probes;
        const Vec3d a = w.at(u, z, 0.0);
        if (voxels.count(key(a)) || voxels.count(key(w.at(u, z, tol))) ||
            voxels.count(key(w.at(u, z, -tol))))
          continue;
        ++missed;
      }
  }
  EXPECT_GT(probes, 10000u);
  EXPECT_EQ(missed, 0u);
  // No roofs, no backyards, no ground under a car, nothing outside the district.
  for (const Vec3f& pf : pts) {
    const Vec3d p = pf.cast<double>();
    ASSERT_GE(p.x(), -tol);
    ASSERT_LE(p.x(), d.extent.max.x() + tol);
    ASSERT_GE(p.y(), -tol);
    ASSERT_LE(p.y(), d.extent.max.y() + tol);
    for (const Footprint& f : d.footprints) {
      const bool inner = p.x() > f.box.min.x() + tol && p.x() < f.box.max.x() - tol &&
                         p.y() > f.box.min.y() + tol && p.y() < f.box.max.y() - tol;
      ASSERT_FALSE(inner) << "a point inside a building at (" << p.transpose() << ")";
    }
  }
  std::size_t under = 0;
  for (const Vec3f& pf : pts)
    for (const ParkedCar& c : d.cars)
      under += pf.x() > c.box.min.x() + tol && pf.x() < c.box.max.x() - tol &&
               pf.y() > c.box.min.y() + tol && pf.y() < c.box.max.y() - tol &&
               pf.z() < c.box.max.z() - tol;
  EXPECT_EQ(under, 0u) << "points under or inside parked cars";
}

TEST(District, MapStageDrivesTheStreetsAndSeesNearlyEveryPoi) {
  const District d = make(2, 30, 1);
  const auto pts = sample_district(d);
  const Scenario& sc = d.scenario;
  auto map = density::OccupancyMap::from_points(pts, sc.map.resolution);
  ASSERT_TRUE(map.ok()) << map.status().message();
  auto grid = density::NavigabilityGrid::build(
      *map, pts, density::NavigabilityOptions::from_scenario(sc, Vec3d::Zero()));
  ASSERT_TRUE(grid.ok()) << grid.status().message();
  const GridGeometry& geo = grid->geometry();
  auto cell = [&](double x, double y) {
    const auto c = geo.cell_of(x, y);
    EXPECT_TRUE(c.has_value());
    return c.value_or(std::pair<int, int>{0, 0});
  };
  const auto [si, sj] = cell(sc.start.x, sc.start.y);
  ASSERT_TRUE(grid->passable(si, sj)) << "the start is not on passable ground";
  const int comp = grid->component(si, sj);
  // The car drives every alley (its middle, halfway along) from the start.
  for (const Block& b : d.blocks) {
    if (!b.has_alley) continue;
    const Vec3d m = 0.5 * (b.alley.min + b.alley.max);
    const auto [ai, aj] = cell(m.x(), m.y());
    EXPECT_EQ(grid->component(ai, aj), comp) << "alley of block " << b.bx << "," << b.by;
  }
  // And the middle of every street between two blocks.
  for (std::size_t t = 1; t + 1 < d.street_y0.size(); ++t) {
    const double y = 0.5 * (d.street_y0[t] + d.street_y1[t]);
    const double x = 0.5 * (d.street_x1[0] + d.street_x0[1]);
    const auto [i, j] = cell(x, y);
    EXPECT_EQ(grid->component(i, j), comp) << "street row " << t;
  }
  // The sidewalks are not driven: a kerb higher than the vehicle's step bounds them.
  const Box3d& w = d.sidewalks.front();
  const Vec3d wm = 0.5 * (w.min + w.max);
  const auto [wi, wj] = cell(wm.x(), wm.y());
  EXPECT_NE(grid->component(wi, wj), comp);

  std::vector<Vec3d> pois;
  for (const Poi& p : sc.pois) {
    pois.push_back(p.position);
    EXPECT_FALSE(map->is_occupied(map->voxel_of(p.position))) << p.id << " in an occupied voxel";
  }
  auto occ = visibility::make_embree_occlusion(*map);
  ASSERT_TRUE(occ.ok()) << occ.status().message();
  auto vs = visibility::compute_viewpoints(*grid, *map, **occ, pois, {sc.start.x, sc.start.y},
                                           visibility::ViewpointOptions::from_scenario(sc));
  ASSERT_TRUE(vs.ok()) << vs.status().message();
  for (const auto& u : vs->unobserved)
    ADD_FAILURE() << sc.pois[u.poi.index()].id << ": " << visibility::to_string(u.reason) << ": "
                  << u.message;
}

// The command line, as a user runs it.
using test::Run;
Run run(const std::string& args, const test::TempDir& tmp) {
  return test::run_cli(args, tmp);
}

TEST(DistrictCli, WritesTheSameBytesTwiceAndDescribesThemInJson) {
  test::TempDir tmp;
  const std::string args = "dataset district --blocks 2 --pois 30 --seed 4 -o ";
  auto a = run("--json " + args + tmp.file("a"), tmp);
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(run(args + tmp.file("b"), tmp).code, 0);
  for (const char* f : {"district.ply", "district.scenario.yaml", "district.png"}) {
    const std::string bytes = test::read_bytes(tmp.file("a/") + f);
    EXPECT_FALSE(bytes.empty()) << f;
    EXPECT_TRUE(bytes == test::read_bytes(tmp.file("b/") + f)) << f << " differs between runs";
  }
  const auto j = nlohmann::json::parse(a.out);
  EXPECT_EQ(j["blocks"], 2);
  EXPECT_EQ(j["pois"], 30);
  EXPECT_GT(j["points"].get<long>(), 100000);
  auto sc = io::read_scenario(tmp.file("a/district.scenario.yaml"));
  ASSERT_TRUE(sc.ok()) << sc.status().message();
  EXPECT_EQ(sc->pois.size(), 30u);
  EXPECT_DOUBLE_EQ(sc->map.resolution, 0.5);
  EXPECT_DOUBLE_EQ(sc->vehicle.min_turning_radius, 5.5);
  // A second run into the same folder with other parameters does not overwrite.
  auto again = run("dataset district --blocks 2 --pois 31 --seed 4 -o " + tmp.file("a"), tmp);
  EXPECT_EQ(again.code, 1);
  EXPECT_NE(again.err.find("exists already"), std::string::npos) << again.err;
}

TEST(DistrictCli, BadArgumentsAreUsageErrors) {
  test::TempDir tmp;
  const std::string o = " -o " + tmp.file("d");
  const std::pair<std::string, std::string> cases[] = {
      {"dataset district --blocks 0", "--blocks"},   {"dataset district --blocks 31", "--blocks"},
      {"dataset district --blocks x", "--blocks"},   {"dataset district --pois 0", "--pois"},
      {"dataset district --pois 20001", "--pois"},   {"dataset district --seed -3", "--seed"},
      {"dataset cross-room --blocks 2", "--blocks"}, {"dataset nine-rooms --pois 2", "--pois"},
  };
  for (const auto& [args, name] : cases) {
    const auto r = run(args + o, tmp);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_NE(r.err.find(name), std::string::npos) << args << ": " << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(tmp.file("d"))) << "a refused command wrote something";
}

TEST(DistrictCli, PlanCarriesItsBoundAndHonoursItsTimeLimit) {
  test::TempDir tmp;
  ASSERT_EQ(run("dataset district --blocks 2 --pois 30 --seed 2 -o " + tmp.file("d"), tmp).code, 0);
  const std::string plan = "plan " + tmp.file("d/district.ply") + " --scenario " +
                           tmp.file("d/district.scenario.yaml") + " --overwrite -o ";
  auto full = run(plan + tmp.file("p"), tmp);
  ASSERT_TRUE(full.code == 0 || full.code == 3) << full.err;
  const auto j = nlohmann::json::parse(test::read_bytes(tmp.file("p/plan.json")));
  const double cost = j["cost"].get<double>(), bound = j["bound"].get<double>(),
               gap = j["gap"].get<double>();
  EXPECT_GT(bound, 0.0);
  EXPECT_LE(bound, cost);
  EXPECT_NEAR(gap, (cost - bound) / cost, 1e-9);
  const std::string status = j["tour_status"];
  EXPECT_TRUE(status == "local_optimum" || status == "budget_spent" || status == "optimal")
      << status;
  std::size_t observed = 0;
  for (const auto& s : j["stops"]) observed += s["observes"].size();
  EXPECT_EQ(observed + j["unobserved"].size(), 30u);
  // A limit far below the work: the plan stops where it is and says so (--time-limit bounds the
  // whole plan: here the map stage, exit 3 with no plan, or the tour stage).
  auto cut = run(plan + tmp.file("q") + " --time-limit 0.01", tmp);
  ASSERT_TRUE(cut.code == 0 || cut.code == 3) << cut.err;
  if (!std::filesystem::exists(tmp.file("q/plan.json"))) {
    EXPECT_EQ(cut.code, 3);
    // Ran out in the map stage, or refused before it: the limit leaves less than it needs.
    EXPECT_TRUE(cut.err.find("time limit ran out") != std::string::npos ||
                cut.err.find("the map stage (load, octree, navigability) needs about") !=
                    std::string::npos)
        << cut.err;
    return;
  }
  const auto c = nlohmann::json::parse(test::read_bytes(tmp.file("q/plan.json")));
  EXPECT_EQ(c["tour_status"], "budget_spent");
  if (c["stops"].empty()) {
    ASSERT_FALSE(c["unobserved"].empty());
    EXPECT_EQ(c["unobserved"][0]["reason"], "time_limit");
  }
}

}  // namespace
}  // namespace scantour::synthetic
