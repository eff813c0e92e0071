// plan.gpkg, GPX heights and compass headings (issue 27, item 3): the GeoPackage's layers read
// back with OGR and checked against plan.json; GDAL's own tools (ogrinfo, ogr2ogr to Shapefile
// and to GeoJSON) read every layer of it and of the split GeoJSON files when gdal-bin is
// installed; a plan in a local frame writes no file that GDAL reads as WGS 84.

#include <gdal.h>
#include <gtest/gtest.h>
#include <ogr_api.h>
#include <ogr_srs_api.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "../../src/io/plan_layers.hpp"
#include "scantour/io/plan_files.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/planner/planner.hpp"
#include "test_helpers.hpp"

namespace scantour {
namespace {

using nlohmann::json;

const std::vector<std::string> kLayers = {"route", "stops", "pois", "observations", "start"};

/// Plans the bundled cross room (`observe`, `epsg`, stop_seconds) once and writes its files into
/// DIR, and again into DIR_again.
struct Written {
  std::string dir;
  json plan;
  Scenario scenario;
};

Written plan_cross_room(const test::TempDir& tmp, const std::string& name, ObserveMode observe,
                        std::optional<int> epsg, double stop_seconds) {
  auto sc = io::read_scenario(test::dataset("cross-room.scenario.yaml"));
  EXPECT_TRUE(sc.ok()) << sc.status().message();
  sc->observe = observe;
  sc->epsg = epsg;
  sc->time.stop_seconds = stop_seconds;
  planner::Planner planner(*sc, planner::PlannerOptions{});
  auto plan = planner.plan(test::dataset("cross-room.ply"));
  EXPECT_TRUE(plan.ok()) << plan.status().message();
  Written w{tmp.file(name), {}, *sc};
  for (const std::string& dir : {w.dir, w.dir + "_again"}) {
    const Status s = io::write_plan(*plan, *planner.job(), dir, io::Overwrite::kNo);
    EXPECT_TRUE(s.ok()) << s.message();
  }
  w.plan = json::parse(test::read_bytes(w.dir + "/plan.json"));
  return w;
}

struct CloseDataset {
  void operator()(void* ds) const { GDALClose(ds); }
};
using Dataset = std::unique_ptr<void, CloseDataset>;

Dataset open_vector(const std::string& path) {
  GDALAllRegister();
  return Dataset(
      GDALOpenEx(path.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
}

/// One feature as OGR reads it: its fields by name (as text; "" when null) and its points.
struct Read {
  std::map<std::string, std::string> field;
  std::map<std::string, bool> null;
  std::vector<Vec3d> points;
};

std::vector<Read> read_layer(void* ds, const std::string& name) {
  OGRLayerH layer = GDALDatasetGetLayerByName(ds, name.c_str());
  std::vector<Read> out;
  if (!layer) return out;
  OGRFeatureDefnH defn = OGR_L_GetLayerDefn(layer);
  OGR_L_ResetReading(layer);
  while (OGRFeatureH f = OGR_L_GetNextFeature(layer)) {
    Read r;
    for (int i = 0; i < OGR_FD_GetFieldCount(defn); ++i) {
      const std::string field = OGR_Fld_GetNameRef(OGR_FD_GetFieldDefn(defn, i));
      r.null[field] = !OGR_F_IsFieldSetAndNotNull(f, i);
      r.field[field] = r.null[field] ? "" : OGR_F_GetFieldAsString(f, i);
    }
    if (OGRGeometryH g = OGR_F_GetGeometryRef(f))
      for (int i = 0; i < OGR_G_GetPointCount(g); ++i)
        r.points.emplace_back(OGR_G_GetX(g, i), OGR_G_GetY(g, i), OGR_G_GetZ(g, i));
    out.push_back(std::move(r));
    OGR_F_Destroy(f);
  }
  return out;
}

double num(const Read& r, const std::string& field) {
  return std::stod(r.field.at(field));
}

/// A layer's CRS: whether it is geographic, and its authority code ("" when none).
std::pair<bool, std::string> layer_crs(void* ds, const std::string& name) {
  OGRLayerH layer = GDALDatasetGetLayerByName(ds, name.c_str());
  OGRSpatialReferenceH srs = layer ? OGR_L_GetSpatialRef(layer) : nullptr;
  if (!srs) return {false, "none"};
  const char* code = OSRGetAuthorityCode(srs, nullptr);
  return {OSRIsGeographic(srs) != 0, code ? code : ""};
}

bool have_gdal_tools() {
  return std::system("command -v ogrinfo >/dev/null 2>&1 && command -v ogr2ogr >/dev/null 2>&1") ==
         0;
}

/// Runs a shell command; its exit code, and its output (stdout and stderr) in `out`.
int run(const std::string& cmd, const test::TempDir& tmp, std::string& out) {
  const std::string log = tmp.file("tool.txt");
  const int st = std::system((cmd + " >" + log + " 2>&1").c_str());
  out = test::read_bytes(log);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/// `ogrinfo -so -al`'s feature count of each layer of `source`.
std::map<std::string, long> ogrinfo_counts(const std::string& source, const test::TempDir& tmp) {
  std::string out;
  EXPECT_EQ(run("ogrinfo -so -al " + source, tmp, out), 0) << out;
  std::map<std::string, long> counts;
  const std::regex layer("Layer name: (\\S+)"), count("Feature Count: (\\d+)");
  std::string current;
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (std::regex_search(line, m, layer)) current = m[1];
    if (std::regex_search(line, m, count)) counts[current] = std::stol(m[1]);
  }
  return counts;
}

/// ogr2ogr writes `layer` of `source` to GeoJSON (read back here as JSON) and returns its
/// feature count; -1 when it fails.
long ogr2ogr_geojson(const std::string& source, const std::string& layer,
                     const test::TempDir& tmp) {
  const std::string target = tmp.file("ogr_" + layer + ".geojson");
  std::filesystem::remove(target);
  std::string out;
  if (run("ogr2ogr -f GeoJSON " + target + " " + source + " " + layer, tmp, out) != 0) {
    ADD_FAILURE() << layer << ": " << out;
    return -1;
  }
  return static_cast<long>(json::parse(test::read_bytes(target))["features"].size());
}

// A georeferenced drive-by plan: plan.gpkg in the scenario's CRS with its five layers, the
// features where plan.json has them; GDAL's tools read and convert every layer and the split
// GeoJSON files; GPX track points carry the ground's height.
TEST(Gpkg, GeoreferencedLayersMatchPlanJsonAndGdalToolsReadEveryLayer) {
  test::TempDir tmp;
  const Written w = plan_cross_room(tmp, "geo", ObserveMode::kDrive, 32632, 0.0);
  const json& plan = w.plan;
  const std::string gpkg = w.dir + "/plan.gpkg";
  {
    Dataset ds = open_vector(gpkg);
    ASSERT_TRUE(ds) << gpkg;
    ASSERT_EQ(GDALDatasetGetLayerCount(ds.get()), 5);
    for (const auto& name : kLayers) {
      const auto [geographic, code] = layer_crs(ds.get(), name);
      EXPECT_FALSE(geographic) << name;
      EXPECT_EQ(code, "32632") << name;
    }
    std::size_t driving = 0;
    for (const auto& o : plan["observations"]) driving += o["how"] == "drive" ? 1 : 0;
    ASSERT_GT(driving, 0u);  // the cross room's drive-by plan sees its POIs while driving
    EXPECT_EQ(read_layer(ds.get(), "stops").size(), plan["stops"].size());
    EXPECT_EQ(read_layer(ds.get(), "pois").size(), w.scenario.pois.size());
    EXPECT_EQ(read_layer(ds.get(), "start").size(), 1u);
    const auto seen = read_layer(ds.get(), "observations");
    ASSERT_EQ(seen.size(), driving);
    for (const Read& r : seen) {
      ASSERT_EQ(r.points.size(), 2u);
      EXPECT_NEAR((r.points[1] - r.points[0]).norm(), num(r, "range_m"), 1e-6);
    }
    for (const Read& p : read_layer(ds.get(), "pois")) {
      EXPECT_EQ(p.field.at("status"), "observed") << p.field.at("id");
      EXPECT_EQ(p.field.at("how"), "drive") << p.field.at("id");
    }
    // The route: its stretches' vertices are the drive's poses in order (each stretch repeats
    // the pose it starts from), in the scan's coordinates, each of one gear.
    const auto route = read_layer(ds.get(), "route");
    const auto& drive = plan["drive"];
    ASSERT_FALSE(route.empty());
    std::size_t at = 0;
    for (std::size_t k = 0; k < route.size(); ++k) {
      const Read& r = route[k];
      EXPECT_TRUE(r.null.at("shift")) << "no shifts: shift is null";
      if (k > 0) --at;
      for (std::size_t i = 0; i < r.points.size(); ++i, ++at) {
        ASSERT_LT(at, drive.size());
        EXPECT_NEAR(r.points[i].x(), drive[at][0].get<double>(), 1e-9);
        EXPECT_NEAR(r.points[i].y(), drive[at][1].get<double>(), 1e-9);
        EXPECT_LT(std::abs(r.points[i].z()), 0.3) << "the cross room's floor is at z 0";
        if (i > 0) {
          EXPECT_EQ(r.field.at("gear"), drive[at][3] == -1 ? "reverse" : "forward") << at;
        }
      }
    }
    EXPECT_EQ(at, drive.size());
  }
  // The GPX track: every point has its <ele>.
  const std::string gpx = test::read_bytes(w.dir + "/route.gpx");
  const std::regex trkpt("<trkpt [^>]*>(<ele>(-?[0-9.]+)</ele></trkpt>)?");
  std::size_t points = 0, heights = 0;
  for (auto it = std::sregex_iterator(gpx.begin(), gpx.end(), trkpt); it != std::sregex_iterator();
       ++it, ++points)
    if ((*it)[2].matched) {
      ++heights;
      EXPECT_LT(std::abs(std::stod((*it)[2])), 0.3);
    }
  EXPECT_GE(points, plan["drive"].size());
  EXPECT_EQ(heights, points);
  if (!have_gdal_tools()) GTEST_SKIP() << "ogrinfo / ogr2ogr (gdal-bin) are not installed";
  const auto counts = ogrinfo_counts(gpkg, tmp);
  ASSERT_EQ(counts.size(), kLayers.size());
  std::string out;
  const std::string shp = tmp.file("shp");
  ASSERT_EQ(run("ogr2ogr -f \"ESRI Shapefile\" " + shp + " " + gpkg, tmp, out), 0) << out;
  EXPECT_EQ(out.find("aundered"), std::string::npos) << "field names fit a Shapefile: " << out;
  EXPECT_EQ(ogrinfo_counts(shp, tmp), counts);
  for (const auto& name : kLayers) EXPECT_EQ(ogr2ogr_geojson(gpkg, name, tmp), counts.at(name));
  // The split GeoJSON files, each one layer.
  const std::string split = tmp.file("split");
  for (const std::string name : {"route", "stops", "observations"}) {
    const std::string file = w.dir + "/" + name + ".geojson";
    const auto c = ogrinfo_counts(file, tmp);
    ASSERT_EQ(c.size(), 1u) << name;
    EXPECT_GT(c.begin()->second, 0) << name;
    EXPECT_EQ(run("ogr2ogr -f \"ESRI Shapefile\" " + split + " " + file, tmp, out), 0) << out;
    EXPECT_EQ(ogr2ogr_geojson(file, c.begin()->first, tmp), c.begin()->second) << name;
  }
  EXPECT_EQ(ogrinfo_counts(split, tmp).size(), 3u);
}

// A plan in the scan's local frame: plan.gpkg in an engineering CRS (not geographic, not
// EPSG:4326), no other file GDAL opens, and the same bytes when written again. The stops'
// arrival times are the legs' durations and the scan time of the stops before; waypoints.csv's
// heading_deg is arrival_yaw as a compass heading.
TEST(Gpkg, LocalFramePlanIsNotReadAsWgs84AndStopsCarryArrivalsAndHeadings) {
  test::TempDir tmp;
  const double scan_seconds = 7.0;
  const Written w = plan_cross_room(tmp, "local", ObserveMode::kStops, std::nullopt, scan_seconds);
  const json& plan = w.plan;
  ASSERT_GE(plan["stops"].size(), 2u);
  // Every file GDAL opens (waypoints.csv as a table, plan.gpkg): no layer with geometry in a
  // geographic CRS, none with geometry and no CRS (which readers take for WGS 84).
  std::size_t with_geometry = 0;
  for (const auto& e : std::filesystem::directory_iterator(w.dir)) {
    const std::string file = e.path().string();
    Dataset d = open_vector(file);
    for (int i = 0; d && i < GDALDatasetGetLayerCount(d.get()); ++i) {
      OGRLayerH layer = GDALDatasetGetLayer(d.get(), i);
      if (OGR_L_GetGeomType(layer) == wkbNone) continue;
      ++with_geometry;
      OGRSpatialReferenceH srs = OGR_L_GetSpatialRef(layer);
      ASSERT_NE(srs, nullptr) << file << ": a layer with geometry and no CRS";
      EXPECT_FALSE(OSRIsGeographic(srs)) << file;
      const char* code = OSRGetAuthorityCode(srs, nullptr);
      EXPECT_NE(code ? std::string(code) : "", "4326") << file;
    }
  }
  EXPECT_EQ(with_geometry, kLayers.size()) << "plan.gpkg's layers only";
  Dataset ds = open_vector(w.dir + "/plan.gpkg");
  ASSERT_TRUE(ds);
  ASSERT_EQ(GDALDatasetGetLayerCount(ds.get()), 5);
  for (const auto& name : kLayers) {
    const auto [geographic, code] = layer_crs(ds.get(), name);
    EXPECT_FALSE(geographic) << name;
    EXPECT_NE(code, "4326") << name;
    EXPECT_NE(code, "none") << name << " has no CRS (a reader may take WGS 84)";
    OGRSpatialReferenceH srs =
        OGR_L_GetSpatialRef(GDALDatasetGetLayerByName(ds.get(), name.c_str()));
    ASSERT_NE(srs, nullptr);
    EXPECT_TRUE(OSRIsLocal(srs)) << name;
  }
  const auto stops = read_layer(ds.get(), "stops");
  ASSERT_EQ(stops.size(), plan["stops"].size());
  EXPECT_EQ(read_layer(ds.get(), "pois").size(), w.scenario.pois.size());
  EXPECT_TRUE(read_layer(ds.get(), "observations").empty());
  double t = 0.0;
  for (std::size_t k = 0; k < stops.size(); ++k) {
    const json& s = plan["stops"][k];
    t += plan["legs"][k]["duration_s"].get<double>();
    EXPECT_EQ(num(stops[k], "order"), static_cast<double>(k + 1));
    EXPECT_NEAR(num(stops[k], "arrival_s"), t, 1e-6) << k;
    t += scan_seconds;
    ASSERT_EQ(stops[k].points.size(), 1u);
    EXPECT_NEAR(stops[k].points[0].x(), s["x"].get<double>(), 1e-9);
    EXPECT_NEAR(stops[k].points[0].y(), s["y"].get<double>(), 1e-9);
    std::string observes;
    for (const auto& id : s["observes"])
      observes += (observes.empty() ? "" : ",") + id.get<std::string>();
    EXPECT_EQ(stops[k].field.at("observes"), observes);
  }
  // waypoints.csv: heading h (clockwise from north) and yaw (counter-clockwise from east) point
  // the same way: east = sin h = cos yaw, north = cos h = sin yaw.
  std::istringstream csv(test::read_bytes(w.dir + "/waypoints.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "order,x,y,sensor_z,arrival_yaw,heading_deg,observes");
  std::size_t rows = 0;
  while (std::getline(csv, line)) {
    double order, x, y, z, yaw, heading;
    ASSERT_EQ(
        std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf", &order, &x, &y, &z, &yaw, &heading), 6)
        << line;
    EXPECT_GE(heading, 0.0);
    EXPECT_LT(heading, 360.0);
    const double h = heading * M_PI / 180.0;
    EXPECT_NEAR(std::sin(h), std::cos(yaw), 1e-6) << line;
    EXPECT_NEAR(std::cos(h), std::sin(yaw), 1e-6) << line;
    EXPECT_NEAR(num(stops[rows], "heading"), heading, 1e-6);
    ++rows;
  }
  EXPECT_EQ(rows, stops.size());
  ds.reset();
  // The same plan written again: the same bytes (plan.gpkg's date is fixed).
  EXPECT_TRUE(test::read_bytes(w.dir + "/plan.gpkg") ==
              test::read_bytes(w.dir + "_again/plan.gpkg"));
  if (!have_gdal_tools()) GTEST_SKIP() << "ogrinfo (gdal-bin) is not installed";
  std::string out;
  ASSERT_EQ(run("ogrinfo -so " + w.dir + "/plan.gpkg stops", tmp, out), 0) << out;
  EXPECT_NE(out.find("ENGCRS["), std::string::npos) << out;
  EXPECT_EQ(out.find("WGS 84"), std::string::npos) << out;
}

// The layers of a plan made by hand (no planning): a drive-by plan that passes a pass-by node,
// then enters two stops, the second after a leg the time limit left unplanned; one leg drives
// forward, backs up and drives forward again.
TEST(Gpkg, ArrivalsSkipPassByNodesAndStopAtAnUnplannedLegAndStretchesFollowTheGear) {
  planner::MapJob job;  // no grid: heights fall back to the origin's
  job.origin = Vec3d(100.0, 200.0, 10.0);
  job.scenario.time.stop_seconds = 5.0;
  job.scenario.start = {100.0, 200.0, 0.0};
  planner::Plan plan;
  plan.observe = ObserveMode::kDrive;
  // Poses (local): 0 start, 1 the pass-by node, 2..4 forward, reverse, forward to stop 1 at 4,
  // 5 stop 2, 6 back at the start.
  const double xs[] = {0, 1, 2, 1.5, 2, 3, 0};
  const bool reverse[] = {false, false, false, true, false, false, false};
  for (int i = 0; i < 7; ++i) plan.drive.push_back({xs[i], 0.0, 0.0, reverse[i]});
  plan.pass_by.push_back({7, Vec3d(101.0, 200.0, 11.0)});
  plan.stops.push_back({3, Vec3d(102.0, 200.0, 11.5), 0.0, {"a"}, {"a"}});
  plan.stops.push_back({4, Vec3d(103.0, 200.0, 11.5), M_PI / 2, {"b"}, {"b"}});
  auto leg = [](std::size_t first, std::size_t last, double seconds, bool planned) {
    planner::PlanLeg l;
    l.first_pose = first;
    l.last_pose = last;
    l.duration = seconds;
    l.planned = planned;
    return l;
  };
  plan.legs = {leg(0, 1, 1.0, true), leg(2, 4, 2.0, true), leg(5, 5, 3.0, true),
               leg(6, 6, 4.0, true)};
  auto arrivals = io::detail::stop_arrivals(plan, job);
  ASSERT_EQ(arrivals.size(), 2u);
  ASSERT_TRUE(arrivals[0] && arrivals[1]);
  EXPECT_DOUBLE_EQ(*arrivals[0], 1.0 + 2.0);              // the pass-by node costs no stop
  EXPECT_DOUBLE_EQ(*arrivals[1], 1.0 + 2.0 + 5.0 + 3.0);  // stop 1's scan time before it
  plan.legs[2].planned = false;
  arrivals = io::detail::stop_arrivals(plan, job);
  EXPECT_TRUE(arrivals[0]);
  EXPECT_FALSE(arrivals[1]) << "reached after an unplanned leg: no arrival time";
  // The route: leg 1 one stretch, leg 2 forward, reverse, forward (each from the pose the gear
  // changes at), legs 3 and 4 one each.
  const auto layers = io::detail::plan_layers(plan, job);
  ASSERT_EQ(layers.size(), kLayers.size());
  for (std::size_t k = 0; k < layers.size(); ++k) EXPECT_EQ(layers[k].name, kLayers[k]);
  const auto& route = layers[0].features;
  const std::vector<std::pair<long long, std::string>> stretches = {{1, "forward"}, {2, "forward"},
                                                                    {2, "reverse"}, {2, "forward"},
                                                                    {3, "forward"}, {4, "forward"}};
  ASSERT_EQ(route.size(), stretches.size());
  for (std::size_t k = 0; k < route.size(); ++k) {
    EXPECT_EQ(std::get<long long>(route[k].values[0]), stretches[k].first) << k;
    EXPECT_EQ(std::get<std::string>(route[k].values[1]), stretches[k].second) << k;
    for (const Vec3d& p : route[k].points) EXPECT_EQ(p.z(), 10.0) << "the origin's height";
  }
  EXPECT_EQ(route[2].points.front().x(), 102.0);  // the reverse stretch starts at pose 2
  EXPECT_EQ(route[2].points.back().x(), 101.5);
  // Compass headings: yaw 0 (east) 90, pi/2 (north) 0; the start's layer.
  const auto& stops = layers[1].features;
  ASSERT_EQ(stops.size(), 2u);
  EXPECT_DOUBLE_EQ(std::get<double>(stops[0].values[3]), 90.0);
  EXPECT_DOUBLE_EQ(std::get<double>(stops[1].values[3]), 0.0);
  EXPECT_EQ(std::get<std::string>(stops[1].values[5]), "b");
  for (const auto& [yaw, heading] :
       std::vector<std::pair<double, double>>{{0.0, 90.0},
                                              {M_PI, 270.0},
                                              {-M_PI / 2, 180.0},
                                              {80.0 * M_PI / 180.0, 10.0},
                                              {-1e-12, 90.0},
                                              {M_PI / 2 + 1e-13, 0.0}})
    EXPECT_EQ(io::detail::compass_degrees(yaw), heading) << yaw;
}

}  // namespace
}  // namespace scantour
