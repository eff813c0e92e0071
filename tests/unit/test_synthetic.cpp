// The synthetic scenes against the paper's description, checked on the analytic solids.

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "scantour/cloud/cloud.hpp"
#include "scantour/core/random.hpp"
#include "scantour/io/files.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/synthetic/scenes.hpp"
#include "test_helpers.hpp"

namespace scantour::synthetic {
namespace {

/// Distance from p (xy) to the nearest solid or outer boundary, for the vehicle's clearance.
double clearance(const Scene& s, const Vec2d& p) {
  double d = std::min({p.x() - s.interior.min.x(), s.interior.max.x() - p.x(),
                       p.y() - s.interior.min.y(), s.interior.max.y() - p.y()});
  for (const Solid& so : s.solids) {
    const double dx = std::max({so.box.min.x() - p.x(), 0.0, p.x() - so.box.max.x()});
    const double dy = std::max({so.box.min.y() - p.y(), 0.0, p.y() - so.box.max.y()});
    d = std::min(d, std::hypot(dx, dy));
  }
  return d;
}

/// The POIs seen from a vehicle position: unoccluded and within sensor range. `marched` picks the
/// ray-marching reference; else the exact slab test (their agreement is tested below).
std::set<std::string> seen_from(const Scene& s, const Vec2d& p, bool marched) {
  std::set<std::string> out;
  const Vec3d eye(p.x(), p.y(), s.scenario.sensor.height);
  for (const Poi& poi : s.scenario.pois) {
    if ((poi.position - eye).norm() > s.scenario.sensor.max_range) continue;
    const bool blocked = marched ? segment_blocked_marched(s, eye, poi.position)
                                 : segment_blocked(s, eye, poi.position);
    if (!blocked) out.insert(poi.id);
  }
  return out;
}

/// Every drivable position of a grid (clearance for the default vehicle's half-width).
std::vector<Vec2d> drivable_grid(const Scene& s, double step) {
  std::vector<Vec2d> out;
  const double need = 0.5 * s.scenario.vehicle.width;
  for (double y = s.interior.min.y() + step / 2; y < s.interior.max.y(); y += step)
    for (double x = s.interior.min.x() + step / 2; x < s.interior.max.x(); x += step)
      if (clearance(s, {x, y}) >= need) out.emplace_back(x, y);
  return out;
}

TEST(Synthetic, ExactAndMarchedOcclusionAgree) {
  for (const Scene& s : {cross_room(), nine_rooms()}) {
    Rng rng(11);
    int agree = 0, blocked = 0, tried = 0;
    constexpr int kN = 3000;
    for (int i = 0; i < kN; ++i) {
      const Vec3d a(rng.uniform(s.interior.min.x(), s.interior.max.x()),
                    rng.uniform(s.interior.min.y(), s.interior.max.y()), rng.uniform(0.1, 1.9));
      const Vec3d b(rng.uniform(s.interior.min.x(), s.interior.max.x()),
                    rng.uniform(s.interior.min.y(), s.interior.max.y()), rng.uniform(0.1, 1.9));
      if (inside_solid(s, a) || inside_solid(s, b)) continue;
      ++tried;
      const bool m = segment_blocked_marched(s, a, b, 0.002);
      agree += m == segment_blocked(s, a, b);
      blocked += m;
    }
    // Grazing segments can differ by one march step; nearly all must agree.
    EXPECT_GT(tried, kN * 0.9) << s.name;
    EXPECT_GT(agree, tried * 0.995) << s.name;
    EXPECT_GT(blocked, tried / 10) << s.name;  // the test exercises walls, not empty air
  }
}

TEST(CrossRoom, NoPoiSeesAnotherAndTheStartSeesNone) {
  const Scene s = cross_room();
  ASSERT_EQ(s.scenario.pois.size(), 4u);
  for (const Poi& a : s.scenario.pois)
    for (const Poi& b : s.scenario.pois)
      if (a.id < b.id) {
        EXPECT_TRUE(segment_blocked_marched(s, a.position, b.position)) << a.id << " sees " << b.id;
      }
  const Vec3d start(s.scenario.start.x, s.scenario.start.y, s.scenario.sensor.height);
  for (const Poi& p : s.scenario.pois)
    EXPECT_TRUE(segment_blocked_marched(s, start, p.position)) << "start sees " << p.id;
}

TEST(CrossRoom, EveryPoiNeedsItsOwnStop) {
  // The paper's optimum visits 4 viewpoints: no drivable position sees two POIs, and each POI
  // is seen from somewhere.
  const Scene s = cross_room();
  std::map<std::string, int> seen_count;
  for (const Vec2d& p : drivable_grid(s, 0.1)) {
    const auto seen = seen_from(s, p, true);
    ASSERT_LE(seen.size(), 1u) << "(" << p.x() << ", " << p.y() << ") sees two POIs";
    for (const auto& id : seen) ++seen_count[id];
  }
  for (const Poi& p : s.scenario.pois) EXPECT_GT(seen_count[p.id], 50) << p.id;
}

TEST(NineRooms, PairsAreSeenAtTheGapsButNotAlongTheNorthernWall) {
  const Scene s = nine_rooms();
  ASSERT_EQ(s.scenario.pois.size(), 8u);
  std::map<std::set<std::string>, int> pairs;
  std::map<std::string, int> singles;
  for (const Vec2d& p : drivable_grid(s, 0.25)) {
    const auto seen = seen_from(s, p, false);
    ASSERT_LE(seen.size(), 2u) << "(" << p.x() << ", " << p.y() << ") sees three POIs";
    for (const auto& id : seen) ++singles[id];
    if (seen.size() == 2) {
      ++pairs[seen];
      EXPECT_LT(p.y(), 42.0) << "a position along the northern wall sees two POIs";
    }
  }
  // The six neighbour pairs that meet at the southern, western and eastern gaps.
  const std::set<std::set<std::string>> expected = {{"SW", "S"}, {"S", "SE"}, {"SE", "E"},
                                                    {"E", "NE"}, {"NW", "W"}, {"W", "SW"}};
  std::set<std::set<std::string>> found;
  for (const auto& [pair, n] : pairs) found.insert(pair);
  EXPECT_EQ(found, expected);
  for (const auto& pair : expected) EXPECT_GT(pairs[pair], 5);
  for (const Poi& p : s.scenario.pois) EXPECT_GT(singles[p.id], 100) << p.id;
}

TEST(Scenes, SamplesLieOnTheSurfaces) {
  for (const Scene& s : {cross_room(), nine_rooms()}) {
    const auto pts = sample_surfaces(s);
    const double tol = 3 * s.sampling.noise_sigma + 1e-4;
    for (std::size_t i = 0; i < pts.size(); i += 97) {
      const Vec3d p = pts[i].cast<double>();
      double d = std::abs(p.z());  // the floor
      for (const Solid& so : s.solids) {
        // Distance to the box surface (outside: to the box; inside: to the nearest face).
        const Vec3d lo = so.box.min - p, hi = p - so.box.max;
        const Vec3d out = lo.cwiseMax(hi).cwiseMax(0.0);
        const double inside = std::max(lo.maxCoeff(), hi.maxCoeff());
        d = std::min(d, out.norm() > 0 ? out.norm() : -inside);
      }
      ASSERT_LT(d, tol) << s.name << " point " << i;
    }
  }
}

TEST(Scenes, DatasetsInTheRepoAreCurrentAndUnder2MiB) {
  // datasets/ holds the generator's output; regenerate with
  //   scantour dataset cross-room -o datasets --overwrite   (and nine-rooms)
  for (const Scene& s : {cross_room(), nine_rooms()}) {
    const auto pts = sample_surfaces(s);
    EXPECT_EQ(pts, sample_surfaces(s)) << "sampling is not deterministic";
    const std::string comment =
        "scantour synthetic scene " + s.name + ", seed " + std::to_string(s.seed);
    const std::string dir = std::string(SCANTOUR_SOURCE_DIR) + "/datasets/";
    const std::string ply = io::encode_ply_binary(pts, comment);
    const std::string pcd = io::encode_pcd_binary(pts);
    EXPECT_LT(ply.size(), 2u << 20);
    EXPECT_LT(pcd.size(), 2u << 20);
    EXPECT_TRUE(test::read_bytes(dir + s.name + ".ply") == ply) << s.name << ".ply is stale";
    EXPECT_TRUE(test::read_bytes(dir + s.name + ".pcd") == pcd) << s.name << ".pcd is stale";
    EXPECT_EQ(test::read_bytes(dir + s.name + ".scenario.yaml"),
              io::format_scenario(s.scenario, comment));
    // And what is on disk reads back as a scenario that fits its own cloud.
    auto sc = io::read_scenario(dir + s.name + ".scenario.yaml");
    ASSERT_TRUE(sc.ok()) << sc.status().message();
    auto c = cloud::load_cloud(dir + s.name + ".ply");
    ASSERT_TRUE(c.ok()) << c.status().message();
    EXPECT_EQ(c->stats.kept, pts.size());
    EXPECT_TRUE(sc->validate_against(c->bounds, 0.0).ok());
  }
}

}  // namespace
}  // namespace scantour::synthetic
