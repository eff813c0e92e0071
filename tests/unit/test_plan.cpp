// scantour::Planner end to end on the synthetic scenes, checked independently of the planner's
// own code: the drive against the grid cells under the footprint, the observations against the
// analytic walls, and reproducibility.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "scantour/cloud/cloud.hpp"
#include "scantour/density/navigability.hpp"
#include "scantour/io/plan_files.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/motion/hybrid_astar.hpp"
#include "scantour/motion/smoother.hpp"
#include "scantour/planner/planner.hpp"
#include "scantour/revisit/ekf_slam.hpp"
#include "scantour/revisit/plan.hpp"
#include "scantour/revisit/study.hpp"
#include "scantour/revisit/vlu.hpp"
#include "scantour/studies/revisit_study.hpp"
#include "scantour/synthetic/district.hpp"
#include "scantour/synthetic/scenes.hpp"
#include "scantour/tour/atsp.hpp"
#include "scantour/tour/search.hpp"
#include "scantour/tour/solvers.hpp"
#include "scantour/visibility/drive_observation.hpp"
#include "scantour/visibility/occlusion.hpp"
#include "scantour/visibility/viewpoints.hpp"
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
    ASSERT_TRUE(io::write_plan(*plan, *planner.job(), dir, io::Overwrite::kNo).ok());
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
  for (const char* f : {"plan.json", "waypoints.csv", "plan.gpkg", "plan.png", "plan.svg"}) {
    const std::string a = test::read_bytes(tmp.file("t1/") + f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == test::read_bytes(tmp.file("t2/") + f))
        << f << " differs between 1 and 2 threads";
  }
  // The scene is not georeferenced: no GeoJSON (GIS tools would read it as WGS 84), no GPX.
  for (const auto& e : std::filesystem::directory_iterator(tmp.file("t1"))) {
    EXPECT_NE(e.path().extension(), ".geojson") << e.path();
    EXPECT_NE(e.path().extension(), ".gpx") << e.path();
  }
}

// A georeferenced drive-by plan: route.geojson holds LineStrings only, stops.geojson and
// observations.geojson Points only, so that GDAL's ogr2ogr writes each to a Shapefile (run when
// gdal-bin is installed; tools/install-deps.sh installs it).
TEST(Plan, GeoJsonFilesHoldOneGeometryTypeEachAndOgr2ogrWritesThemToShapefiles) {
  test::TempDir tmp;
  test::write_bytes(tmp.file("geo.yaml"),
                    test::read_bytes(ds("nine-rooms.scenario.yaml")) + "epsg: 32632\n");
  const std::string out = tmp.file("out");
  const std::string cmd = std::string(SCANTOUR_CLI) + " -q plan " + ds("nine-rooms.ply") +
                          " --scenario " + tmp.file("geo.yaml") + " --observe drive -o " + out +
                          " 2>" + tmp.file("e.txt");
  ASSERT_EQ(std::system(cmd.c_str()), 0) << test::read_bytes(tmp.file("e.txt"));
  const std::vector<std::pair<std::string, std::string>> files = {
      {"route", "LineString"}, {"stops", "Point"}, {"observations", "Point"}};
  for (const auto& [name, type] : files) {
    const auto geo = nlohmann::json::parse(test::read_bytes(out + "/" + name + ".geojson"));
    ASSERT_FALSE(geo["features"].empty()) << name;
    for (const auto& f : geo["features"]) EXPECT_EQ(f["geometry"]["type"], type) << name;
  }
  const auto stops = nlohmann::json::parse(test::read_bytes(out + "/stops.geojson"));
  EXPECT_EQ(stops["features"][0]["properties"]["kind"], "start");
  if (std::system("command -v ogr2ogr >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "ogr2ogr (gdal-bin) is not installed";
  for (const auto& [name, type] : files) {
    const std::string shp = tmp.file("shp_" + name);
    const std::string conv = "ogr2ogr -f \"ESRI Shapefile\" " + shp + " " + out + "/" + name +
                             ".geojson >" + tmp.file("o.txt") + " 2>&1";
    EXPECT_EQ(std::system(conv.c_str()), 0) << name << ": " << test::read_bytes(tmp.file("o.txt"));
    const std::string info = "ogrinfo -so " + shp + " >" + tmp.file("i.txt") + " 2>&1";
    EXPECT_EQ(std::system(info.c_str()), 0) << name;
    EXPECT_NE(
        test::read_bytes(tmp.file("i.txt")).find(type == "Point" ? "(Point)" : "(Line String)"),
        std::string::npos)
        << name << ": " << test::read_bytes(tmp.file("i.txt"));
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

/// Ground distance between two nearby WGS 84 points from the ellipsoid's local radii (meridian
/// and prime vertical): independent of PROJ.
double ground_distance_m(double lon1, double lat1, double lon2, double lat2) {
  constexpr double kA = 6378137.0, kF = 1.0 / 298.257223563, kDeg = M_PI / 180.0;
  const double e2 = kF * (2 - kF), phi = 0.5 * (lat1 + lat2) * kDeg;
  const double w = 1.0 - e2 * std::sin(phi) * std::sin(phi);
  const double m = kA * (1 - e2) / std::pow(w, 1.5), n = kA / std::sqrt(w);
  return std::hypot((lat2 - lat1) * kDeg * m, (lon2 - lon1) * kDeg * n * std::cos(phi));
}

TEST(Plan, GeoreferencedScenarioWritesWgs84GeoJsonAndGpx) {
  // The cross room moved into UTM zone 32N, its centre on the zone's central meridian (9 deg E,
  // easting 500000) at northing 5400000 (about 48.75 deg N), written as double-precision text.
  test::TempDir tmp;
  const Vec3d shift(500000.0, 5400000.0, 300.0);
  auto cloud = cloud::load_cloud(ds("cross-room.pcd"));
  ASSERT_TRUE(cloud.ok());
  std::string xyz;
  char line[128];
  for (const Vec3f& p : cloud->points) {
    const Vec3d q = cloud->origin + p.cast<double>() + shift;
    std::snprintf(line, sizeof line, "%.4f %.4f %.4f\n", q.x(), q.y(), q.z());
    xyz += line;
  }
  test::write_bytes(tmp.file("utm.xyz"), xyz);
  auto sc = io::read_scenario(ds("cross-room.scenario.yaml"));
  ASSERT_TRUE(sc.ok());
  sc->epsg = 32632;
  sc->start.x += shift.x();
  sc->start.y += shift.y();
  for (auto& q : sc->pois) q.position += shift;
  test::write_bytes(tmp.file("utm.yaml"), io::format_scenario(*sc));
  const std::string cmd = std::string(SCANTOUR_CLI) + " -q plan " + tmp.file("utm.xyz") +
                          " --scenario " + tmp.file("utm.yaml") + " -o " + tmp.file("out") + " 2>" +
                          tmp.file("e.txt");
  ASSERT_EQ(std::system(cmd.c_str()), 0) << test::read_bytes(tmp.file("e.txt"));
  const auto plan = nlohmann::json::parse(test::read_bytes(tmp.file("out/plan.json")));
  const auto geo = nlohmann::json::parse(test::read_bytes(tmp.file("out/route.geojson")));
  EXPECT_FALSE(geo.contains("crs"));  // RFC 7946 has none: WGS 84 it is
  const auto& line_coords = geo["features"][0]["geometry"]["coordinates"];
  const auto& drive = plan["drive"];
  ASSERT_EQ(line_coords.size(), drive.size());
  // Independent checks: lon/lat in range near 9 E, 48.75 N; the easting's sign of offset from
  // the central meridian is the longitude's; distances agree with the UTM ones times the scale
  // (0.9996 on the central meridian; within 1e-4 a few metres off it).
  for (std::size_t i = 0; i < drive.size(); ++i) {
    const double lon = line_coords[i][0], lat = line_coords[i][1];
    EXPECT_NEAR(lon, 9.0, 0.01);
    EXPECT_NEAR(lat, 48.75, 0.01);
    const double e = drive[i][0].get<double>() - 500000.0;
    if (std::abs(e) > 0.5) {
      EXPECT_EQ(e > 0, lon > 9.0) << i;
    }
  }
  for (std::size_t i = 10; i < drive.size(); i += 10) {
    const double utm = std::hypot(drive[i][0].get<double>() - drive[i - 10][0].get<double>(),
                                  drive[i][1].get<double>() - drive[i - 10][1].get<double>());
    const double ground = ground_distance_m(line_coords[i - 10][0], line_coords[i - 10][1],
                                            line_coords[i][0], line_coords[i][1]);
    if (utm > 0.5) {
      EXPECT_NEAR(ground / (utm / 0.9996), 1.0, 1e-4) << i;
    }
  }
  const std::string gpx = test::read_bytes(tmp.file("out/route.gpx"));
  EXPECT_NE(gpx.find("<gpx version=\"1.1\""), std::string::npos);
  std::size_t wpts = 0, trkpts = 0;
  for (std::size_t at = 0; (at = gpx.find("<wpt ", at)) != std::string::npos; ++at) ++wpts;
  for (std::size_t at = 0; (at = gpx.find("<trkpt ", at)) != std::string::npos; ++at) ++trkpts;
  EXPECT_EQ(wpts, plan["stops"].size());
  EXPECT_GE(trkpts, drive.size());  // each gear change repeats one point
}

TEST(Plan, BadEpsgCodesAreRefusedBeforeAnyWork) {
  test::TempDir tmp;
  for (const char* code : {"4326", "2229", "999999"}) {  // geographic, US feet, unknown
    std::string sc = test::read_bytes(ds("cross-room.scenario.yaml"));
    sc += std::string("epsg: ") + code + "\n";
    test::write_bytes(tmp.file("s.yaml"), sc);
    const std::string cmd = std::string(SCANTOUR_CLI) + " plan " + ds("cross-room.ply") +
                            " --scenario " + tmp.file("s.yaml") + " -o " + tmp.file("out") +
                            " >/dev/null 2>" + tmp.file("e.txt");
    const int st = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(st));
    EXPECT_EQ(WEXITSTATUS(st), 1) << code;
    const std::string err = test::read_bytes(tmp.file("e.txt"));
    EXPECT_NE(err.find(std::string("EPSG:") + code), std::string::npos) << err;
    // The error names the scenario's file and line, not its `name:`.
    EXPECT_NE(err.find(tmp.file("s.yaml") + ":"), std::string::npos) << err;
    EXPECT_EQ(err.find("cross-room: epsg"), std::string::npos) << err;
    EXPECT_FALSE(std::filesystem::exists(tmp.file("out/plan.json"))) << code;
  }
}

struct RealScan {
  std::string name, scan, scenario;
  std::optional<double> resolution;
};

void PrintTo(const RealScan& rs, std::ostream* os) {
  *os << rs.name;
}

class RealScanPlan : public ::testing::TestWithParam<RealScan> {};

// The office floor and a street, from ../shared: the CLI's exit code and files, then the same
// plan through the library, checked independently (footprints on free cells, sight lines by the
// reference voxel march, not the Embree scene the planner used).
TEST_P(RealScanPlan, DriveIsDrivableAndEveryObservationIsReal) {
  const RealScan& rs = GetParam();
  if (!std::filesystem::exists(rs.scan)) GTEST_SKIP() << rs.scan << " is absent (../shared)";
  auto sc = io::read_scenario(ds(rs.scenario));
  ASSERT_TRUE(sc.ok()) << sc.status().message();
  test::TempDir tmp;
  std::string cmd = std::string(SCANTOUR_CLI) + " -q plan " + rs.scan + " --scenario " +
                    ds(rs.scenario) + " -o " + tmp.file("cli");
  if (rs.resolution) cmd += " --resolution " + std::to_string(*rs.resolution);
  const int st = std::system((cmd + " 2>" + tmp.file("e.txt")).c_str());
  ASSERT_TRUE(WIFEXITED(st));
  ASSERT_TRUE(WEXITSTATUS(st) == 0 || WEXITSTATUS(st) == 3) << test::read_bytes(tmp.file("e.txt"));
  const std::string cli_plan = test::read_bytes(tmp.file("cli/plan.json"));
  ASSERT_FALSE(cli_plan.empty());

  PlannerOptions po;
  po.resolution = rs.resolution;
  Planner planner(*sc, po);
  auto plan = planner.plan(rs.scan);
  ASSERT_TRUE(plan.ok()) << plan.status().message();
  EXPECT_EQ(io::plan_json(*plan, *planner.job()), cli_plan) << "library and CLI plans differ";
  EXPECT_EQ(WEXITSTATUS(st) == 0, plan->complete());
  ASSERT_GE(plan->stops.size(), 2u);
  const auto& job = *planner.job();
  for (std::size_t i = 0; i < plan->drive.size(); ++i)
    ASSERT_TRUE(footprint_free(*job.grid, sc->vehicle, plan->drive[i])) << "pose " << i;
  const auto march = visibility::make_voxel_march(*job.map);
  std::set<std::string> observed;
  for (const auto& stop : plan->stops)
    for (const auto& id : stop.observes) {
      observed.insert(id);
      const auto it =
          std::find_if(sc->pois.begin(), sc->pois.end(), [&](const Poi& p) { return p.id == id; });
      ASSERT_NE(it, sc->pois.end());
      const Vec3d eye = stop.sensor - job.origin, poi = it->position - job.origin;
      const double dist = (poi - eye).norm();
      EXPECT_LE(dist, sc->sensor.max_range + 1e-6) << id;
      // The planner's rule: a sight line reaches the POI's voxel (see sight_lines; the default
      // surface tolerance, one voxel).
      visibility::Segment segs[2];
      const int n = visibility::sight_lines(eye, poi, job.map->resolution(),
                                            job.map->is_occupied(job.map->voxel_of(poi)),
                                            job.map->resolution(), segs);
      std::uint8_t blocked[2] = {1, 1};
      march->occluded({segs, static_cast<std::size_t>(n)}, {blocked, static_cast<std::size_t>(n)});
      EXPECT_TRUE(blocked[0] == 0 || (n == 2 && blocked[1] == 0))
          << id << " is not visible from its stop by the voxel march";
    }
  // Every POI is observed or listed with its reason.
  EXPECT_EQ(observed.size() + plan->unobserved.size(), sc->pois.size());
  for (const auto& u : plan->unobserved) EXPECT_STRNE(to_string(u.reason), "?") << u.id;
}

INSTANTIATE_TEST_SUITE_P(
    Shared, RealScanPlan,
    ::testing::Values(RealScan{"fr079_office_floor",
                               std::string(SCANTOUR_SHARED_DIR) +
                                   "/data/real/fr079-corridor/geb079_occupied_voxels.pcd",
                               "fr079.scenario.yaml", 0.1},
                      RealScan{"kitti00_street",
                               std::string(SCANTOUR_SHARED_DIR) +
                                   "/data/real/kitti00/frames0-5_merged_voxel10cm.pcd",
                               "kitti00.scenario.yaml", std::nullopt}),
    [](const auto& param_info) { return param_info.param.name; });

TEST(Plan, OptionsAreValidated) {
  PlannerOptions po;
  po.threads = 0;
  EXPECT_FALSE(po.validate().ok());
  po = {};
  po.arc_seconds = -1;
  EXPECT_NE(po.validate().message().find("arc_seconds"), std::string::npos);
}

/// `T{}` validates; `T{}` with `spoil` applied is refused with a message containing `names`.
template <class T>
void defaults_validate_and_one_bad_value_is_named(const char* type, std::function<void(T&)> spoil,
                                                  const std::string& names) {
  const T good{};
  const Status ok = good.validate();
  EXPECT_TRUE(ok.ok()) << type << ": " << ok.message();
  T bad{};
  spoil(bad);
  const Status st = bad.validate();
  EXPECT_FALSE(st.ok()) << type;
  EXPECT_NE(st.message().find(names), std::string::npos) << type << ": " << st.message();
}

TEST(Options, EveryOptionsStructsDefaultsValidateAndABadValueIsNamed) {
  using planner::MapJobOptions;
  defaults_validate_and_one_bad_value_is_named<PlannerOptions>(
      "PlannerOptions", [](auto& o) { o.tour_seconds = 0; }, "tour_seconds");
  defaults_validate_and_one_bad_value_is_named<PlannerOptions>(
      "PlannerOptions", [](auto& o) { o.prove_seconds = -1.0; }, "prove_seconds");
  // The structs PlannerOptions holds are validated through it, and name the option.
  defaults_validate_and_one_bad_value_is_named<PlannerOptions>(
      "PlannerOptions.hybrid_astar", [](auto& o) { o.hybrid_astar.heading_bins = 3; },
      "heading_bins");
  defaults_validate_and_one_bad_value_is_named<PlannerOptions>(
      "PlannerOptions.smoothing", [](auto& o) { o.smoothing.rounds = 0; }, "rounds");
  defaults_validate_and_one_bad_value_is_named<PlannerOptions>(
      "PlannerOptions.clean", [](auto& o) { o.clean.voxel_size = -1.0; }, "voxel size");
  defaults_validate_and_one_bad_value_is_named<PlannerOptions>(
      "PlannerOptions (search)", [](auto& o) { o.threads = 300; }, "threads");
  defaults_validate_and_one_bad_value_is_named<motion::HybridAStarOptions>(
      "HybridAStarOptions", [](auto& o) { o.steer_factor = 0.5; }, "steer_factor");
  defaults_validate_and_one_bad_value_is_named<MapJobOptions>(
      "MapJobOptions", [](auto& o) { o.stride = 0; }, "stride");
  defaults_validate_and_one_bad_value_is_named<tour::ExhaustiveOptions>(
      "ExhaustiveOptions",
      [](auto& o) {
        o.incumbent = {0, 2};
      },
      "incumbent");
  defaults_validate_and_one_bad_value_is_named<tour::SearchOptions>(
      "SearchOptions", [](auto& o) { o.neighbours = 1; }, "neighbours");
  defaults_validate_and_one_bad_value_is_named<tour::GaOptions>(
      "GaOptions", [](auto& o) { o.population = 5; }, "population");
  defaults_validate_and_one_bad_value_is_named<tour::LocalOptions>(
      "LocalOptions", [](auto& o) { o.restarts = -1; }, "restarts");
  defaults_validate_and_one_bad_value_is_named<motion::SmootherOptions>(
      "SmootherOptions", [](auto& o) { o.rounds = 0; }, "rounds");
  defaults_validate_and_one_bad_value_is_named<cloud::CleanOptions>(
      "CleanOptions", [](auto& o) { o.voxel_size = -1.0; }, "voxel size");
  defaults_validate_and_one_bad_value_is_named<density::NavigabilityOptions>(
      "NavigabilityOptions", [](auto& o) { o.vehicle_height = 0; }, "vehicle height");
  defaults_validate_and_one_bad_value_is_named<visibility::ViewpointOptions>(
      "ViewpointOptions", [](auto& o) { o.max_range = -1; }, "max range");
  defaults_validate_and_one_bad_value_is_named<visibility::DriveObservationOptions>(
      "DriveObservationOptions", [](auto& o) { o.max_range = -1; }, "max_range");
  defaults_validate_and_one_bad_value_is_named<synthetic::DistrictParams>(
      "DistrictParams", [](auto& o) { o.blocks = 0; }, "blocks");
  defaults_validate_and_one_bad_value_is_named<revisit::VluOptions>(
      "VluOptions", [](auto& o) { o.resolution = 0; }, "resolution");
  defaults_validate_and_one_bad_value_is_named<revisit::StudyOptions>(
      "StudyOptions", [](auto& o) { o.states = 0; }, "states");
  defaults_validate_and_one_bad_value_is_named<revisit::ConsistencyOptions>(
      "ConsistencyOptions", [](auto& o) { o.runs = 1; }, "runs");
  defaults_validate_and_one_bad_value_is_named<revisit::CostMatrixOptions>(
      "CostMatrixOptions", [](auto& o) { o.margin = -1; }, "margin");
  defaults_validate_and_one_bad_value_is_named<revisit::WorldOptions>(
      "WorldOptions", [](auto& o) { o.spacing = 0; }, "spacing");
  defaults_validate_and_one_bad_value_is_named<revisit::SlamConfig>(
      "SlamConfig", [](auto& o) { o.dt = 0; }, "dt");
  // The revisit study needs its output folder: the defaults name it.
  const Status study = studies::RevisitStudyOptions{}.validate();
  EXPECT_NE(study.message().find("output folder"), std::string::npos) << study.message();
}

TEST(Plan, ABriefReportSaysWhatThePlanIs) {
  Plan p;
  p.method = PlannerOptions::Method::kOurs;
  p.tour_status = tour::TourStatus::kOptimal;
  p.proof.ran = true;
  p.proof.status = tour::TourStatus::kOptimal;
  p.stops.resize(3);
  p.length = 42.5;
  p.cost = 50.0;
  p.bound = 50.0;
  p.gap = 0.0;
  p.pois = 7;
  p.unobserved.push_back({"p7", UnobservedReason::kOccluded, "behind a wall"});
  p.arcs_planned = 12;
  p.seconds.total = 1.25;
  EXPECT_EQ(p.summary().brief_report(),
            "partial plan (ours): 3 stops, 42.50 m, cost 50.00, tour optimal (proved), gap "
            "0.00%, 6/7 POIs observed, 12 arcs, 1.25 s");
  EXPECT_EQ(p.summary().brief_report().find('\n'), std::string::npos);
  EXPECT_STREQ(to_string(UnobservedReason::kTimeLimit), "time_limit");
  EXPECT_STREQ(to_string(PlannerOptions::Method::kPaper), "paper");
}

TEST(Plan, AContradictionIsAnInternalErrorNamingItsNumbers) {
  // Issue 28: a plan whose cost is below its bound, whose gap is another cost's, that says
  // optimal with a gap, or whose tour stage ran out of time with another status than
  // budget_spent, is a bug; check_consistency names the numbers, and write_plan writes nothing.
  Plan p;
  p.tour_status = tour::TourStatus::kLocalOptimum;
  p.legs.resize(3);
  p.cost = 200.0;
  p.bound = 150.0;
  p.gap = 0.25;
  EXPECT_TRUE(check_consistency(p).ok()) << check_consistency(p).message();
  auto refused = [](const Plan& q, std::vector<std::string> names) {
    const Status s = check_consistency(q);
    EXPECT_EQ(s.code(), StatusCode::kInternal) << s.message();
    for (const auto& n : names) EXPECT_NE(s.message().find(n), std::string::npos) << s.message();
  };
  Plan below = p;
  below.bound = 200.5;
  below.gap = 0.0;
  refused(below, {"200", "200.5", "below"});
  Plan other_gap = p;
  other_gap.gap = 0.125;
  refused(other_gap, {"0.125", "0.25", "200", "150"});
  Plan optimal = p;
  optimal.tour_status = tour::TourStatus::kOptimal;
  refused(optimal, {"optimal", "200", "150"});
  Plan cut = p;
  cut.time_limit_hit = "tour";
  refused(cut, {"time_limit_hit", "local_optimum"});
  cut.tour_status = tour::TourStatus::kBudgetSpent;
  EXPECT_TRUE(check_consistency(cut).ok());
  cut.time_limit_hit = "smoothing";  // a later stage: the tour's status stands
  cut.tour_status = tour::TourStatus::kLocalOptimum;
  EXPECT_TRUE(check_consistency(cut).ok());
  // Drive-by: the bound bounds the stop-and-go tour's cost, which the drive may undercut.
  Plan drive = p;
  drive.observe = ObserveMode::kDrive;
  drive.cost = 140.0;
  drive.stop_and_go_cost = 200.0;
  EXPECT_TRUE(check_consistency(drive).ok()) << check_consistency(drive).message();
  drive.gap = (140.0 - 150.0) / 140.0;  // the gap of the drive's cost
  refused(drive, {"stop-and-go", "200"});
  drive.stop_and_go_cost = 0.0;  // not set
  drive.gap = 0.25;
  refused(drive, {"stop-and-go", "150"});
  // No tour: nothing to bound.
  Plan none;
  EXPECT_TRUE(check_consistency(none).ok());
  // Nothing of a contradictory plan is written.
  test::TempDir tmp;
  const planner::MapJob job;
  const Status w = io::write_plan(below, job, tmp.file("out"), io::Overwrite::kNo, {});
  EXPECT_EQ(w.code(), StatusCode::kInternal) << w.message();
  EXPECT_FALSE(std::filesystem::exists(tmp.file("out")));
  // A drive-by plan's brief report names the gap as its stop-and-go tour's.
  drive.stop_and_go_cost = 200.0;
  EXPECT_NE(drive.summary().brief_report().find("stop-and-go gap 25.00%"), std::string::npos)
      << drive.summary().brief_report();
}

TEST(Plan, APlanCancelledFromAnotherThreadSaysSoQuickly) {
  auto sc = io::read_scenario(ds("nine-rooms.scenario.yaml"));
  ASSERT_TRUE(sc.ok());
  Planner planner(*sc, PlannerOptions{});
  std::atomic<bool> in_tour{false};
  planner.set_progress_report([&](const ProgressReport& r) {
    if (r.stage == "tour") in_tour.store(true);
    return true;
  });
  std::chrono::steady_clock::time_point cancelled_at;
  std::thread canceller([&] {
    while (!in_tour.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    cancelled_at = std::chrono::steady_clock::now();
    planner.cancel();
  });
  auto plan = planner.plan(ds("nine-rooms.ply"));
  const auto returned_at = std::chrono::steady_clock::now();
  canceller.join();
  ASSERT_FALSE(plan.ok());
  EXPECT_EQ(plan.status().code(), StatusCode::kCancelled) << plan.status().message();
  EXPECT_TRUE(plan.status().cancelled());
  EXPECT_NE(plan.status().message().find("cancelled"), std::string::npos);
  EXPECT_TRUE(planner.cancelled());
  // The tour stage's searches and arcs check the flag as they go (generous for sanitizers).
  EXPECT_LT(std::chrono::duration<double>(returned_at - cancelled_at).count(), 1.0);
  // Cancelled before it begins: the map job's first check ends it.
  Planner early(*sc, PlannerOptions{});
  early.cancel();
  auto none = early.plan(ds("nine-rooms.ply"));
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.status().code(), StatusCode::kCancelled) << none.status().message();
}

TEST(Plan, AnOccupancyMapInMemoryPlansAsItsFileDoes) {
  const auto scene = synthetic::cross_room();
  auto map = density::OccupancyMap::from_points(synthetic::sample_surfaces(scene),
                                                scene.scenario.map.resolution);
  ASSERT_TRUE(map.ok()) << map.status().message();
  test::TempDir tmp;
  const std::string bt = tmp.file("cross-room.bt");
  test::write_bytes(bt, map->to_bt());
  Planner file(scene.scenario, PlannerOptions{});
  auto a = file.plan(bt);
  ASSERT_TRUE(a.ok()) << a.status().message();
  auto read = density::OccupancyMap::read_bt(bt);
  ASSERT_TRUE(read.ok()) << read.status().message();
  Planner mem(scene.scenario, PlannerOptions{});
  auto b = mem.plan(std::move(read).value(), bt);
  ASSERT_TRUE(b.ok()) << b.status().message();
  EXPECT_EQ(io::plan_json(*a, *file.job()), io::plan_json(*b, *mem.job()));
  EXPECT_GT(b->stops.size(), 0u);
  // The internals' replacements: the plan's tour evaluated again, and its drive.
  std::vector<int> nodes;
  for (const auto& st : b->stops) nodes.push_back(st.viewpoint + 1);
  auto again = mem.evaluate_tour(nodes);
  ASSERT_TRUE(again.ok()) << again.status().message();
  EXPECT_NEAR(again->cost, b->cost, 1e-6 * b->cost);
  auto drive = mem.tour_drive(nodes);
  ASSERT_TRUE(drive.ok());
  EXPECT_FALSE(drive->empty());
  EXPECT_FALSE(mem.evaluate_tour({0}).ok());
  Planner fresh(scene.scenario, PlannerOptions{});
  EXPECT_FALSE(fresh.evaluate_tour(nodes).ok());
}

}  // namespace
}  // namespace scantour

namespace scantour {
namespace {

TEST(Plan, ProgressReportsRiseToDoneAndCancelStopsThePlan) {
  auto sc = io::read_scenario(ds("nine-rooms.scenario.yaml"));
  ASSERT_TRUE(sc.ok());
  Planner planner(*sc, PlannerOptions{});
  std::vector<ProgressReport> seen;
  planner.set_progress_report([&](const ProgressReport& r) {
    seen.push_back(r);
    return true;
  });
  auto plan = planner.plan(ds("nine-rooms.ply"));
  ASSERT_TRUE(plan.ok()) << plan.status().message();
  ASSERT_FALSE(seen.empty());
  for (std::size_t k = 1; k < seen.size(); ++k) {
    EXPECT_GE(seen[k].fraction, seen[k - 1].fraction) << seen[k].stage;
    EXPECT_GE(seen[k].stage_fraction, 0.0);
    EXPECT_LE(seen[k].stage_fraction, 1.0);
  }
  EXPECT_EQ(seen.back().stage, "done");
  EXPECT_DOUBLE_EQ(seen.back().fraction, 1.0);
  std::set<std::string> stages;
  for (const auto& r : seen) stages.insert(r.stage);
  for (const char* s : {"load", "map", "visibility", "tour", "drive", "done"})
    EXPECT_TRUE(stages.count(s)) << s;
  EXPECT_EQ(stages.count("proof") > 0, plan->proof.ran);
  // Within the tour stage the search itself reports (a detail line; a time estimate only once
  // a phase has run long enough to make one, never as it starts).
  EXPECT_TRUE(std::any_of(seen.begin(), seen.end(), [](const ProgressReport& r) {
    return r.stage == "tour" && !r.detail.empty();
  }));
  for (const auto& r : seen)
    if (r.seconds_left) {
      EXPECT_GE(*r.seconds_left, 0.0);
    }
  if (plan->proof.ran) {
    EXPECT_GT(plan->seconds.proof, 0.0);
  }
  EXPECT_LE(plan->seconds.tour + plan->seconds.proof, plan->seconds.total);
  // plan.png's title: stops, length, status, gap.
  const io::MapDrawing d = io::plan_drawing(*plan, *planner.job());
  EXPECT_NE(d.title.find(std::to_string(plan->stops.size()) + " stops"), std::string::npos)
      << d.title;
  EXPECT_NE(d.title.find(plan->complete() ? "complete" : "partial"), std::string::npos) << d.title;
  char length[32];
  std::snprintf(length, sizeof length, "%.1f m", plan->length);
  EXPECT_NE(d.title.find(length), std::string::npos) << d.title;
  EXPECT_NE(d.subtitle.find(tour::to_string(plan->tour_status)), std::string::npos) << d.subtitle;
  EXPECT_NE(d.subtitle.find("gap "), std::string::npos) << d.subtitle;
  EXPECT_EQ(d.stops.size(), plan->stops.size());
  EXPECT_FALSE(d.reachable.empty());

  // Returning false from inside the tour stage cancels the plan.
  Planner stopped(*sc, PlannerOptions{});
  stopped.set_progress_report([](const ProgressReport& r) { return r.stage != "tour"; });
  auto none = stopped.plan(ds("nine-rooms.ply"));
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.status().code(), StatusCode::kCancelled);
  EXPECT_NE(none.status().message().find("cancelled"), std::string::npos);
}

TEST(Plan, ACloudInMemoryPlansAsItsFileDoes) {
  // The bundled file is `scantour dataset`'s output: generated in memory, the same plan.
  const auto scene = synthetic::cross_room();
  cloud::PointCloud c;
  c.source = "cross-room.ply";
  c.points = synthetic::sample_surfaces(scene);
  for (const Vec3f& p : c.points) c.bounds.extend(p.cast<double>());
  Planner mem(scene.scenario, PlannerOptions{});
  auto a = mem.plan(c);
  ASSERT_TRUE(a.ok()) << a.status().message();
  Planner file(scene.scenario, PlannerOptions{});
  auto b = file.plan(ds("cross-room.ply"));
  ASSERT_TRUE(b.ok()) << b.status().message();
  auto ja = nlohmann::json::parse(io::plan_json(*a, *mem.job()));
  auto jb = nlohmann::json::parse(io::plan_json(*b, *file.job()));
  ja.erase("scan");
  jb.erase("scan");
  EXPECT_EQ(ja, jb);
  EXPECT_GT(a->stops.size(), 0u);
}

TEST(Plan, AStartOffNavigableGroundKeepsTheMapsInTheJob) {
  auto sc = io::read_scenario(ds("cross-room.scenario.yaml"));
  ASSERT_TRUE(sc.ok());
  sc->start.x = 0.0;  // the crossing of the two walls
  sc->start.y = 0.0;
  Planner planner(*sc, PlannerOptions{});
  auto plan = planner.plan(ds("cross-room.ply"));
  ASSERT_FALSE(plan.ok());
  EXPECT_NE(plan.status().message().find("nearest navigable cells"), std::string::npos)
      << plan.status().message();
  ASSERT_NE(planner.job(), nullptr);
  const auto& job = *planner.job();
  ASSERT_TRUE(job.grid.has_value());
  EXPECT_FALSE(job.viewpoints.has_value());
  ASSERT_FALSE(job.start_suggestions.empty());
  // Every suggestion is a cell the vehicle can stand on, and the first is the nearest such.
  const auto& g = *job.grid;
  const Vec2d start(sc->start.x, sc->start.y);
  for (const Vec2d& p : job.start_suggestions) {
    const auto cell = g.geometry().cell_of(p.x(), p.y());
    ASSERT_TRUE(cell);
    EXPECT_TRUE(g.standable(cell->first, cell->second));
    EXPECT_TRUE(g.passable(cell->first, cell->second));
  }
  double nearest = INFINITY;
  for (int j = 0; j < g.geometry().height; ++j)
    for (int i = 0; i < g.geometry().width; ++i)
      if (g.standable(i, j) && g.passable(i, j))
        nearest = std::min(nearest, (g.geometry().center(i, j) - start).norm());
  EXPECT_NEAR((job.start_suggestions[0] - start).norm(), nearest, 1e-9);
  const io::MapDrawing d = io::map_drawing(job);
  EXPECT_EQ(d.marks.size(), job.start_suggestions.size());
  EXPECT_TRUE(d.reachable.empty());
}

}  // namespace
}  // namespace scantour
