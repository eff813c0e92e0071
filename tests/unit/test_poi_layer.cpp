// POIs from files (GeoPackage, CSV, GeoJSON written here with GDAL's C API) and the scan's CRS
// from a LAS file (issue 27, items 1 and 2): the same POIs and the same plan as inline YAML, a
// LAS GeoKey that georeferences a plan, and errors that name the file, the feature and the field.

#include <gdal.h>
#include <gtest/gtest.h>
#include <ogr_api.h>
#include <ogr_srs_api.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>

#include "scantour/cloud/cloud.hpp"
#include "scantour/io/las.hpp"
#include "scantour/io/poi_layer.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/planner/scenario_inputs.hpp"
#include "test_helpers.hpp"

namespace scantour {
namespace {

std::string ds(const std::string& name) {
  return test::dataset(name);
}

/// The cross room moved into UTM zone 32N (EPSG:25832), as the georeferencing test of test_plan
/// moves it: the shift is a multiple of 32 m, so the local frame is the same.
const Vec3d kShift(500000.0, 5400000.0, 288.0);

struct Feature {
  std::string id;
  double x = 0, y = 0;
  std::optional<double> z;
  std::optional<double> priority;
  OGRwkbGeometryType geometry = wkbPoint25D;
};

/// A one-layer vector file written by GDAL (driver "GPKG", "GeoJSON", ...) in EPSG:`epsg`,
/// with the fields `fields` (id: string; others real).
void write_layer(const std::string& path, const char* driver, int epsg,
                 const std::vector<Feature>& features,
                 const std::vector<std::string>& fields = {"id", "priority"}) {
  GDALAllRegister();
  GDALDriverH drv = GDALGetDriverByName(driver);
  ASSERT_NE(drv, nullptr) << driver;
  GDALDatasetH out = GDALCreate(drv, path.c_str(), 0, 0, 0, GDT_Unknown, nullptr);
  ASSERT_NE(out, nullptr) << path;
  OGRSpatialReferenceH srs = OSRNewSpatialReference(nullptr);
  OSRImportFromEPSG(srs, epsg);
  OSRSetAxisMappingStrategy(srs, OAMS_TRADITIONAL_GIS_ORDER);
  OGRLayerH layer = GDALDatasetCreateLayer(out, "pois", srs, wkbUnknown, nullptr);
  ASSERT_NE(layer, nullptr);
  for (const std::string& f : fields) {
    OGRFieldDefnH fd = OGR_Fld_Create(f.c_str(), f == "id" ? OFTString : OFTReal);
    OGR_L_CreateField(layer, fd, TRUE);
    OGR_Fld_Destroy(fd);
  }
  OGRFeatureDefnH defn = OGR_L_GetLayerDefn(layer);
  for (const Feature& ft : features) {
    OGRFeatureH f = OGR_F_Create(defn);
    if (const int i = OGR_FD_GetFieldIndex(defn, "id"); i >= 0)
      OGR_F_SetFieldString(f, i, ft.id.c_str());
    if (const int i = OGR_FD_GetFieldIndex(defn, "priority"); i >= 0 && ft.priority)
      OGR_F_SetFieldDouble(f, i, *ft.priority);
    OGRGeometryH g = OGR_G_CreateGeometry(ft.geometry);
    if (ft.geometry == wkbLineString) {
      OGR_G_AddPoint_2D(g, ft.x, ft.y);
      OGR_G_AddPoint_2D(g, ft.x + 1e-5, ft.y);
    } else if (ft.z) {
      OGR_G_SetPoint(g, 0, ft.x, ft.y, *ft.z);
    } else {
      OGR_G_SetPoint_2D(g, 0, ft.x, ft.y);
    }
    OGR_F_SetGeometryDirectly(f, g);
    EXPECT_EQ(OGR_L_CreateFeature(layer, f), OGRERR_NONE);
    OGR_F_Destroy(f);
  }
  OSRDestroySpatialReference(srs);
  GDALClose(out);
}

/// (easting, northing) in EPSG:25832 to (longitude, latitude) in EPSG:4326, by GDAL's own
/// transformation (not scantour's).
Vec2d to_lon_lat(const Vec2d& en) {
  OGRSpatialReferenceH a = OSRNewSpatialReference(nullptr), b = OSRNewSpatialReference(nullptr);
  OSRImportFromEPSG(a, 25832);
  OSRImportFromEPSG(b, 4326);
  OSRSetAxisMappingStrategy(a, OAMS_TRADITIONAL_GIS_ORDER);
  OSRSetAxisMappingStrategy(b, OAMS_TRADITIONAL_GIS_ORDER);
  OGRCoordinateTransformationH t = OCTNewCoordinateTransformation(a, b);
  double x = en.x(), y = en.y();
  EXPECT_TRUE(OCTTransform(t, 1, &x, &y, nullptr));
  OCTDestroyCoordinateTransformation(t);
  OSRDestroySpatialReference(a);
  OSRDestroySpatialReference(b);
  return {x, y};
}

/// The cross room's scan and scenario in UTM: utm.xyz (text), utm.las (EPSG:25832 in its
/// GeoKeys) and the scenario with its POIs inline (no epsg: key).
struct UtmScene {
  Scenario scenario;
  std::vector<double> xyz;  ///< the scan's points in UTM
};

UtmScene write_utm_scene(const test::TempDir& tmp) {
  UtmScene u;
  auto cloud = cloud::load_cloud(ds("cross-room.pcd"));
  EXPECT_TRUE(cloud.ok());
  std::string text;
  std::vector<io::LasPoint> las;
  char line[128];
  for (const Vec3f& p : cloud->points) {
    const Vec3d q = cloud->origin + p.cast<double>() + kShift;
    std::snprintf(line, sizeof line, "%.3f %.3f %.3f\n", q.x(), q.y(), q.z());
    text += line;
    Vec3d w;  // the point as the file holds it
    std::sscanf(line, "%lf %lf %lf", &w.x(), &w.y(), &w.z());
    u.xyz.insert(u.xyz.end(), {w.x(), w.y(), w.z()});
    las.push_back({static_cast<std::int32_t>(std::lround((q.x() - kShift.x()) * 1000)),
                   static_cast<std::int32_t>(std::lround((q.y() - kShift.y()) * 1000)),
                   static_cast<std::int32_t>(std::lround((q.z() - kShift.z()) * 1000)), 1});
  }
  test::write_bytes(tmp.file("utm.xyz"), text);
  io::LasInfo info;
  info.offset = kShift;
  info.epsg = 25832;
  auto bytes = io::encode_las(las, info);
  EXPECT_TRUE(bytes.ok());
  test::write_bytes(tmp.file("utm.las"), *bytes);
  auto sc = io::read_scenario(ds("cross-room.scenario.yaml"));
  EXPECT_TRUE(sc.ok());
  u.scenario = *sc;
  u.scenario.start.x += kShift.x();
  u.scenario.start.y += kShift.y();
  for (auto& q : u.scenario.pois) q.position += kShift;
  return u;
}

/// Runs the CLI; returns its exit code, stderr in `err`.
int cli(const test::TempDir& tmp, const std::string& args, std::string* err = nullptr) {
  const std::string cmd = std::string(SCANTOUR_CLI) + " -q " + args + " 2>" + tmp.file("e.txt");
  const int st = std::system(cmd.c_str());
  if (err) *err = test::read_bytes(tmp.file("e.txt"));
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/// The scenario's text with its `pois:` list replaced by `pois_line`.
std::string scenario_with(const Scenario& s, const std::string& pois_line) {
  std::string t = io::format_scenario(s);
  return t.substr(0, t.find("pois:\n")) + pois_line + "\n";
}

TEST(PoiLayer, GeoPackageInWgs84AndCsvInUtmGiveTheInlinePoisAndPlan) {
  test::TempDir tmp;
  UtmScene u = write_utm_scene(tmp);
  u.scenario.epsg = 25832;
  std::vector<Feature> wgs84;
  std::string csv = "ID,x,y,z,priority\n";  // header by name, any case
  char line[160];
  for (const Poi& p : u.scenario.pois) {
    const Vec2d ll = to_lon_lat(p.position.head<2>());
    wgs84.push_back({p.id, ll.x(), ll.y(), p.position.z(), 2.0});
    std::snprintf(line, sizeof line, "%s,%.4f,%.4f,%.4f,1\n", p.id.c_str(), p.position.x(),
                  p.position.y(), p.position.z());
    csv += line;
  }
  write_layer(tmp.file("pois.gpkg"), "GPKG", 4326, wgs84);
  write_layer(tmp.file("pois.geojson"), "GeoJSON", 4326, wgs84);
  std::vector<Feature> utm;  // a Shapefile in the scan's own CRS
  for (const Poi& p : u.scenario.pois)
    utm.push_back({p.id, p.position.x(), p.position.y(), p.position.z(), 2.0});
  std::filesystem::create_directories(tmp.file("shp"));
  write_layer(tmp.file("shp/pois.shp"), "ESRI Shapefile", 25832, utm);
  test::write_bytes(tmp.file("pois.csv"), csv);
  test::write_bytes(tmp.file("pois.prj"), "EPSG:25832\n");
  for (const char* file : {"pois.gpkg", "pois.geojson", "shp/pois.shp", "pois.csv"}) {
    auto layer = io::read_poi_layer(tmp.file(file), 25832);
    ASSERT_TRUE(layer.ok()) << layer.status().message();
    ASSERT_EQ(layer->pois.size(), u.scenario.pois.size()) << file;
    for (std::size_t i = 0; i < layer->pois.size(); ++i) {
      EXPECT_EQ(layer->pois[i].poi.id, u.scenario.pois[i].id) << file;
      EXPECT_LT((layer->pois[i].poi.position - u.scenario.pois[i].position).norm(), 1e-3)
          << file << " " << layer->pois[i].poi.id;
      EXPECT_TRUE(layer->pois[i].has_z);
      EXPECT_EQ(layer->pois[i].priority, std::string(file) == "pois.csv" ? 1.0 : 2.0);
    }
  }
  // The same plan: inline, `pois:` naming the GeoPackage, and --pois with the CSV.
  test::write_bytes(tmp.file("inline.yaml"), io::format_scenario(u.scenario));
  test::write_bytes(tmp.file("gpkg.yaml"), scenario_with(u.scenario, "pois: pois.gpkg"));
  const std::string scan = tmp.file("utm.xyz");
  std::string err;
  ASSERT_EQ(
      cli(tmp, "plan " + scan + " --scenario " + tmp.file("inline.yaml") + " -o " + tmp.file("a"),
          &err),
      0)
      << err;
  ASSERT_EQ(
      cli(tmp, "plan " + scan + " --scenario " + tmp.file("gpkg.yaml") + " -o " + tmp.file("b"),
          &err),
      0)
      << err;
  ASSERT_EQ(cli(tmp,
                "plan " + scan + " --scenario " + tmp.file("gpkg.yaml") + " --pois " +
                    tmp.file("pois.csv") + " -o " + tmp.file("c"),
                &err),
            0)
      << err;
  const auto a = nlohmann::json::parse(test::read_bytes(tmp.file("a/plan.json")));
  ASSERT_FALSE(a["stops"].empty());
  for (const char* other : {"b", "c"}) {
    const auto b =
        nlohmann::json::parse(test::read_bytes(tmp.file(std::string(other) + "/plan.json")));
    EXPECT_EQ(a["stops"], b["stops"]) << other;
    EXPECT_EQ(a["drive"], b["drive"]) << other;
    EXPECT_EQ(a["length"], b["length"]) << other;
    EXPECT_TRUE(std::filesystem::exists(tmp.file(std::string(other) + "/route.gpx")));
  }
}

TEST(PoiLayer, LasGeoKeyWithoutEpsgGivesAGeoreferencedPlan) {
  test::TempDir tmp;
  UtmScene u = write_utm_scene(tmp);
  auto crs = io::read_las_crs(tmp.file("utm.las"));
  ASSERT_TRUE(crs.ok()) << crs.status().message();
  ASSERT_TRUE(crs->has_value());
  EXPECT_EQ((*crs)->epsg, 25832);
  ASSERT_FALSE(u.scenario.epsg);
  test::write_bytes(tmp.file("s.yaml"), io::format_scenario(u.scenario));
  std::string err;
  ASSERT_EQ(cli(tmp,
                "plan " + tmp.file("utm.las") + " --scenario " + tmp.file("s.yaml") + " -o " +
                    tmp.file("out"),
                &err),
            0)
      << err;
  const auto plan = nlohmann::json::parse(test::read_bytes(tmp.file("out/plan.json")));
  EXPECT_EQ(plan["epsg"], 25832);
  EXPECT_TRUE(std::filesystem::exists(tmp.file("out/route.gpx")));
  const auto geo = nlohmann::json::parse(test::read_bytes(tmp.file("out/route.geojson")));
  const auto& c = geo["features"][0]["geometry"]["coordinates"][0];
  EXPECT_NEAR(c[0].get<double>(), 9.0, 0.01);  // WGS 84 degrees near the zone's meridian
  EXPECT_NEAR(c[1].get<double>(), 48.75, 0.01);
  // The scenario's epsg: against the LAS file's: an error naming both, before any work.
  u.scenario.epsg = 32632;
  test::write_bytes(tmp.file("m.yaml"), io::format_scenario(u.scenario));
  EXPECT_EQ(cli(tmp,
                "plan " + tmp.file("utm.las") + " --scenario " + tmp.file("m.yaml") + " -o " +
                    tmp.file("m"),
                &err),
            1);
  EXPECT_NE(err.find("EPSG:32632"), std::string::npos) << err;
  EXPECT_NE(err.find("EPSG:25832"), std::string::npos) << err;
  EXPECT_NE(err.find("m.yaml"), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists(tmp.file("m/plan.json")));
}

/// A LAS 1.2 file with one VLR of user id LASF_Projection, record `record`, body `body`.
std::string las_with_vlr(std::uint16_t record, const std::string& body) {
  const io::LasPoint p{0, 0, 0, 1};
  std::string b = *io::encode_las(std::span<const io::LasPoint>(&p, 1), io::LasInfo{});
  std::string vlr(54, '\0');
  std::memcpy(vlr.data() + 2, "LASF_Projection", 15);
  std::memcpy(vlr.data() + 18, &record, 2);
  const auto len = static_cast<std::uint16_t>(body.size());
  std::memcpy(vlr.data() + 20, &len, 2);
  std::uint32_t offset, count = 1;
  std::memcpy(&offset, b.data() + 96, 4);
  const std::uint32_t moved = offset + 54 + len;
  std::memcpy(b.data() + 96, &moved, 4);
  std::memcpy(b.data() + 100, &count, 4);
  return b.substr(0, offset) + vlr + body + b.substr(offset);
}

TEST(PoiLayer, LasWktVlrGivesItsEpsgCode) {
  test::TempDir tmp;
  // An ESRI-style WKT 1 without an authority: PROJ identifies it.
  const std::string wkt =
      "PROJCS[\"ETRS89 / UTM zone 32N\",GEOGCS[\"ETRS89\",DATUM[\"European_Terrestrial_Reference_"
      "System_1989\",SPHEROID[\"GRS 1980\",6378137,298.257222101]],PRIMEM[\"Greenwich\",0],"
      "UNIT[\"degree\",0.0174532925199433]],PROJECTION[\"Transverse_Mercator\"],PARAMETER["
      "\"latitude_of_origin\",0],PARAMETER[\"central_meridian\",9],PARAMETER[\"scale_factor\","
      "0.9996],PARAMETER[\"false_easting\",500000],PARAMETER[\"false_northing\",0],UNIT["
      "\"metre\",1],AXIS[\"Easting\",EAST],AXIS[\"Northing\",NORTH]]";
  test::write_bytes(tmp.file("wkt.las"), las_with_vlr(2112, wkt + std::string(1, '\0')));
  auto crs = io::read_las_crs(tmp.file("wkt.las"));
  ASSERT_TRUE(crs.ok()) << crs.status().message();
  ASSERT_TRUE(crs->has_value());
  EXPECT_EQ((*crs)->epsg, 25832) << (*crs)->name;
  EXPECT_NE((*crs)->source.find("2112"), std::string::npos);
  // A WKT PROJ cannot read: an error naming the file and the record.
  test::write_bytes(tmp.file("bad.las"), las_with_vlr(2112, "PROJCS[nonsense"));
  auto bad = io::read_las_crs(tmp.file("bad.las"));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("bad.las"), std::string::npos);
  EXPECT_NE(bad.status().message().find("2112"), std::string::npos);
  // A scan of another format declares nothing.
  auto none = io::read_las_crs(ds("cross-room.pcd"));
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->has_value());
}

TEST(PoiLayer, TwoDPointsTakeTheHighestScanPointWithinTheRadius) {
  test::TempDir tmp;
  UtmScene u = write_utm_scene(tmp);
  u.scenario.epsg = 25832;
  std::string csv = "id,x,y\n";
  char line[160];
  for (const Poi& p : u.scenario.pois) {
    std::snprintf(line, sizeof line, "%s,%.3f,%.3f\n", p.id.c_str(), p.position.x(),
                  p.position.y());
    csv += line;
  }
  test::write_bytes(tmp.file("flat.csv"), csv);
  planner::ScenarioInputs in;
  in.scenario_file = "s.yaml";
  in.pois_file = tmp.file("flat.csv");
  in.scan = tmp.file("utm.xyz");
  auto done = planner::complete_scenario(u.scenario, in);
  ASSERT_TRUE(done.ok()) << done.status().message();
  ASSERT_EQ(done->scenario.pois.size(), u.scenario.pois.size());
  for (const Poi& p : done->scenario.pois) {  // the brute-force highest point within 0.5 m
    double top = -INFINITY;
    for (std::size_t k = 0; k < u.xyz.size(); k += 3)
      if (std::hypot(u.xyz[k] - p.position.x(), u.xyz[k + 1] - p.position.y()) <=
          io::kPoiHeightRadius)
        top = std::max(top, u.xyz[k + 2]);
    ASSERT_TRUE(std::isfinite(top)) << p.id;
    EXPECT_NEAR(p.position.z(), top, 1e-5) << p.id;  // floats in the local frame
  }
  // Without a scan (plan --from) the heights cannot be taken: refused, naming the file.
  in.scan.clear();
  auto none = planner::complete_scenario(u.scenario, in);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.status().message().find("flat.csv"), std::string::npos);
  // A 2-D point far from every scan point: the file and the line named.
  test::write_bytes(tmp.file("far.csv"), "id,x,y\nfar,0,0\n");
  io::PoiLayer far = *io::read_poi_layer(tmp.file("far.csv"), 25832);
  const Status s = io::fill_poi_heights(far, u.xyz);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("far.csv: line 2"), std::string::npos) << s.message();
}

/// read_poi_layer's error for `path`, which must fail.
std::string error_of(const std::string& path, std::optional<int> epsg = 25832) {
  auto r = io::read_poi_layer(path, epsg);
  EXPECT_FALSE(r.ok()) << path;
  return r.ok() ? std::string() : r.status().message();
}

TEST(PoiLayer, MalformedLayersNameTheFileTheFeatureAndTheField) {
  test::TempDir tmp;
  const double lon = 9.0, lat = 48.75;
  auto has = [](const std::string& msg, std::initializer_list<const char*> parts) {
    for (const char* p : parts) EXPECT_NE(msg.find(p), std::string::npos) << p << " in: " << msg;
  };
  // No id field.
  write_layer(tmp.file("noid.gpkg"), "GPKG", 4326, {{"a", lon, lat, 1.0, 1.0}}, {"name"});
  has(error_of(tmp.file("noid.gpkg")), {"noid.gpkg", "'id'", "name"});
  // A line among the points: its FID and the geometry named.
  write_layer(tmp.file("line.gpkg"), "GPKG", 4326,
              {{"a", lon, lat, 1.0, 1.0}, {"b", lon, lat, std::nullopt, 1.0, wkbLineString}});
  has(error_of(tmp.file("line.gpkg")), {"line.gpkg", "feature 2", "LINESTRING", "not a Point"});
  // NaN in a field (GeoJSON keeps it; SQLite would store NULL).
  {
    GDALAllRegister();
    const std::string p = tmp.file("nan.geojson");
    test::write_bytes(p,
                      "{\"type\":\"FeatureCollection\",\"features\":[{\"type\":\"Feature\","
                      "\"properties\":{\"id\":\"a\",\"priority\":1},\"geometry\":{\"type\":"
                      "\"Point\",\"coordinates\":[9,48.75,1]}},{\"type\":\"Feature\","
                      "\"properties\":{\"id\":\"b\",\"priority\":NaN},\"geometry\":{\"type\":"
                      "\"Point\",\"coordinates\":[9,48.75,1]}}]}");
    has(error_of(p), {"nan.geojson", "feature 1", "'priority'", "not a finite number"});
  }
  // The same id twice.
  write_layer(tmp.file("twice.gpkg"), "GPKG", 4326,
              {{"a", lon, lat, 1.0, 1.0}, {"a", lon, lat, 1.0, 1.0}});
  has(error_of(tmp.file("twice.gpkg")), {"twice.gpkg", "feature 2", "'a'"});
  // A layer in a CRS for a scan without one.
  has(error_of(tmp.file("twice.gpkg"), std::nullopt), {"twice.gpkg", "EPSG:4326", "epsg:"});
  // CSV: a missing column, a value that is not a number, NaN, a short line.
  test::write_bytes(tmp.file("noy.csv"), "id,x,z\na,1,2\n");
  has(error_of(tmp.file("noy.csv")), {"noy.csv:1", "'y'"});
  test::write_bytes(tmp.file("text.csv"), "id,x,y,z\na,1,2,3\nb,1,two,3\n");
  has(error_of(tmp.file("text.csv")), {"text.csv:3", "'y'", "'two'"});
  test::write_bytes(tmp.file("nan.csv"), "id,x,y,z\na,1,2,nan\n");
  has(error_of(tmp.file("nan.csv")), {"nan.csv:2", "'z'", "finite"});
  test::write_bytes(tmp.file("short.csv"), "id,x,y,z\na,1,2\n");
  has(error_of(tmp.file("short.csv")), {"short.csv:2", "3 fields", "4"});
  // A file that is not a layer at all.
  test::write_bytes(tmp.file("junk.gpkg"), "not a geopackage");
  has(error_of(tmp.file("junk.gpkg")), {"junk.gpkg", "GDAL"});
}

}  // namespace
}  // namespace scantour
