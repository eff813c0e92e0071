// Issue 27, item 4: the pictures in docs/images that show what a driver gets (the 100-POI
// district in both modes, FR-079) are drawn from the drawing files in docs/examples/pictures,
// without planning, and read pixel by pixel: arrows along the drive, chosen stops only, POI
// colours by status. Each committed picture is the same bytes as the one drawn here.
//
// Regenerate (plans the scenes, writes the drawing files and the pictures; about 15 s):
//   SCANTOUR_UPDATE_DOCS=1 build/bin/test_docs_pictures

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "picture_reading.hpp"
#include "scantour/io/drawing_file.hpp"
#include "scantour/io/map_io.hpp"
#include "scantour/io/plan_files.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/planner/planner.hpp"
#include "scantour/synthetic/district.hpp"

namespace scantour {
namespace {

using test::Seen;

struct Case {
  const char* name;
  ObserveMode mode;
  bool district;  ///< the district of `scantour dataset district --blocks 4 --pois 100 --seed 11`
};

constexpr Case kCases[] = {{"district-stops", ObserveMode::kStops, true},
                           {"district-drive", ObserveMode::kDrive, true},
                           {"fr079-stops", ObserveMode::kStops, false}};

std::string source(const std::string& rel) {
  return std::string(SCANTOUR_SOURCE_DIR) + "/" + rel;
}
std::string drawing_path(const Case& c) {
  return source("docs/examples/pictures/" + std::string(c.name) + ".drawing.json");
}
std::string picture_path(const Case& c) {
  return source("docs/images/driver-" + std::string(c.name) + ".png");
}

std::string read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}
void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

/// SCANTOUR_UPDATE_DOCS=1: plans the case and writes its drawing files and its picture.
void regenerate(const Case& c) {
  planner::PlannerOptions po;
  po.observe = c.mode;
  Result<planner::Plan> plan = Status::Internal("not planned");
  std::optional<planner::Planner> planner;
  if (c.district) {
    synthetic::DistrictParams dp;
    dp.blocks = 4;
    dp.pois = 100;
    dp.seed = 11;
    auto d = synthetic::make_district(dp);
    ASSERT_TRUE(d.ok()) << d.status().message();
    cloud::PointCloud cloud;
    cloud.source = "district.ply";
    cloud.points = synthetic::sample_district(*d);
    for (const Vec3f& p : cloud.points) cloud.bounds.extend(p.cast<double>());
    planner.emplace(d->scenario, po);
    plan = planner->plan(std::move(cloud));
  } else {
    auto sc = io::read_scenario(source("datasets/fr079.scenario.yaml"));
    ASSERT_TRUE(sc.ok()) << sc.status().message();
    planner.emplace(*sc, po);
    plan = planner->plan(source("datasets/fr079-corridor/geb079.bt"));
  }
  ASSERT_TRUE(plan.ok()) << plan.status().message();
  const std::string stem = c.name;
  auto files = io::encode_drawing(io::plan_drawing(*plan, *planner->job()), stem + ".cells.png");
  ASSERT_TRUE(files.ok()) << files.status().message();
  write_bytes(source("docs/examples/pictures/" + stem + ".drawing.json"), files->json);
  write_bytes(source("docs/examples/pictures/" + stem + ".cells.png"), files->cells_png);
  auto back = io::read_drawing(drawing_path(c));
  ASSERT_TRUE(back.ok()) << back.status().message();
  write_bytes(picture_path(c), *io::render_map_png(*back));
}

TEST(DocsPictures, DrawnFromTheirFilesTheyShowArrowsChosenStopsAndPoiStatuses) {
  const bool update = std::getenv("SCANTOUR_UPDATE_DOCS") != nullptr;
  for (const Case& c : kCases) {
    SCOPED_TRACE(c.name);
    if (update) regenerate(c);
    auto d = io::read_drawing(drawing_path(c));
    ASSERT_TRUE(d.ok()) << d.status().message();
    io::MapLayout L;
    auto png = io::render_map_png(*d, &L);
    ASSERT_TRUE(png.ok()) << png.status().message();
    EXPECT_TRUE(*png == read_bytes(picture_path(c)))
        << picture_path(c) << " is not what its drawing files draw: regenerate it (see above)";
    const test::Image im = test::decode(*png);
    ASSERT_EQ(im.w, L.width);
    const test::PlanPictureReading r = test::read_plan_picture(*d, L, im);
    // Arrows all along the drive: one every 90 pixels of it, each seen beside the line.
    ASSERT_GT(r.drive_px, 1000.0);
    EXPECT_GE(static_cast<double>(L.arrows.size()), std::floor(r.drive_px / 90.0) - 1.0);
    EXPECT_GE(r.arrows_seen * 10, L.arrows.size() * 8)
        << r.arrows_seen << " of " << L.arrows.size();
    // Chosen stops only: every view drawn is a stop, and no viewpoint square's blue shows.
    ASSERT_FALSE(d->stops.empty());
    for (const auto& v : d->views) EXPECT_TRUE(v.at_stop);
    EXPECT_EQ(r.blue, 0u);
    // Each POI's disc in the colour of its status; the statuses a driver meets are all there.
    std::map<Seen, int> shown;
    for (const auto& [id, s] : r.pois) {
      EXPECT_EQ(s.first, s.second) << id;
      ++shown[s.first];
    }
    EXPECT_GE(r.pois.size() * 10, d->pois.size() * 8) << "most POIs lie under no stop disc";
    EXPECT_GT(shown[c.mode == ObserveMode::kDrive ? Seen::kDriving : Seen::kAtStop], 0);
  }
}

// A drawing survives its files: what is read back draws the same picture, and a damaged file
// is an error naming it and the field.
TEST(DocsPictures, DrawingFilesReadBackAndNameTheirErrors) {
  auto d = io::read_drawing(drawing_path(kCases[2]));
  ASSERT_TRUE(d.ok()) << d.status().message();
  auto files = io::encode_drawing(*d, "x.cells.png");
  ASSERT_TRUE(files.ok());
  auto back = io::decode_drawing(files->json, files->cells_png, "x.drawing.json");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(*io::render_map_png(*back), *io::render_map_png(*d));
  EXPECT_EQ(back->cells, d->cells);
  EXPECT_EQ(back->reachable, d->reachable);
  std::string bad = files->json;
  bad.replace(bad.find("\"stops\":"), 8, "\"stops\":7,\"x\":");
  auto e = io::decode_drawing(bad, files->cells_png, "bad.drawing.json");
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.status().message().find("bad.drawing.json"), std::string::npos);
  EXPECT_NE(e.status().message().find("stops"), std::string::npos) << e.status().message();
  auto cut = io::decode_drawing(files->json, files->cells_png.substr(0, 40), "cut.drawing.json");
  ASSERT_FALSE(cut.ok());
  EXPECT_NE(cut.status().message().find("cut.drawing.json"), std::string::npos);
  EXPECT_FALSE(io::read_drawing(source("docs/examples/pictures/none.drawing.json")).ok());
}

}  // namespace
}  // namespace scantour
