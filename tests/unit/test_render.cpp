// The map pictures: shades of the cells, the legend, the crop to the work area, the scale bar
// and labels that do not overlap, read back from the PNG's pixels.

#include <cairo.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <string>

#include "picture_reading.hpp"
#include "scantour/io/drawing_file.hpp"
#include "scantour/io/map_io.hpp"
#include "scantour/io/map_sheets.hpp"
#include "scantour/io/plan_files.hpp"
#include "scantour/io/plots.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/planner/map_job.hpp"
#include "scantour/planner/planner.hpp"
#include "test_helpers.hpp"

namespace scantour {
namespace {

using test::decode;
using test::Image;

constexpr std::uint32_t kWhite = 0xffffff, kBeige = 0xeeddbe, kBlue = 0xbedaf4, kDark = 0x404040,
                        kPink = 0xeeb8ce;

/// A 40 x 20 m map at 0.1 m: obstacles along x < 2 m; west half reachable (standable, with a
/// pass-only strip at y < 3 m); east half standable but cut off.
io::MapDrawing two_halves() {
  io::MapDrawing d;
  d.geo = GridGeometry{0.0, 0.0, 0.1, 400, 200};
  d.cells.assign(d.geo.size(), io::CellClass::kStandable);
  d.reachable.assign(d.geo.size(), 0);
  for (int j = 0; j < 200; ++j)
    for (int i = 0; i < 400; ++i) {
      const std::size_t k = d.geo.index(i, j);
      if (i < 20) d.cells[k] = io::CellClass::kObstacle;
      if (i >= 20 && i < 200) d.reachable[k] = 1;
      if (i >= 20 && i < 200 && j < 30) d.cells[k] = io::CellClass::kFree;
    }
  d.title = "two halves";
  d.pixels_per_metre = 20.0;
  return d;
}

TEST(Render, ScaleBarIsARoundLengthNearAFifthOfTheWidth) {
  for (const double w : {0.7, 3.0, 13.0, 51.0, 130.0, 255.0, 999.0, 4321.0}) {
    const double s = io::scale_bar_length(w);
    const double mant = s / std::pow(10.0, std::floor(std::log10(s) + 1e-9));
    EXPECT_TRUE(std::abs(mant - 1) < 1e-9 || std::abs(mant - 2) < 1e-9 || std::abs(mant - 5) < 1e-9)
        << w << " -> " << s;
    EXPECT_LT(std::abs(std::log(s / (w / 5))), std::log(2.5)) << w << " -> " << s;
  }
}

TEST(Render, ReachableFreeUnreachableAndObstacleShadesAndALegend) {
  io::MapDrawing d = two_halves();
  io::MapLayout L;
  auto png = io::render_map_png(d, &L);
  ASSERT_TRUE(png.ok()) << png.status().message();
  const Image im = decode(*png);
  ASSERT_EQ(im.w, L.width);
  ASSERT_EQ(im.h, L.height);
  auto shade = [&](double x, double y) {
    const auto [px, py] = L.pixel({x, y});
    return im.at(static_cast<int>(px), static_cast<int>(py));
  };
  EXPECT_EQ(shade(1.0, 10.0), kDark);    // obstacle
  EXPECT_EQ(shade(10.0, 10.0), kWhite);  // reachable, room to stop
  EXPECT_EQ(shade(10.0, 1.5), kBlue);    // reachable, pass only
  EXPECT_EQ(shade(30.0, 10.0), kBeige);  // standable, but cut off from the start
  // The legend band under the map holds a swatch of each shade.
  ASSERT_GT(L.height, L.legend_top + 10);
  int beige = 0, blue = 0, dark = 0;
  for (int y = L.legend_top; y < L.height; ++y)
    for (int x = 0; x < L.width; ++x) {
      beige += im.at(x, y) == kBeige;
      blue += im.at(x, y) == kBlue;
      dark += im.at(x, y) == kDark;
    }
  EXPECT_GT(beige, 50);
  EXPECT_GT(blue, 50);
  EXPECT_GT(dark, 50);
  // The title band has text in it.
  int ink = 0;
  for (int y = 0; y < L.map_top; ++y)
    for (int x = 0; x < L.width; ++x) ink += (im.at(x, y) & 0xff) < 128;
  EXPECT_GT(ink, 20);
  // Without reachability the beige shade is nowhere: it means "not reachable".
  d.reachable.clear();
  io::MapLayout L2;
  const Image plain = decode(*io::render_map_png(d, &L2));
  int beige2 = 0;
  for (auto p : plain.px) beige2 += p == kBeige;
  EXPECT_EQ(beige2, 0);
}

// Issue 27, item 4: a pocket of the start's component the car cannot drive into (reachable 2,
// from the shut-in check) is shaded apart, with its own legend entry; the rest stays as it was.
TEST(Render, PocketsTheCarCannotEnterAreShadedApartWithALegendEntry) {
  io::MapDrawing d = two_halves();
  const io::MapLayout plain = [&] {
    io::MapLayout L;
    EXPECT_TRUE(io::render_map_png(d, &L).ok());
    return L;
  }();
  for (int j = 100; j < 150; ++j)
    for (int i = 100; i < 150; ++i) d.reachable[d.geo.index(i, j)] = 2;  // 10..15 m square
  io::MapLayout L;
  auto png = io::render_map_png(d, &L);
  ASSERT_TRUE(png.ok()) << png.status().message();
  const Image im = decode(*png);
  auto shade = [&](double x, double y) {
    const auto [px, py] = L.pixel({x, y});
    return im.at(static_cast<int>(px), static_cast<int>(py));
  };
  EXPECT_EQ(shade(12.5, 12.5), kPink);   // the pocket
  EXPECT_EQ(shade(10.0, 5.0), kWhite);   // reachable, room to stop, beside it
  EXPECT_EQ(shade(30.0, 10.0), kBeige);  // cut off, as before
  int legend = 0, map = 0;
  for (int y = 0; y < L.height; ++y)
    for (int x = 0; x < L.width; ++x)
      if (im.at(x, y) == kPink) ++(y >= L.legend_top ? legend : map);
  EXPECT_NEAR(map, 5.0 * 5.0 * L.pixels_per_metre * L.pixels_per_metre, 0.1 * map);
  EXPECT_GT(legend, 50);
  // Its legend entry makes the legend longer (another item), never shorter.
  EXPECT_GE(L.height, plain.height);
}

TEST(Render, TheViewCropsThePictureAndTheScaleBarFollowsIt) {
  io::MapDrawing d = two_halves();
  io::MapLayout whole;
  ASSERT_TRUE(io::render_map_png(d, &whole).ok());
  EXPECT_NEAR(whole.view.width(), 40.0, 1e-9);
  d.view = io::Rect{{25.0, 5.0}, {55.0, 15.0}};  // clipped to the grid: 25..40 x 5..15
  io::MapLayout L;
  auto png = io::render_map_png(d, &L);
  ASSERT_TRUE(png.ok());
  EXPECT_NEAR(L.view.min.x(), 25.0, 1e-9);
  EXPECT_NEAR(L.view.max.x(), 40.0, 1e-9);
  EXPECT_NEAR(L.view.height(), 10.0, 1e-9);
  EXPECT_EQ(L.map_width, static_cast<int>(std::ceil(15.0 * L.pixels_per_metre)));
  const Image im = decode(*png);
  // Only the cut-off half is in view: no obstacle or reachable shade in the map area.
  for (int y = L.map_top; y < L.map_top + L.map_height; ++y)
    for (int x = 0; x < L.map_width; ++x) ASSERT_EQ(im.at(x, y), kBeige) << x << ", " << y;
  EXPECT_NEAR(L.scale_bar_m, io::scale_bar_length(L.width / L.pixels_per_metre), 1e-12);
  EXPECT_NEAR(L.scale_bar_px, L.scale_bar_m * L.pixels_per_metre, 1.0);
}

TEST(Render, LabelsOfCloseStopsAndPoisDoNotOverlap) {
  io::MapDrawing d = two_halves();
  for (int k = 0; k < 12; ++k) {
    d.stops.push_back({10.0 + 0.15 * k, 10.0 + 0.1 * (k % 3)});
    d.pois.push_back({Vec2d(10.2 + 0.2 * k, 10.4), "poi-" + std::to_string(k), k % 2 == 0});
  }
  io::MapLayout L;
  ASSERT_TRUE(io::render_map_png(d, &L).ok());
  EXPECT_EQ(static_cast<int>(L.labels.size()) + L.labels_dropped, 24);
  EXPECT_GE(L.labels.size(), 12u);  // half of them at least find room around the cluster
  // A few close stops all keep their numbers, moved aside.
  io::MapDrawing few = two_halves();
  for (int k = 0; k < 3; ++k) few.stops.push_back({20.0 + 0.3 * k, 10.0});
  io::MapLayout LF;
  ASSERT_TRUE(io::render_map_png(few, &LF).ok());
  EXPECT_EQ(LF.labels.size(), 3u);
  EXPECT_EQ(LF.labels_dropped, 0);
  for (std::size_t a = 0; a < L.labels.size(); ++a)
    for (std::size_t b = a + 1; b < L.labels.size(); ++b) {
      const auto& p = L.labels[a];
      const auto& q = L.labels[b];
      const bool overlap = p[0] < q[2] && q[0] < p[2] && p[1] < q[3] && q[1] < p[3];
      EXPECT_FALSE(overlap) << "labels " << a << " and " << b;
    }
}

TEST(Render, ThousandsOfPoisKeepTheirLabelsApart) {
  io::MapDrawing d = two_halves();
  d.pixels_per_metre = 100.0;  // POIs 50 x 30 pixels apart: many names fit, not all
  for (int k = 0; k < 5000; ++k)
    d.pois.push_back(
        {Vec2d(2.5 + 0.5 * (k % 75), 0.5 + 0.3 * (k / 75)), "P" + std::to_string(k), true});
  io::MapLayout L;
  ASSERT_TRUE(io::render_map_png(d, &L).ok());
  EXPECT_EQ(static_cast<int>(L.labels.size()) + L.labels_dropped, 5000);
  EXPECT_GT(L.labels.size(), 1000u);
  for (std::size_t a = 0; a < L.labels.size(); ++a)
    for (std::size_t b = a + 1; b < L.labels.size(); ++b) {
      const auto& p = L.labels[a];
      const auto& q = L.labels[b];
      ASSERT_FALSE(p[0] < q[2] && q[0] < p[2] && p[1] < q[3] && q[1] < p[3]) << a << ", " << b;
    }
}

TEST(Render, MapJobPictureIsCroppedToTheWorkAreaByDefault) {
  // A 60 x 60 m floor with a post; the start and two POIs in one corner.
  test::TempDir tmp;
  std::string xyz;
  auto at = [](int k) { return std::to_string(0.1 + 0.2 * k); };  // voxel centres
  for (int i = 0; i < 300; ++i)
    for (int j = 0; j < 300; ++j) xyz += at(i) + " " + at(j) + " 0.1\n";
  for (int k = 1; k < 10; ++k) xyz += "8.1 8.1 " + at(k) + "\n";
  test::write_bytes(tmp.file("floor.xyz"), xyz);
  test::write_bytes(tmp.file("s.yaml"),
                    "format: scantour-scenario/1\nname: corner\nstart: {x: 5, y: 5, yaw: 0}\n"
                    "pois:\n  - {id: a, x: 10, y: 6, z: 1}\n  - {id: b, x: 7, y: 11, z: 1}\n"
                    "map: {resolution: 0.2}\n");
  auto sc = io::read_scenario(tmp.file("s.yaml"));
  ASSERT_TRUE(sc.ok()) << sc.status().message();
  planner::MapJobOptions mo;
  mo.viewpoints = false;
  auto job = planner::run_map_job(tmp.file("floor.xyz"), *sc, mo);
  ASSERT_TRUE(job.ok()) << job.status().message();
  const io::MapDrawing d = io::map_drawing(*job);
  ASSERT_TRUE(d.view.has_value());
  // The work area spans x 5..10, y 5..11; with its margin it stays far inside the 60 m floor.
  EXPECT_LE(d.view->min.x(), 5.0);
  EXPECT_LE(d.view->min.y(), 5.0);
  EXPECT_GE(d.view->max.x(), 10.0);
  EXPECT_GE(d.view->max.y(), 11.0);
  EXPECT_LT(d.view->width(), 20.0);
  EXPECT_LT(d.view->height(), 20.0);
  EXPECT_FALSE(d.reachable.empty());
  io::MapLayout L;
  ASSERT_TRUE(io::render_map_png(d, &L).ok());
  EXPECT_LT(L.view.width(), 20.0);
  io::PictureOptions whole;
  whole.whole_map = true;
  const io::MapDrawing w = io::map_drawing(*job, {}, {}, whole);
  EXPECT_FALSE(w.view.has_value());
  io::MapLayout LW;
  ASSERT_TRUE(io::render_map_png(w, &LW).ok());
  EXPECT_GT(LW.view.width(), 55.0);
}

TEST(Render, TourCostHistogramHasBarsAndALineAtOursAndThePapers) {
  // Costs 10..20 (lo 10, hi 20): the plot spans x = 50..680, so ours (12) is drawn at x = 176
  // in red and the paper's (18) at x = 554 in blue, over grey bars.
  std::vector<double> costs;
  for (int k = 0; k <= 100; ++k) costs.push_back(10.0 + 0.1 * k);
  const auto png = io::tour_cost_histogram_png(costs, 12.0, 18.0, "costs");
  ASSERT_TRUE(png.ok()) << png.status().message();
  const Image im = decode(*png);
  ASSERT_EQ(im.w, 700);
  ASSERT_EQ(im.h, 360);
  auto rgb = [&](int x, int y) {
    const std::uint32_t p = im.at(x, y);
    return std::array<int, 3>{static_cast<int>(p >> 16), static_cast<int>((p >> 8) & 0xff),
                              static_cast<int>(p & 0xff)};
  };
  const auto red = rgb(175, 200), blue = rgb(553, 200), bar = rgb(370, 300);
  EXPECT_GT(red[0], 180);
  EXPECT_LT(red[2], 80);
  EXPECT_GT(blue[2], 180);
  EXPECT_LT(blue[0], 80);
  EXPECT_NEAR(bar[0], 140, 3) << "a grey bar";
  EXPECT_NEAR(bar[1], 153, 3);
  EXPECT_NEAR(bar[2], 179, 3);
  EXPECT_EQ(im.at(370, 330), kWhite) << "below the bars, above the caption";
  EXPECT_EQ(*io::tour_cost_histogram_png(costs, 12.0, 18.0, "costs"), *png);  // deterministic
  const auto none = io::tour_cost_histogram_png({}, 1.0, 2.0, "none");
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.status().code(), StatusCode::kInvalidInput);
}

TEST(Render, StackedLinePlotsAndGridMapPicturesDrawAndRefuseBadInput) {
  // Two panels 270 pixels apart: 900 x 600. A red line at y = 1 over x 0..10 in the first
  // panel: its y axis ends at 1.05, so the line sits at pixel row 40 + 230 - 230 / 1.05 = 51.
  io::PlotLine red{"red", {0.0, 10.0}, {1.0, 1.0}, 1.0, 0.0, 0.0, false};
  io::PlotLine grey{"grey", {0.0, 10.0}, {0.0, 2.0}, 0.5, 0.5, 0.5, true};
  const auto png = io::stacked_lines_png("t", {"a", "b"}, {{red}, {grey}}, 5.0, "step");
  ASSERT_TRUE(png.ok()) << png.status().message();
  const Image im = decode(*png);
  EXPECT_EQ(im.w, 900);
  EXPECT_EQ(im.h, 600);
  int reddest = 0;
  for (int y = 48; y <= 54; ++y) {
    const std::uint32_t p = im.at(300, y);
    reddest = std::max(reddest, static_cast<int>(p >> 16) - static_cast<int>((p >> 8) & 0xff));
  }
  EXPECT_GT(reddest, 100) << "the red line at y = 1";
  EXPECT_EQ(*io::stacked_lines_png("t", {"a", "b"}, {{red}, {grey}}, 5.0, "step"), *png);
  EXPECT_FALSE(io::stacked_lines_png("t", {"a"}, {{red}, {grey}}, 5.0, "step").ok());
  io::PlotLine bad = red;
  bad.y.pop_back();
  EXPECT_FALSE(io::stacked_lines_png("t", {"a"}, {{bad}}, 5.0, "step").ok());

  // A 10 x 10 grid of 1 m cells: (10 + 2 * 3) m at 12 pixels, plus the 24-pixel title line.
  Grid2D<double> g(GridGeometry{0.0, 0.0, 1.0, 10, 10}, 0.0);
  g(9, 9) = 1.0;  // the lightest cell, top right
  io::GridMapPicture pic;
  pic.map = &g;
  pic.title = "map";
  const auto map = io::grid_map_png(pic);
  ASSERT_TRUE(map.ok()) << map.status().message();
  const Image mi = decode(*map);
  EXPECT_EQ(mi.w, 192);
  EXPECT_EQ(mi.h, 216);
  EXPECT_GT(mi.at(36 + 9 * 12 + 6, 24 + 36 + 6) & 0xff, mi.at(36 + 6, 24 + 36 + 9 * 12 + 6) & 0xff)
      << "cell (9, 9) is lighter than cell (0, 0)";
  pic.overlay = true;
  pic.landmarks = {Vec2d(2.0, 2.0)};
  EXPECT_FALSE(io::grid_map_png(pic).ok()) << "a landmark without its selection flag";
  pic.selected = {true};
  EXPECT_TRUE(io::grid_map_png(pic).ok());
  pic.map = nullptr;
  EXPECT_FALSE(io::grid_map_png(pic).ok());
}

}  // namespace
}  // namespace scantour

namespace scantour {
namespace {

using test::near_rgb;
using test::Seen;

std::string dataset(const std::string& f) {
  return std::string(SCANTOUR_SOURCE_DIR) + "/datasets/" + f;
}

// A rendered plan of the nine rooms, read pixel by pixel, in both modes: arrow heads along the
// drive (wider than its line), only the chosen stops (no viewpoint squares unless asked for),
// and each POI's disc in the colour of its status: observed at a stop, while driving,
// observable but not planned (a POI the plan is made to leave out), not observable (one inside
// the closed central block).
TEST(Render, APlanPictureShowsArrowsChosenStopsAndPoiColoursByStatus) {
  auto sc = io::read_scenario(dataset("nine-rooms.scenario.yaml"));
  ASSERT_TRUE(sc.ok()) << sc.status().message();
  sc->pois.push_back({"inside", Vec3d(22.5, 22.5, 1.0)});
  for (const ObserveMode mode : {ObserveMode::kStops, ObserveMode::kDrive}) {
    PlannerOptions po;
    po.observe = mode;
    Planner planner(*sc, po);
    auto plan = planner.plan(dataset("nine-rooms.ply"));
    ASSERT_TRUE(plan.ok()) << plan.status().message();
    // The plan leaves POI "N" out (a drawing of it: the picture only reads `unobserved`).
    Plan shown = *plan;
    shown.unobserved.push_back({"N", UnobservedReason::kTimeLimit, "made to leave it out"});
    const io::MapDrawing d = io::plan_drawing(shown, *planner.job());
    io::MapLayout L;
    auto png = io::render_map_png(d, &L);
    ASSERT_TRUE(png.ok()) << png.status().message();
    const Image im = decode(*png);
    ASSERT_GT(im.w, 0);
    // Arrows: one every 90 pixels of the drive's length, each seen beside the line; chosen
    // stops only: no viewpoint square's blue anywhere; POI colours by status.
    const test::PlanPictureReading r = test::read_plan_picture(d, L, im);
    EXPECT_GE(static_cast<double>(L.arrows.size()), std::floor(r.drive_px / 90.0) - 1.0);
    EXPECT_GE(r.arrows_seen * 10, L.arrows.size() * 8)
        << r.arrows_seen << " of " << L.arrows.size();
    EXPECT_EQ(r.blue, 0u);
    std::map<Seen, int> seen;
    for (const auto& [id, s] : r.pois) {
      ++seen[s.first];
      if (id == "N") {
        EXPECT_EQ(s.first, Seen::kNotPlanned);
      }
      if (id == "inside") {
        EXPECT_EQ(s.first, Seen::kUnobservable);
      }
    }
    EXPECT_EQ(seen[Seen::kOther], 0);
    EXPECT_GT(seen[mode == ObserveMode::kDrive ? Seen::kDriving : Seen::kAtStop], 0);
    if (mode == ObserveMode::kStops) {
      // The map job's own picture draws every viewpoint as a square: the check above sees them.
      const Image all = decode(*io::render_map_png(io::map_drawing(*planner.job())));
      std::size_t squares = 0;
      for (const auto p : all.px) squares += near_rgb(p, 0.15, 0.35, 0.9, 3);
      EXPECT_GT(squares, 100u);
      // With --show-candidates the candidates come back, pale.
      io::PictureOptions with;
      with.show_candidates = true;
      const io::MapDrawing dc = io::plan_drawing(shown, *planner.job(), with);
      EXPECT_GT(dc.views.size(), d.views.size());
      EXPECT_NE(*io::render_map_png(dc), *png);
    }
  }
}

// path.png's goal: a dark red ring with a cross, at the goal, and a legend item.
TEST(Render, TheGoalOfADriveIsDrawn) {
  io::MapDrawing d = two_halves();
  const Image without = decode(*io::render_map_png(d));
  d.goal = Vec2d(10.0, 10.0);
  io::MapLayout L;
  const Image im = decode(*io::render_map_png(d, &L));
  const auto [x, y] = L.pixel(*d.goal);
  const int gx = static_cast<int>(std::lround(x)), gy = static_cast<int>(std::lround(y));
  EXPECT_TRUE(near_rgb(im.at(gx, gy), 0.6, 0.05, 0.05, 30)) << std::hex << im.at(gx, gy);
  EXPECT_TRUE(near_rgb(im.at(gx + 8, gy), 0.6, 0.05, 0.05, 40)) << std::hex << im.at(gx + 8, gy);
  EXPECT_FALSE(near_rgb(without.at(gx, gy), 0.6, 0.05, 0.05, 30));
}

// Issue 27, item 4: map sheets of a large plan (the 100-POI district's drive, drawn from its
// docs drawing files): the sheets tile the picture's extent (N x N, and by size with the last
// row and column cut), each draws the part of the drive inside it with arrows, its own scale bar
// and the same legend; the overview draws the grid.
TEST(MapSheets, TheSheetsTileThePlanAndEachDrawsTheDriveInsideIt) {
  auto d = io::read_drawing(std::string(SCANTOUR_SOURCE_DIR) +
                            "/docs/examples/pictures/district-drive.drawing.json");
  ASSERT_TRUE(d.ok()) << d.status().message();
  io::MapLayout whole;
  ASSERT_TRUE(io::render_map_png(*d, &whole).ok());
  const io::Rect& e = whole.view;
  auto area = [](const io::Rect& r) {
    return std::max(0.0, r.width()) * std::max(0.0, r.height());
  };
  for (const auto& [n, size] : {std::pair{2, 0.0}, std::pair{3, 0.0}, std::pair{0, 150.0}}) {
    auto grid = io::sheet_grid(e, n, size);
    ASSERT_TRUE(grid.ok()) << grid.status().message();
    const int cols = n > 0 ? n : static_cast<int>(std::ceil(e.width() / size));
    const int rows = n > 0 ? n : static_cast<int>(std::ceil(e.height() / size));
    ASSERT_EQ(grid->size(), static_cast<std::size_t>(rows * cols));
    double sum = 0.0;
    for (std::size_t a = 0; a < grid->size(); ++a) {
      const io::Rect& r = (*grid)[a].area;
      EXPECT_GE(r.min.x(), e.min.x() - 1e-9);
      EXPECT_LE(r.max.x(), e.max.x() + 1e-9);
      EXPECT_GE(r.min.y(), e.min.y() - 1e-9);
      EXPECT_LE(r.max.y(), e.max.y() + 1e-9);
      if (size > 0.0) {
        EXPECT_LE(r.width(), size + 1e-9);
      }
      sum += area(r);
      for (std::size_t b = a + 1; b < grid->size(); ++b) {
        const io::Rect& q = (*grid)[b].area;
        EXPECT_NEAR(area({r.min.cwiseMax(q.min), r.max.cwiseMin(q.max)}), 0.0, 1e-6);
      }
    }
    EXPECT_NEAR(sum, area(e), 1e-6 * area(e));  // no gap, no overlap: they tile it
  }
  EXPECT_FALSE(io::sheet_grid(e, 0, 0.0).ok());
  EXPECT_FALSE(io::sheet_grid(e, 0, 1.0).ok()) << "more than kMaxSheets sheets";

  std::vector<io::MapLayout> layouts;
  auto files = io::render_map_sheets(*d, 2, 0.0, "plan", &layouts);
  ASSERT_TRUE(files.ok()) << files.status().message();
  ASSERT_EQ(files->size(), 5u);
  ASSERT_EQ(layouts.size(), 5u);
  EXPECT_EQ((*files)[0].first, "plan-sheets.png");
  EXPECT_EQ((*files)[2].first, "plan-sheet-r1c2.png");
  // The overview: the drawing's picture with the sheet grid's dashes where the picture had none.
  const Image over = decode((*files)[0].second);
  EXPECT_EQ(over.w, whole.width);
  const Image plain = decode(*io::render_map_png(*d));
  const auto [mx, my] = whole.pixel({0.5 * (e.min.x() + e.max.x()), e.min.y() + 0.3 * e.height()});
  int changed = 0;
  for (int y = static_cast<int>(my) - 20; y <= static_cast<int>(my) + 20; ++y)
    for (int x = static_cast<int>(mx) - 2; x <= static_cast<int>(mx) + 2; ++x)
      changed += over.at(x, y) != plain.at(x, y);
  EXPECT_GT(changed, 10) << "the seam between the sheet columns is drawn";
  for (std::size_t k = 1; k < files->size(); ++k) {
    SCOPED_TRACE((*files)[k].first);
    const io::MapLayout& L = layouts[k];
    const Image im = decode((*files)[k].second);
    ASSERT_EQ(im.w, L.width);
    EXPECT_GT(L.pixels_per_metre, 1.5 * whole.pixels_per_metre);  // drawn larger
    EXPECT_GT(L.scale_bar_px, 0);
    EXPECT_EQ(L.height - L.legend_top, layouts[1].height - layouts[1].legend_top);  // one legend
    // The drive inside the sheet is drawn: its colour within 2 px of its poses (most of them;
    // stop discs and labels cover a few), with arrows along it.
    int inside = 0, drawn = 0;
    for (const auto& p : d->drive) {
      const auto [x, y] = L.pixel({p.x, p.y});
      if (x < 3 || y < L.map_top + 3 || x > L.map_width - 4 || y > L.map_top + L.map_height - 4)
        continue;
      ++inside;
      bool ok = false;
      for (int dy = -2; dy <= 2 && !ok; ++dy)
        for (int dx = -2; dx <= 2 && !ok; ++dx) {
          const auto c = im.at(static_cast<int>(x) + dx, static_cast<int>(y) + dy);
          ok = near_rgb(c, 0.45, 0.1, 0.65, 30) || near_rgb(c, 0.85, 0.1, 0.1, 30) ||
               near_rgb(c, 0.28, 0.02, 0.42, 30) || near_rgb(c, 0.55, 0.02, 0.02, 30);
        }
      drawn += ok;
    }
    EXPECT_GT(inside, 100);
    EXPECT_GE(drawn * 10, inside * 9) << drawn << " of " << inside;
    int arrows = 0;
    for (const auto& a : L.arrows)
      arrows +=
          a[0] >= 0 && a[0] < L.map_width && a[1] >= L.map_top && a[1] < L.map_top + L.map_height;
    EXPECT_GT(arrows, 5);
  }
}

}  // namespace
}  // namespace scantour
