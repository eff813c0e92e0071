// Drive-by observation (visibility/drive_observation.hpp) on small built scenes: every limit
// excludes a pose that passes the others, and every credited observation is re-checked by the
// reference voxel march.

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>

#include "scantour/cloud/cloud.hpp"
#include "scantour/density/navigability.hpp"
#include "scantour/io/plan_files.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/planner/planner.hpp"
#include "scantour/synthetic/district.hpp"
#include "scantour/visibility/drive_observation.hpp"
#include "scantour/visibility/occlusion.hpp"
#include "scantour/visibility/viewpoints.hpp"

namespace scantour {
namespace {

using visibility::DriveObservationOptions;
using visibility::DriveObserver;

/// A street: ground [0, 60] x [0, 12] at z = 0, a facade along y = 12 (4 m high, its face at
/// y = 12), and optionally a box (x0..x1, y0..y1, up to 3 m) standing on the street.
std::vector<Vec3f> street(std::optional<Box3d> box = std::nullopt) {
  std::vector<Vec3f> pts;
  const double s = 0.05;
  auto in_box = [&](double x, double y) {
    return box && x >= box->min.x() && x <= box->max.x() && y >= box->min.y() && y <= box->max.y();
  };
  for (double y = s / 2; y < 12; y += s)
    for (double x = s / 2; x < 60; x += s)
      if (!in_box(x, y)) pts.emplace_back(static_cast<float>(x), static_cast<float>(y), 0.0f);
  for (double x = 0; x < 60; x += s)
    for (double z = 0; z <= 4.0; z += s)
      pts.emplace_back(static_cast<float>(x), 12.05f, static_cast<float>(z));
  if (box)
    for (double x = box->min.x(); x <= box->max.x(); x += s)
      for (double y = box->min.y(); y <= box->max.y(); y += s)
        for (double z = 0; z <= 3.0; z += s)
          if (x - box->min.x() < s || box->max.x() - x < s || y - box->min.y() < s ||
              box->max.y() - y < s || 3.0 - z < s)
            pts.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
  return pts;
}

struct World {
  std::optional<density::OccupancyMap> map;
  std::optional<density::NavigabilityGrid> grid;
  std::unique_ptr<visibility::OcclusionQuery> march;
};

World make_world(const std::vector<Vec3f>& pts) {
  World w;
  auto m = density::OccupancyMap::from_points(pts, 0.1);
  EXPECT_TRUE(m.ok()) << m.status().message();
  w.map.emplace(std::move(m).value());
  density::NavigabilityOptions no;
  auto g = density::NavigabilityGrid::build(*w.map, pts, no);
  EXPECT_TRUE(g.ok()) << g.status().message();
  w.grid.emplace(std::move(g).value());
  w.march = visibility::make_voxel_march(*w.map);
  return w;
}

/// A straight drive along y = 3 from x0 to x1, a pose every 0.1 m.
std::vector<PathPose> drive(double x0, double x1, double y = 3.0) {
  std::vector<PathPose> p;
  const double dir = x1 >= x0 ? 0.0 : std::numbers::pi;
  const int n = static_cast<int>(std::lround(std::abs(x1 - x0) / 0.1));
  for (int k = 0; k <= n; ++k) p.push_back({x0 + (x1 - x0) * k / n, y, dir, false});
  return p;
}

/// The reference voxel march's answer for a sight line from `eye` to `poi` (local frame), by
/// the viewpoints' rule (visibility::sight_lines): true when one of its segments is clear.
bool march_clear(const density::OccupancyMap& map, const visibility::OcclusionQuery& march,
                 const Vec3d& eye, const Vec3d& poi) {
  visibility::Segment segs[2];
  const int n = visibility::sight_lines(eye, poi, map.resolution(),
                                        map.is_occupied(map.voxel_of(poi)), map.resolution(), segs);
  std::uint8_t out[2] = {1, 1};
  march.occluded(std::span<const visibility::Segment>(segs, static_cast<std::size_t>(n)),
                 std::span<std::uint8_t>(out, static_cast<std::size_t>(n)));
  return out[0] == 0 || (n > 1 && out[1] == 0);
}
bool march_clear(const World& w, const PoiObservation& o, const Vec3d& poi) {
  return march_clear(*w.map, *w.march, o.eye, poi);
}

// A POI on the facade (a point of the scan, in an occupied voxel), one in free space beyond the
// range of the drive, and one behind a box.
const std::vector<Vec3d> kPois = {{20.0, 12.05, 2.0}, {55.0, 11.0, 1.0}, {40.0, 11.9, 1.0}};

TEST(DriveObserver, CreditsWhatTheDriveSeesAndReChecksItWithTheVoxelMarch) {
  World w = make_world(street(Box3d{{38, 9, 0}, {42, 11, 3}}));
  DriveObservationOptions o;
  o.max_range = 12.0;
  std::vector<std::optional<Vec3d>> normals(kPois.size());
  DriveObserver obs(*w.grid, *w.map, *w.march, kPois, normals, o);
  const auto path = drive(2.0, 45.0);
  const auto seen = obs.along_path(path);
  std::vector<char> got(kPois.size(), 0);
  for (const auto& ob : seen) {
    got[ob.poi.index()] = 1;
    EXPECT_LE(ob.range, o.max_range + 1e-9);
    EXPECT_TRUE(march_clear(w, ob, kPois[ob.poi.index()])) << "POI " << ob.poi.index();
    EXPECT_GE(ob.along, 0.0);
    EXPECT_LE(ob.along, 43.0 + 1e-9);
  }
  EXPECT_TRUE(got[0]) << "the facade POI beside the drive";
  EXPECT_FALSE(got[1]) << "the POI 10 m beyond the drive's end and its range";
  EXPECT_FALSE(got[2]) << "the POI behind the box";
  // The facade POI's normal comes from the wall's voxels: across the street.
  ASSERT_TRUE(obs.normal(PoiId(0)).has_value());
  EXPECT_GT(std::abs(obs.normal(PoiId(0))->y()), 0.95);
  // Driving on to x = 58 brings the far POI into range.
  const auto longer = obs.along_path(drive(2.0, 58.0));
  bool far = false;
  for (const auto& ob : longer) far = far || ob.poi.index() == 1;
  EXPECT_TRUE(far);
  // The box's POI is in range and field of view from (40, 3): only the box hides it.
  PoiObservation one;
  EXPECT_FALSE(obs.observes({40.0, 3.0}, 0.0, PoiId(2), true, &one));
  World open = make_world(street());
  DriveObserver clear(*open.grid, *open.map, *open.march, kPois, normals, o);
  EXPECT_TRUE(clear.observes({40.0, 3.0}, 0.0, PoiId(2), true, &one));
}

TEST(DriveObserver, IncidenceLimitExcludesASlantedView) {
  World w = make_world(street());
  DriveObservationOptions o;
  o.max_range = 30.0;
  std::vector<std::optional<Vec3d>> normals = {Vec3d(0, -1, 0), std::nullopt, std::nullopt};
  const std::vector<Vec3d> pois = {kPois[0]};
  normals.resize(1);
  DriveObserver free_angle(*w.grid, *w.map, *w.march, pois, normals, o);
  // From (5, 3) the sight line meets the facade at about atan(15 / 9) = 59 degrees.
  PoiObservation ob;
  ASSERT_TRUE(free_angle.observes({5.0, 3.0}, 0.0, PoiId(0), true, &ob));
  EXPECT_NEAR(ob.incidence, std::atan2(15.0, std::hypot(9.05, 0.8)), 0.02);
  o.max_incidence = 45.0 * std::numbers::pi / 180.0;
  DriveObserver limited(*w.grid, *w.map, *w.march, pois, normals, o);
  EXPECT_FALSE(limited.observes({5.0, 3.0}, 0.0, PoiId(0), true, &ob));
  EXPECT_TRUE(limited.observes({19.0, 3.0}, 0.0, PoiId(0), true, &ob));
  EXPECT_LE(ob.incidence, *o.max_incidence);
  for (const auto& c : limited.along_path(drive(2.0, 40.0))) {
    EXPECT_LE(c.incidence, *o.max_incidence + 1e-12);
    EXPECT_TRUE(march_clear(w, c, pois[0]));
  }
}

TEST(DriveObserver, PointSpacingLimitNeedsAStopWhereDrivingIsTooCoarse) {
  World w = make_world(street());
  DriveObservationOptions o;
  o.max_range = 30.0;
  o.speed = 3.0;
  o.line_rate = 10.0;  // 0.3 m between scan lines while driving
  o.max_point_spacing = 0.2;
  const std::vector<Vec3d> pois = {kPois[0]};
  std::vector<std::optional<Vec3d>> normals(1);
  DriveObserver obs(*w.grid, *w.map, *w.march, pois, normals, o);
  PoiObservation ob;
  EXPECT_FALSE(obs.observes({20.0, 3.0}, 0.0, PoiId(0), true, &ob));
  ASSERT_TRUE(obs.observes({20.0, 3.0}, 0.0, PoiId(0), false, &ob));  // standing still
  EXPECT_NEAR(ob.spacing, ob.range * o.angular_resolution / std::cos(ob.incidence), 1e-9);
  EXPECT_TRUE(obs.along_path(drive(2.0, 40.0)).empty());
  // Slower: 0.15 m between lines, and the drive credits it.
  o.speed = 1.5;
  DriveObserver slow(*w.grid, *w.map, *w.march, pois, normals, o);
  const auto seen = slow.along_path(drive(2.0, 40.0));
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_LE(seen[0].spacing, 0.2);
  // The range part of the spacing: far enough away, even standing still is too coarse.
  EXPECT_FALSE(slow.observes({55.0, 3.0}, 0.0, PoiId(0), false, &ob));
}

TEST(DriveObserver, ASinglePlaceInViewIsNotAScanInPassing) {
  World w = make_world(street());
  DriveObservationOptions o;
  o.max_range = 10.0;
  const std::vector<Vec3d> pois = {kPois[0]};
  std::vector<std::optional<Vec3d>> normals(1);
  DriveObserver obs(*w.grid, *w.map, *w.march, pois, normals, o);
  // A drive that ends where the POI just comes into range: in view from its last sample only.
  const double reach = std::sqrt(10.0 * 10.0 - 9.05 * 9.05 - 0.8 * 0.8);
  auto path = drive(2.0, 20.0 - reach + 0.05);
  EXPECT_TRUE(obs.along_path(path).empty());
  path = drive(2.0, 20.0 - reach + 1.5);  // a stretch of 1.5 m in view
  EXPECT_EQ(obs.along_path(path).size(), 1u);
}

TEST(PassBy, CandidatesSeeInPassingWhatTheyClaimAndNothingBehindTheBox) {
  World w = make_world(street(Box3d{{38, 9, 0}, {42, 11, 3}}));
  DriveObservationOptions o;
  o.max_range = 12.0;
  std::vector<std::optional<Vec3d>> normals(kPois.size());
  DriveObserver obs(*w.grid, *w.map, *w.march, kPois, normals, o);
  const auto cands = visibility::pass_by_viewpoints(*w.grid, obs, {2.0, 3.0}, 6.0);
  ASSERT_FALSE(cands.empty());
  const GridGeometry& geo = w.grid->geometry();
  const int comp = w.grid->component(geo.cell_of(2.0, 3.0)->first, geo.cell_of(2.0, 3.0)->second);
  std::vector<char> any(kPois.size(), 0);
  for (const auto& v : cands) {
    EXPECT_EQ(v.kind, visibility::ViewpointKind::kPassBy);
    EXPECT_TRUE(w.grid->standable(v.cell_i, v.cell_j));
    EXPECT_EQ(w.grid->component(v.cell_i, v.cell_j), comp);
    ASSERT_FALSE(v.sees.empty());
    EXPECT_TRUE(std::is_sorted(v.sees.begin(), v.sees.end()));
    const Vec2d at = v.sensor.head<2>();
    for (PoiId q : v.sees) {
      any[q.index()] = 1;
      // In passing whichever way the drive goes: from the centre and 1 m around it, each
      // re-checked by the voxel march; standing there sees it too (a valid stop).
      for (int k = -1; k < 8; ++k) {
        const double a = k * std::numbers::pi / 4.0;
        const Vec2d p = k < 0 ? at : Vec2d(at + Vec2d(std::cos(a), std::sin(a)));
        const auto c = geo.cell_of(p.x(), p.y());
        if (!c || !w.grid->passable(c->first, c->second)) continue;
        PoiObservation ob;
        ASSERT_TRUE(obs.observes(p, 0.0, q, true, &ob)) << "POI " << q.index();
        EXPECT_TRUE(march_clear(w, ob, kPois[q.index()])) << "POI " << q.index();
        EXPECT_TRUE(obs.observes(p, 0.0, q, false, &ob));
      }
    }
  }
  EXPECT_TRUE(any[0]) << "the facade POI beside the street";
  for (const auto& v : cands)  // the POI near the street's end: only from within the range
    if (std::binary_search(v.sees.begin(), v.sees.end(), PoiId(1))) {
      EXPECT_LE((v.sensor - kPois[1]).norm(), o.max_range);
    }
  EXPECT_FALSE(any[2]) << "the POI behind the box";
  // No candidate is made redundant by its neighbour (a proper superset next to it).
  for (const auto& a : cands)
    for (const auto& b : cands) {
      if (&a == &b || std::abs(a.cell_i / 60 - b.cell_i / 60) > 1 ||
          std::abs(a.cell_j / 60 - b.cell_j / 60) > 1)  // 6 m blocks of 0.1 m cells
        continue;
      if (b.sees.size() > a.sees.size() &&
          std::includes(b.sees.begin(), b.sees.end(), a.sees.begin(), a.sees.end()))
        ADD_FAILURE() << "candidate at (" << a.cell_i << ", " << a.cell_j
                      << ") sees a proper subset of its neighbour's";
    }
  // A narrower spacing gives at least as many candidates; none where nothing is seen.
  EXPECT_GE(visibility::pass_by_viewpoints(*w.grid, obs, {2.0, 3.0}, 3.0).size(), cands.size());
  EXPECT_TRUE(visibility::pass_by_viewpoints(*w.grid, obs, {-50.0, 3.0}, 6.0).empty())
      << "a start off the map";
}

// ---- The planner in drive mode on the bundled scenes ----

std::set<std::string> observed_at_stops(const Plan& p) {
  std::set<std::string> s;
  for (const auto& st : p.stops) s.insert(st.observes.begin(), st.observes.end());
  return s;
}

class DrivePlanScene : public ::testing::TestWithParam<std::string> {};

TEST_P(DrivePlanScene, ObservesWhatStopsObserveWithFewerStopsAndNoLongerDrive) {
  const std::string base = std::string(SCANTOUR_SOURCE_DIR) + "/datasets/" + GetParam();
  auto sc = io::read_scenario(base + ".scenario.yaml");
  ASSERT_TRUE(sc.ok()) << sc.status().message();
  ASSERT_EQ(sc->observe, ObserveMode::kStops) << "the bundled scenes keep the paper's model";

  Planner by_default(*sc, PlannerOptions{});
  auto d = by_default.plan(base + ".ply");
  ASSERT_TRUE(d.ok()) << d.status().message();
  PlannerOptions so;
  so.observe = ObserveMode::kStops;
  Planner stops(*sc, so);
  auto a = stops.plan(base + ".ply");
  ASSERT_TRUE(a.ok()) << a.status().message();
  // The stop model, asked for by name, is the default plan to the byte (no drive-by keys).
  const std::string ja = io::plan_json(*a, *stops.job());
  EXPECT_EQ(ja, io::plan_json(*d, *by_default.job()));
  EXPECT_EQ(ja.find("\"observations\""), std::string::npos);
  EXPECT_TRUE(a->observations.empty());

  PlannerOptions dopt;
  dopt.observe = ObserveMode::kDrive;
  Planner drive(*sc, dopt);
  auto b = drive.plan(base + ".ply");
  ASSERT_TRUE(b.ok()) << b.status().message();
  std::set<std::string> seen_b;
  for (const auto& o : b->observations) EXPECT_TRUE(seen_b.insert(o.poi).second) << o.poi;
  for (const auto& id : observed_at_stops(*a))
    EXPECT_TRUE(seen_b.count(id)) << GetParam() << ": " << id << " is observed at a stop only";
  EXPECT_LT(b->stops.size(), a->stops.size());
  EXPECT_LE(b->length, a->length + 1e-9);
  EXPECT_EQ(b->stop_and_go_stops, a->stops.size());
  EXPECT_NEAR(b->stop_and_go_length, a->length, 1e-9);
  EXPECT_EQ(b->unobserved.size(), a->unobserved.size());

  // No stop-model bound or gap beside the drive-by route's cost (issue 26): at the top level
  // they are null; `stop_and_go` writes them beside the cost they bound, the stop-and-go
  // tour's, which is the stop plan's.
  const auto jb = nlohmann::json::parse(io::plan_json(*b, *drive.job()));
  EXPECT_TRUE(jb.contains("bound") && jb["bound"].is_null());
  EXPECT_TRUE(jb.contains("gap") && jb["gap"].is_null());
  EXPECT_TRUE(jb.contains("bound_method") && jb["bound_method"].is_null());
  EXPECT_NEAR(jb["cost"].get<double>(), b->cost, 1e-9);
  const auto& sg = jb["stop_and_go"];
  ASSERT_TRUE(sg["bound"].is_number() && sg["gap"].is_number()) << sg.dump();
  const double sg_cost = sg["cost"].get<double>(), sg_bound = sg["bound"].get<double>();
  EXPECT_NEAR(sg_cost, a->cost, 1e-9 * a->cost);
  // The bound written is the drive plan's own (of the stop-and-go tour). It equals the stop
  // plan's only when neither run's LP met its clock guard (under a sanitizer it may), so here
  // both need only bound the one tour; the golden plans compare bounds byte for byte.
  EXPECT_NEAR(sg_bound, b->bound, 1e-12 * a->cost);
  EXPECT_LE(sg_bound, sg_cost * (1 + 1e-9));
  EXPECT_LE(a->bound, sg_cost * (1 + 1e-9));
  EXPECT_NEAR(sg["gap"].get<double>(), (sg_cost - sg_bound) / sg_cost, 1e-9);
  const auto ja_json = nlohmann::json::parse(ja);
  EXPECT_NEAR(ja_json["bound"].get<double>(), a->bound, 1e-12);
  EXPECT_FALSE(ja_json.contains("stop_and_go"));

  // Every observation re-checked: range, and a clear sight line by the reference voxel march.
  const auto& job = *drive.job();
  auto march = visibility::make_voxel_march(*job.map);
  std::map<std::string, Vec3d> poi_at;
  for (const auto& p : sc->pois) poi_at[p.id] = p.position - job.origin;
  for (const auto& o : b->observations) {
    const Vec3d eye = o.eye - job.origin;
    const Vec3d q = poi_at.at(o.poi);
    EXPECT_LE((q - eye).norm(), sc->sensor.max_range + 1e-6) << o.poi;
    EXPECT_NEAR((q - eye).norm(), o.range, 1e-6) << o.poi;
    EXPECT_TRUE(march_clear(*job.map, *march, eye, q))
        << o.poi << (o.while_driving ? " (drive)" : " (stop)");
    if (o.while_driving) {
      ASSERT_GE(o.leg, 0);
      ASSERT_LT(static_cast<std::size_t>(o.leg), b->legs.size());
    } else {
      ASSERT_GE(o.stop, 0);
      ASSERT_LT(static_cast<std::size_t>(o.stop), b->stops.size());
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Bundled, DrivePlanScene, ::testing::Values("nine-rooms", "cross-room"));

// ---- The planner in drive mode on built scenes ----

/// A street ([0, 40] x [0, 8], walls 3 m high along both sides) as a cloud, with extra solids.
cloud::PointCloud street_cloud(const std::vector<Box3d>& solids, double side_gap_x0 = -1,
                               double side_gap_x1 = -1) {
  std::vector<Vec3f> pts;
  const double s = 0.05;
  for (double y = s / 2; y < 8; y += s)
    for (double x = s / 2; x < 40; x += s)
      pts.emplace_back(static_cast<float>(x), static_cast<float>(y), 0.0f);
  for (double x = 0; x < 40; x += s)
    for (double z = 0; z <= 3.0; z += s) {
      pts.emplace_back(static_cast<float>(x), -0.05f, static_cast<float>(z));
      if (x < side_gap_x0 || x > side_gap_x1)
        pts.emplace_back(static_cast<float>(x), 8.05f, static_cast<float>(z));
    }
  for (const Box3d& b : solids)
    for (double x = b.min.x(); x <= b.max.x(); x += s)
      for (double y = b.min.y(); y <= b.max.y(); y += s)
        for (double z = b.min.z(); z <= b.max.z(); z += s)
          pts.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
  cloud::PointCloud c;
  c.source = "built street";
  c.points = std::move(pts);
  for (const Vec3f& p : c.points) c.bounds.extend(p.cast<double>());
  return c;
}

Scenario street_scenario(std::vector<Poi> pois) {
  Scenario sc;
  sc.name = "street";
  sc.start = {2.0, 4.0, 0.0};
  sc.pois = std::move(pois);
  sc.sensor.max_range = 12.0;
  return sc;
}

TEST(DrivePlan, APoiSeenOnlyFromAShortStretchIsDrivenPast) {
  // A niche behind the north wall: the wall has a 2.5 m gap at x = 24 .. 26.5, and a second
  // wall 1.5 m behind it; the POI on that back wall is seen only through the gap, from a
  // stretch of the street in front of it.
  auto cloud = street_cloud(
      {Box3d{{23.0, 9.6, 0.0}, {27.5, 9.65, 3.0}}, Box3d{{23.0, 8.05, 0.0}, {23.05, 9.6, 3.0}},
       Box3d{{27.45, 8.05, 0.0}, {27.5, 9.6, 3.0}}},
      24.0, 26.5);
  Scenario sc = street_scenario({{"niche", Vec3d(25.23, 9.62, 1.03)}});
  PlannerOptions o;
  o.observe = ObserveMode::kDrive;
  Planner planner(sc, o);
  auto p = planner.plan(cloud);
  ASSERT_TRUE(p.ok()) << p.status().message();
  ASSERT_TRUE(p->unobserved.empty()) << p->unobserved.front().message;
  ASSERT_EQ(p->observations.size(), 1u);
  const auto& ob = p->observations[0];
  // Seen from in front of the gap (the line through it), and the drive goes there.
  const Vec3d eye = ob.eye - planner.job()->origin;
  EXPECT_GT(eye.x(), 18.0);
  EXPECT_LT(eye.x(), 33.0);
  bool passes = false;
  for (const auto& q : p->drive) passes = passes || (q.x > 23.5 && q.x < 27.0);
  EXPECT_TRUE(passes) << "the drive never passes the niche";
  if (ob.while_driving) {
    EXPECT_TRUE(p->stops.empty());
  } else {
    EXPECT_EQ(p->stops.size(), 1u);
  }
  auto march = visibility::make_voxel_march(*planner.job()->map);
  const auto& map = *planner.job()->map;
  EXPECT_TRUE(march_clear(map, *march, eye, sc.pois[0].position - planner.job()->origin));
}

TEST(DrivePlan, APoiInRangeOfOneSpotOnlyGetsAStop) {
  // A POI 5 m above the sensor's height over the street's middle, the range just over 5 m: it
  // is in range from a disc about 0.55 m across, less than the 1 m between two samples, so no
  // stretch of the drive sees it and the plan must stop there.
  const Vec3d poi(20.02, 4.02, 6.21);  // on a lamp's underside, 5.01 m above the sensor
  const Box3d lamp{{19.9, 3.9, 6.2}, {20.1, 4.1, 6.28}};
  auto cloud = street_cloud({lamp});
  Scenario sc = street_scenario({{"lamp", poi}});
  sc.sensor.max_range = std::sqrt(5.0 * 5.0 + 0.42 * 0.42);
  sc.vehicle.speed = 0.5;
  PlannerOptions o;
  o.observe = ObserveMode::kDrive;
  Planner planner(sc, o);
  auto p = planner.plan(cloud);
  ASSERT_TRUE(p.ok()) << p.status().message();
  ASSERT_TRUE(p->unobserved.empty()) << p->unobserved.front().message;
  ASSERT_EQ(p->observations.size(), 1u);
  EXPECT_FALSE(p->observations[0].while_driving);
  EXPECT_EQ(p->stops.size(), 1u);
  // With a longer range the drive sees it over a stretch, and no stop is left.
  sc.sensor.max_range = 7.0;
  Planner longer(sc, o);
  auto q = longer.plan(street_cloud({lamp}));
  ASSERT_TRUE(q.ok()) << q.status().message();
  ASSERT_EQ(q->observations.size(), 1u);
  EXPECT_TRUE(q->observations[0].while_driving);
  EXPECT_TRUE(q->stops.empty());
}

TEST(DrivePlan, ADistrictIsDrivenThroughItsStreetsWithFewerStopsAndNoLongerDrive) {
  synthetic::DistrictParams dp;
  dp.blocks = 2;
  dp.pois = 30;
  auto d = synthetic::make_district(dp);
  ASSERT_TRUE(d.ok()) << d.status().message();
  cloud::PointCloud cloud;
  cloud.source = "district 2 x 2";
  cloud.points = synthetic::sample_district(*d);
  for (const Vec3f& p : cloud.points) cloud.bounds.extend(p.cast<double>());
  PlannerOptions so;
  so.observe = ObserveMode::kStops;
  Planner stops(d->scenario, so);
  auto a = stops.plan(cloud);
  ASSERT_TRUE(a.ok()) << a.status().message();
  PlannerOptions dopt;
  dopt.observe = ObserveMode::kDrive;
  Planner drive(d->scenario, dopt);
  auto b = drive.plan(cloud);
  ASSERT_TRUE(b.ok()) << b.status().message();
  // Every POI the stop-and-go plan observes, with fewer stops and a drive no longer.
  std::set<std::string> seen_b;
  for (const auto& o : b->observations) seen_b.insert(o.poi);
  for (const auto& id : observed_at_stops(*a)) EXPECT_TRUE(seen_b.count(id)) << id;
  EXPECT_LT(b->stops.size(), a->stops.size());
  EXPECT_LE(b->length, a->length + 1e-9);
  // The route goes through pass-by candidates: places chosen for what is seen there in passing.
  ASSERT_GT(b->pass_by_candidates, 0u);
  const auto& vps = drive.job()->viewpoints->viewpoints;
  std::size_t through = 0;
  for (const auto& pb : b->pass_by)
    through +=
        vps[static_cast<std::size_t>(pb.viewpoint)].kind == visibility::ViewpointKind::kPassBy;
  EXPECT_GT(through, 0u);
  // Every observation in range and clear by the reference voxel march.
  const auto& job = *drive.job();
  auto march = visibility::make_voxel_march(*job.map);
  std::map<std::string, Vec3d> poi_at;
  for (const auto& p : d->scenario.pois) poi_at[p.id] = p.position - job.origin;
  for (const auto& o : b->observations) {
    const Vec3d eye = o.eye - job.origin;
    EXPECT_LE((poi_at.at(o.poi) - eye).norm(), d->scenario.sensor.max_range + 1e-6) << o.poi;
    EXPECT_TRUE(march_clear(*job.map, *march, eye, poi_at.at(o.poi))) << o.poi;
  }
  // Without the pass-by candidates the tour is the stop model's, stops dropped by the credit.
  dopt.pass_by = false;
  Planner plain(d->scenario, dopt);
  auto c = plain.plan(cloud);
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->pass_by_candidates, 0u);
  EXPECT_EQ(c->stop_and_go_stops, a->stops.size());
  EXPECT_NEAR(c->stop_and_go_length, a->length, 1e-9);
}

}  // namespace
}  // namespace scantour
