// The sensor's rules at a POI: sensor.surface_tolerance (a sight line that reaches the POI's own
// surface sees it: facade POIs a tenth of a metre off a wall at 0.5 m voxels), applied alike by
// Embree and the voxel march, while a real obstacle in front of a POI still occludes it; and the
// quality limits (max_incidence, max_point_spacing) held at stops as along the drive.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "scantour/core/random.hpp"
#include "scantour/density/navigability.hpp"
#include "scantour/density/occupancy_map.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/planner/map_job.hpp"
#include "scantour/synthetic/district.hpp"
#include "scantour/visibility/drive_observation.hpp"
#include "scantour/visibility/occlusion.hpp"
#include "scantour/visibility/viewpoints.hpp"
#include "test_helpers.hpp"

namespace scantour {
namespace {

using visibility::Unobservable;

/// A district whose POIs stand `offset` m in front of their facades (the held-out style: 0.1 m),
/// its points, map (the scenario's 0.5 m voxels) and grid.
struct DistrictScene {
  synthetic::District d;
  std::vector<Vec3f> pts;
  std::optional<density::OccupancyMap> map;
  std::optional<density::NavigabilityGrid> grid;
};

/// The held-out districts' style: 6 m alleys in every block, POIs `offset` m off their
/// facades, and the facades of the first alley on the voxel lattice (a plane at a multiple of
/// the 0.5 m voxel edge, so that the wall's noisy points fall on both sides of a voxel face:
/// the wall's voxels reach out beside and below POIs in front of it).
DistrictScene district(int blocks, int pois, std::uint64_t seed, double offset) {
  synthetic::DistrictParams p;
  p.blocks = blocks;
  p.pois = pois;
  p.seed = seed;
  p.poi_offset = offset;
  p.alley_min = p.alley_max = 6.0;
  p.alley_fraction = 1.0;
  auto d = synthetic::make_district(p);
  EXPECT_TRUE(d.ok()) << d.status().message();
  DistrictScene s{std::move(d).value(), {}, std::nullopt, std::nullopt};
  s.pts = synthetic::sample_district(s.d);
  // Shift the scene so that the first alley's facades lie on voxel faces.
  const auto alley = std::find_if(s.d.facades.begin(), s.d.facades.end(),
                                  [](const synthetic::Facade& f) { return f.alley; });
  if (alley == s.d.facades.end()) return s;
  const int axis = alley->wall.axis;
  const double res = s.d.scenario.map.resolution;
  const double shift = std::round(alley->wall.plane / res) * res - alley->wall.plane;
  for (Vec3f& q : s.pts) q[axis] += static_cast<float>(shift);
  for (Poi& q : s.d.scenario.pois) q.position[axis] += shift;
  (axis == 0 ? s.d.scenario.start.x : s.d.scenario.start.y) += shift;
  for (synthetic::Facade& f : s.d.facades)
    if (f.wall.axis == axis) f.wall.plane += shift;
  return s;
}

void build_map(DistrictScene& s) {
  const Scenario& sc = s.d.scenario;
  auto map = density::OccupancyMap::from_points(s.pts, sc.map.resolution);
  ASSERT_TRUE(map.ok()) << map.status().message();
  s.map.emplace(std::move(map).value());
  auto grid = density::NavigabilityGrid::build(
      *s.map, s.pts, density::NavigabilityOptions::from_scenario(sc, Vec3d::Zero()));
  ASSERT_TRUE(grid.ok()) << grid.status().message();
  s.grid.emplace(std::move(grid).value());
}

visibility::ViewpointSet viewpoints(const DistrictScene& s, const visibility::OcclusionQuery& q,
                                    std::optional<double> tolerance) {
  const Scenario& sc = s.d.scenario;
  std::vector<Vec3d> pois;
  for (const Poi& p : sc.pois) pois.push_back(p.position);
  auto vo = visibility::ViewpointOptions::from_scenario(sc);
  vo.surface_tolerance = tolerance;
  auto vs = visibility::compute_viewpoints(*s.grid, *s.map, q, pois, {sc.start.x, sc.start.y}, vo);
  EXPECT_TRUE(vs.ok()) << vs.status().message();
  return std::move(vs).value();
}

std::size_t count_occluded(const visibility::ViewpointSet& vs) {
  std::size_t n = 0;
  for (const auto& u : vs.unobserved) n += u.reason == Unobservable::kOccluded;
  return n;
}

/// Points of a closed box around POI k against its facade: `out` m out from the facade plane,
/// `half` m to either side and above and below the POI, every 0.1 m.
void add_box_around(DistrictScene& s, std::size_t k, double out, double half) {
  const synthetic::Wall& w = s.d.facades[static_cast<std::size_t>(s.d.poi_facade[k])].wall;
  const Vec3d q = s.d.scenario.pois[k].position;
  const double u = q[1 - w.axis], z = q.z();
  const int n = static_cast<int>(std::lround(2.0 * half / 0.1));
  const int m = static_cast<int>(std::lround(out / 0.1));
  for (int a = 0; a <= n; ++a)
    for (int b = 0; b <= n; ++b)  // the front plate
      s.pts.push_back(w.at(u - half + 0.1 * a, z - half + 0.1 * b, out).cast<float>());
  for (int a = 0; a <= n; ++a)
    for (int c = 0; c <= m; ++c)
      for (double side : {-half, half}) {
        s.pts.push_back(w.at(u + side, z - half + 0.1 * a, 0.1 * c).cast<float>());  // sides
        s.pts.push_back(w.at(u - half + 0.1 * a, z + side, 0.1 * c).cast<float>());  // lids
      }
}

TEST(SurfaceTolerance, FacadePoisATenthOffAWallAreSeenAtHalfAMetreUnlessBoxedIn) {
  DistrictScene s = district(2, 1000, 3, 0.1);
  ASSERT_NO_FATAL_FAILURE(build_map(s));
  ASSERT_DOUBLE_EQ(s.map->resolution(), 0.5);
  auto embree = visibility::make_embree_occlusion(*s.map);
  ASSERT_TRUE(embree.ok()) << embree.status().message();
  // Without the tolerance the wall's own voxels beside the POIs' occlude some of them: the
  // scene has the case (else the next check would test nothing).
  const auto off = viewpoints(s, **embree, 0.0);
  std::cout << count_occluded(off) << " of " << s.d.scenario.pois.size()
            << " POIs occluded without a surface tolerance\n";
  EXPECT_GT(count_occluded(off), 0u);
  // The default (one voxel): none is occluded, by Embree or by the voxel march.
  const auto on = viewpoints(s, **embree, std::nullopt);
  for (const auto& u : on.unobserved)
    ADD_FAILURE() << s.d.scenario.pois[u.poi.index()].id << ": " << visibility::to_string(u.reason)
                  << ": " << u.message;
  auto march = visibility::make_voxel_march(*s.map);
  EXPECT_EQ(count_occluded(viewpoints(s, *march, std::nullopt)), 0u);

  // A real obstacle: a closed box 1.5 m out from the facade around the first POI. It stays
  // occluded (by the box, more than the tolerance in front of it); the others stay seen.
  add_box_around(s, 0, 1.5, 1.5);
  ASSERT_NO_FATAL_FAILURE(build_map(s));
  auto boxed_q = visibility::make_embree_occlusion(*s.map);
  ASSERT_TRUE(boxed_q.ok());
  const auto boxed = viewpoints(s, **boxed_q, std::nullopt);
  ASSERT_EQ(boxed.unobserved.size(), 1u);
  const auto& u = boxed.unobserved.front();
  EXPECT_EQ(u.poi, PoiId(0));
  EXPECT_EQ(u.reason, Unobservable::kOccluded) << u.message;
  ASSERT_TRUE(u.blocked_at.has_value()) << u.message;
  EXPECT_GT((*u.blocked_at - s.d.scenario.pois[0].position).norm(), s.map->resolution());
  const auto boxed_march = viewpoints(s, *visibility::make_voxel_march(*s.map), std::nullopt);
  ASSERT_EQ(boxed_march.unobserved.size(), 1u);
  EXPECT_EQ(boxed_march.unobserved.front().reason, Unobservable::kOccluded);
}

TEST(SurfaceTolerance, EmbreeAgreesWithTheVoxelMarch) {
  DistrictScene s = district(1, 1, 2, 0.65);
  ASSERT_NO_FATAL_FAILURE(build_map(s));
  const auto& occ = s.map->occupied();
  // Segments ending near a surface (within 1.5 m of an occupied voxel's centre) from up to
  // 10 m away, with tolerances from 0 to 1.5 m: where the tolerance decides.
  Rng rng(17);
  std::vector<visibility::Segment> segs(200000);
  for (auto& g : segs) {
    const Vec3d c = s.map->center_of(density::unpack(
        occ[static_cast<std::size_t>(rng.uniform(0.0, static_cast<double>(occ.size()) - 1.0))]));
    Vec3d to, dir;
    for (int k = 0; k < 3; ++k) to[k] = c[k] + rng.uniform(-1.5, 1.5);
    do {
      dir = Vec3d(rng.normal(), rng.normal(), rng.normal());
    } while (dir.norm() < 1e-6);
    g.to = to.cast<float>();
    g.from = (to + dir.normalized() * rng.uniform(0.1, 10.0)).cast<float>();
    g.tolerance = static_cast<float>(rng.uniform(0.0, 1.5));
  }
  auto march = visibility::make_voxel_march(*s.map);
  std::vector<std::uint8_t> ref(segs.size()), plain(segs.size());
  march->occluded(segs, ref);
  auto without = segs;
  for (auto& g : without) g.tolerance = 0.0f;
  march->occluded(without, plain);
  std::size_t excused = 0, blocked = 0;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    excused += plain[i] && !ref[i];
    blocked += ref[i];
    EXPECT_TRUE(plain[i] || !ref[i]) << "a tolerance can only clear a segment";
  }
  EXPECT_GT(excused, segs.size() / 20) << "the tolerance must decide some segments";
  EXPECT_GT(blocked, segs.size() / 10) << "and others must stay blocked";
  for (auto geometry :
       {visibility::EmbreeGeometry::kExposedQuads, visibility::EmbreeGeometry::kUserBoxes}) {
    visibility::EmbreeOptions eo;
    eo.geometry = geometry;
    auto embree = visibility::make_embree_occlusion(*s.map, eo);
    ASSERT_TRUE(embree.ok()) << embree.status().message();
    std::vector<std::uint8_t> got(segs.size());
    (*embree)->occluded(segs, got);
    std::size_t agree = 0;
    for (std::size_t i = 0; i < segs.size(); ++i) agree += got[i] == ref[i];
    std::cout << (*embree)->name() << " agrees with the voxel march on " << agree << " of "
              << segs.size() << " segments with tolerances (" << excused << " excused)\n";
    EXPECT_GE(agree, segs.size() - segs.size() / 1000) << (*embree)->name();
  }
  // The contract's edge: a zero-length segment in an occupied voxel is cleared by any
  // tolerance (its voxel is at distance 0 from its end); tolerance 0 keeps it blocked.
  const Vec3f c = s.map->center_of(density::unpack(occ[occ.size() / 2])).cast<float>();
  auto embree = visibility::make_embree_occlusion(*s.map);
  ASSERT_TRUE(embree.ok());
  const std::vector<visibility::Segment> edge = {{c, c, 0.0f}, {c, c, 0.25f}};
  for (const auto* q : {embree->get(), march.get()}) {
    std::vector<std::uint8_t> out(edge.size());
    q->occluded(edge, out);
    EXPECT_EQ(out, (std::vector<std::uint8_t>{1, 0})) << q->name();
  }
}

Result<Scenario> cross_room_with(const std::string& sensor, const std::string& pois) {
  std::string text = test::read_bytes(test::dataset("cross-room.scenario.yaml"));
  const auto a = text.find("sensor: {"), b = text.find('\n', a);
  text.replace(a, b - a, "sensor: {height: 1.2, max_range: 3.5" + sensor + "}");
  if (!pois.empty()) text = text.substr(0, text.find("pois:")) + pois;
  return io::parse_scenario(text, "cross-room.scenario.yaml");
}

TEST(SurfaceTolerance, TheKeyIsReadWrittenAndChecked) {
  auto ok = cross_room_with(", surface_tolerance: 0.25", "");
  ASSERT_TRUE(ok.ok()) << ok.status().message();
  ASSERT_TRUE(ok->sensor.surface_tolerance.has_value());
  EXPECT_DOUBLE_EQ(*ok->sensor.surface_tolerance, 0.25);
  auto again = io::parse_scenario(io::format_scenario(*ok, "x"), "x");
  ASSERT_TRUE(again.ok()) << again.status().message();
  EXPECT_EQ(again->sensor.surface_tolerance, ok->sensor.surface_tolerance);
  EXPECT_TRUE(cross_room_with(", surface_tolerance: 0", "").ok());
  EXPECT_FALSE(cross_room_with("", "")->sensor.surface_tolerance.has_value());
  for (const char* bad : {"-0.1", ".inf", ".nan", "1e-310", "x"}) {
    auto r = cross_room_with(std::string(", surface_tolerance: ") + bad, "");
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.status().message().find("surface_tolerance"), std::string::npos)
        << bad << ": " << r.status().message();
  }
}

// ---- the quality limits at stops (issue 28, item 9)

const char* kLevelPois =
    "pois:\n"
    "  - {id: A1, x: 1.0, y: 1.0, z: 1.2, normal: [0, 0, 1]}\n"
    "  - {id: A2, x: -1.0, y: 1.0, z: 1.2, normal: [0, 0, 1]}\n"
    "  - {id: A3, x: -1.0, y: -1.0, z: 0.8}\n"
    "  - {id: A4, x: 1.0, y: -1.0, z: 0.8}\n";

TEST(SensorLimits, AStopKeepsTheIncidenceLimit) {
  // A1 and A2 face up at the sensor's height: every stop sees them at about pi/2.
  auto sc = cross_room_with(", max_incidence: 0.5", kLevelPois);
  ASSERT_TRUE(sc.ok()) << sc.status().message();
  auto job = planner::run_map_job(test::dataset("cross-room.ply"), *sc, {});
  ASSERT_TRUE(job.ok()) << job.status().message();
  const auto& vs = *job->viewpoints;
  std::vector<char> seen(4, 0);
  for (const auto& v : vs.viewpoints)
    for (PoiId p : v.sees) {
      seen[p.index()] = 1;
      const Vec3d d = sc->pois[p.index()].position - (v.sensor + job->origin);
      if (const auto& n = sc->pois[p.index()].normal) {
        EXPECT_LE(std::acos(std::abs(n->normalized().dot(d.normalized()))), 0.5 + 1e-9)
            << sc->pois[p.index()].id;
      }
    }
  EXPECT_EQ(seen, (std::vector<char>{0, 0, 1, 1}));
  ASSERT_EQ(vs.unobserved.size(), 2u);
  for (const auto& u : vs.unobserved) {
    EXPECT_EQ(u.reason, Unobservable::kOutOfRange);
    EXPECT_NE(u.message.find("incidence at most 0.50 rad"), std::string::npos) << u.message;
  }
  // Without the limit every POI is seen: the limit is what keeps A1 and A2 out.
  auto free = cross_room_with("", kLevelPois);
  ASSERT_TRUE(free.ok());
  auto free_job = planner::run_map_job(test::dataset("cross-room.ply"), *free, {});
  ASSERT_TRUE(free_job.ok());
  EXPECT_TRUE(free_job->viewpoints->unobserved.empty());
}

TEST(SensorLimits, AStopKeepsThePointSpacingLimit) {
  test::TempDir tmp;
  auto sc = cross_room_with(", max_point_spacing: 1e-300", "");
  ASSERT_TRUE(sc.ok()) << sc.status().message();
  test::write_bytes(tmp.file("s.yaml"), io::format_scenario(*sc, "s.yaml"));
  const auto r = test::run_cli("--json plan " + test::dataset("cross-room.ply") + " --scenario " +
                                   tmp.file("s.yaml") + " -o " + tmp.file("out"),
                               tmp);
  // A plan is written; exit 3: POIs left unobserved.
  ASSERT_EQ(r.code, 3) << r.err;
  const auto plan = nlohmann::json::parse(test::read_bytes(tmp.file("out/plan.json")));
  EXPECT_EQ(plan["stops"].size(), 0u) << "no stop can keep a spacing of 1e-300 m";
  EXPECT_EQ(plan["unobserved"].size(), 4u);
  // The same scene without the limit: 4 stops for 4 POIs.
  const auto base =
      test::run_cli("plan " + test::dataset("cross-room.ply") + " --scenario " +
                        test::dataset("cross-room.scenario.yaml") + " -o " + tmp.file("base"),
                    tmp);
  ASSERT_EQ(base.code, 0) << base.err;
  const auto plan0 = nlohmann::json::parse(test::read_bytes(tmp.file("base/plan.json")));
  EXPECT_EQ(plan0["stops"].size(), 4u);
}

TEST(SensorLimits, StopsAndDriveSamplesShareOneRule) {
  // The same pose, standing: DriveObserver::observes (standing) and the stops' viewpoints say
  // the same of a POI beyond the incidence limit.
  visibility::SensorReach r;
  r.max_incidence = 0.5;
  const std::optional<Vec3d> up = Vec3d(0, 0, 1);
  const auto level = r.quality(Vec3d(2, 0, 0), up, 0.0);
  EXPECT_NEAR(level.incidence, M_PI / 2, 1e-9);
  EXPECT_FALSE(r.within_limits(level));
  const auto steep = r.quality(Vec3d(0.1, 0, -2), up, 0.0);
  EXPECT_TRUE(r.within_limits(steep));
  r.max_point_spacing = 0.01;
  EXPECT_NEAR(r.quality(Vec3d(2, 0, 0), std::nullopt, 0.0).spacing, 2 * r.angular_resolution,
              1e-12);
  EXPECT_FALSE(r.within_limits(r.quality(Vec3d(0, 0, -2), up, 0.3)));  // moving: 0.3 m lines
  EXPECT_TRUE(r.within_limits(r.quality(Vec3d(0, 0, -2), up, 0.0)));   // standing
}

}  // namespace
}  // namespace scantour
