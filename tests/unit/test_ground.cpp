// Ground on sparse sweeps and the footprint stand rule (docs/algorithms.md, "Ground on sparse
// sweeps"): constructed sweeps and alleys, and the real single sweeps in ../shared/data/real.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>

#include "scantour/cloud/cloud.hpp"
#include "scantour/density/navigability.hpp"
#include "scantour/density/occupancy_map.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/motion/vehicle.hpp"
#include "scantour/planner/map_job.hpp"
#include "scantour/planner/planner.hpp"
#include "scantour/synthetic/district.hpp"
#include "scantour/visibility/occlusion.hpp"
#include "scantour/visibility/viewpoints.hpp"

namespace scantour {
namespace {

using density::NavigabilityGrid;
using density::NavigabilityOptions;
using density::Traversability;

constexpr double kDeg = M_PI / 180.0;

/// One sweep of a spinning LiDAR at (0, 0, h) over flat ground at z = 0: a ring per beam from
/// `lowest` up to `highest` depression angle (degrees, `spacing` apart), a point every 0.1
/// degrees of azimuth, and a wall x = 12, |y| <= 5, 0 <= z <= 3 that hides the ground behind it.
std::vector<Vec3f> ring_sweep(double h, double lowest, double highest, double spacing) {
  std::vector<Vec3f> pts;
  const double wall_x = 12.0, wall_half = 5.0, wall_top = 3.0;
  for (double phi = lowest; phi >= highest - 1e-9; phi -= spacing) {
    const double d = h / std::tan(phi * kDeg);
    for (int a = 0; a < 3600; ++a) {
      const double az = a * 0.1 * kDeg;
      const double x = d * std::cos(az), y = d * std::sin(az);
      if (x > wall_x) {  // the ray from the sensor crosses the wall's plane first
        const double t = wall_x / x;
        if (std::abs(y * t) <= wall_half) continue;
      }
      pts.emplace_back(static_cast<float>(x), static_cast<float>(y), 0.0f);
    }
  }
  for (double y = -wall_half; y <= wall_half; y += 0.05)
    for (double z = 0.0; z <= wall_top; z += 0.05)
      pts.emplace_back(static_cast<float>(wall_x + 0.02), static_cast<float>(y),
                       static_cast<float>(z));
  return pts;
}

NavigabilityOptions sweep_options(const Vec3d& sensor) {
  NavigabilityOptions o;
  o.vehicle_height = 1.6;
  o.pass_radius = 0.9;
  o.stand_radius = 0.5 * std::hypot(4.5, 1.8);
  o.vehicle_length = 4.5;
  o.vehicle_width = 1.8;
  o.sensor = sensor;
  return o;
}

/// Share of the free cells that are in the component of the cell holding `at` (0 if none).
/// The free cells, the passable ones (clearance for the vehicle's width), those in the piece
/// (component) that holds the sensor, and the largest piece.
struct Pieces {
  std::size_t free = 0, passable = 0, in_sensor = 0, largest = 0;
  bool sensor_passable = false;
  /// Share of the free area in the sensor's piece (the cells by walls and at the scan's rim,
  /// closer to them than half the vehicle's width, are free and in no piece).
  double share() const {
    return free ? static_cast<double>(in_sensor) / static_cast<double>(free) : 0.0;
  }
  /// Share of the passable area in the sensor's piece.
  double passable_share() const {
    return passable ? static_cast<double>(in_sensor) / static_cast<double>(passable) : 0.0;
  }
};
Pieces pieces(const NavigabilityGrid& g, const Vec2d& at) {
  Pieces p;
  const auto& geo = g.geometry();
  const auto c = geo.cell_of(at.x(), at.y());
  const int comp = c ? g.component(c->first, c->second) : -1;
  p.sensor_passable = comp >= 0;
  std::map<int, std::size_t> size;
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i) {
      if (g.state(i, j) != Traversability::kFree) continue;
      ++p.free;
      const int k = g.component(i, j);
      if (k < 0) continue;
      ++p.passable;
      ++size[k];
      if (k == comp) ++p.in_sensor;
    }
  for (const auto& [k, n] : size) p.largest = std::max(p.largest, n);
  return p;
}

TEST(Ground, SparseRingsAroundTheSensorBecomeOnePieceAndTheWallStays) {
  const double h = 1.8;
  const auto pts = ring_sweep(h, 25.0, 6.0, 1.0);  // 1 degree apart: gaps of 0.4 to 2.6 m
  auto map = density::OccupancyMap::from_points(pts, 0.1);
  ASSERT_TRUE(map.ok()) << map.status().message();
  const Vec3d sensor(0, 0, h);

  // Without the sensor (today's ground): the rings are lines, the blind circle is unknown.
  NavigabilityOptions scan = sweep_options(sensor);
  scan.sensor.reset();
  auto before = NavigabilityGrid::build(*map, pts, scan);
  ASSERT_TRUE(before.ok()) << before.status().message();
  const Pieces b = pieces(*before, Vec2d::Zero());
  EXPECT_FALSE(b.sensor_passable);

  auto grid = NavigabilityGrid::build(*map, pts, sweep_options(sensor));
  ASSERT_TRUE(grid.ok()) << grid.status().message();
  const auto& g = *grid;
  const auto& geo = g.geometry();
  EXPECT_NEAR(g.sensor_height(), h, 0.05);
  EXPECT_GT(g.num_blind_filled(), 0u);
  const Pieces a = pieces(g, Vec2d::Zero());
  std::cout << "rings: free " << b.free << " -> " << a.free << " cells; in the sensor's piece "
            << b.in_sensor << " -> " << a.in_sensor << " (" << a.share() * 100 << "% of free, "
            << a.passable_share() * 100 << "% of passable)\n";
  ASSERT_TRUE(a.sensor_passable);
  EXPECT_GE(a.passable_share(), 0.99);
  EXPECT_GE(a.share(), 0.85);

  // Every cell 1.5 to 16 m from the sensor, not by the wall or in its shadow, is in one piece:
  // the sensor's. (The last ring gap before the wall, up to 1 m, stays unknown: its far side
  // is the wall, not ground; cells closer to it than 0.9 m are in no piece.)
  const auto sc = geo.cell_of(0.0, 0.0);
  const int comp = g.component(sc->first, sc->second);
  std::size_t ring_cells = 0, in_piece = 0;
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i) {
      const Vec2d c = geo.center(i, j);
      const double d = c.norm();
      if (d < 1.5 || d > 16.0) continue;
      if (c.x() > 9.0 && std::abs(c.y()) < 1.5 + c.x() * 6.5 / 12.0) continue;  // wall, shadow
      ++ring_cells;
      in_piece += g.component(i, j) == comp;
    }
  EXPECT_EQ(in_piece, ring_cells);

  // The wall is an obstacle; its shadow (no ray reached it) is not ground.
  for (double y = -4.5; y <= 4.5; y += 0.5) {
    const auto w = geo.cell_of(12.05, y);
    ASSERT_TRUE(w);
    EXPECT_EQ(g.state(w->first, w->second), Traversability::kObstacle) << y;
    const auto s = geo.cell_of(15.0, y * 1.1);
    if (!s) continue;
    EXPECT_NE(g.state(s->first, s->second), Traversability::kFree) << "shadow at y " << y;
  }
  // Heights stay on the plane.
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i)
      if (g.state(i, j) == Traversability::kFree) {
        ASSERT_NEAR(g.ground(i, j), 0.0, 0.05);
      }
}

TEST(Ground, AHoleWiderThanTheRingGapsStaysUnknown) {
  // A patch that returned nothing (a dark car, a puddle): 4 rings missing over 20 degrees of
  // azimuth, a 5 m gap where the rings around are 0.8 to 1.2 m apart. Ground on both sides
  // along every ray, but no ring spacing explains it.
  auto pts = ring_sweep(1.8, 25.0, 6.0, 1.0);
  std::erase_if(pts, [](const Vec3f& p) {
    const double d = p.head<2>().norm(), az = std::atan2(p.y(), p.x()) / kDeg;
    return p.z() < 0.01f && d > 8.0 && d < 12.0 && az > 80.0 && az < 100.0;
  });
  auto map = density::OccupancyMap::from_points(pts, 0.1);
  ASSERT_TRUE(map.ok());
  auto g = NavigabilityGrid::build(*map, pts, sweep_options(Vec3d(0, 0, 1.8)));
  ASSERT_TRUE(g.ok());
  const auto& geo = g->geometry();
  std::size_t hole = 0, hole_free = 0, beside = 0, beside_free = 0;
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i) {
      const Vec2d c = geo.center(i, j);
      const double d = c.norm(), az = std::atan2(c.y(), c.x()) / kDeg;
      if (d < 8.5 || d > 11.5) continue;
      const bool free = g->state(i, j) == Traversability::kFree;
      if (az > 82.0 && az < 98.0) {
        ++hole;
        hole_free += free;
      } else if (az > 110.0 && az < 170.0) {  // the same ranges where the rings are whole
        ++beside;
        beside_free += free;
      }
    }
  EXPECT_EQ(hole_free, 0u) << "of " << hole;
  EXPECT_EQ(beside_free, beside);
}

/// A 6 m wide alley between two walls, 30 m long, its floor sampled every 5 cm.
std::vector<Vec3f> alley(double width) {
  std::vector<Vec3f> pts;
  const double half = 0.5 * width;
  for (double x = 0.0; x <= 30.0; x += 0.05) {
    for (double y = -half; y <= half; y += 0.05)
      pts.emplace_back(static_cast<float>(x), static_cast<float>(y), 0.0f);
    for (double z = 0.0; z <= 3.0; z += 0.05) {
      pts.emplace_back(static_cast<float>(x), static_cast<float>(-half - 0.05f),
                       static_cast<float>(z));
      pts.emplace_back(static_cast<float>(x), static_cast<float>(half + 0.05f),
                       static_cast<float>(z));
    }
  }
  return pts;
}

struct AlleyStands {
  std::size_t stand = 0, stand_any_heading = 0;
};

/// Builds the alley's grid for a 4.5 x 1.8 m car and checks every standable cell against the
/// drive's own footprint check and against the walls.
AlleyStands car_in_alley(double width) {
  const auto pts = alley(width);
  auto map = density::OccupancyMap::from_points(pts, 0.1);
  EXPECT_TRUE(map.ok());
  VehicleParams car;
  car.length = 4.5;
  car.width = 1.8;
  car.min_turning_radius = 5.0;
  NavigabilityOptions o = sweep_options(Vec3d::Zero());
  o.sensor.reset();
  auto g = NavigabilityGrid::build(*map, pts, o);
  EXPECT_TRUE(g.ok());
  // The old rule: half the diagonal (2.42 m) of clearance, so that any heading fits.
  NavigabilityOptions any_heading = o;
  any_heading.vehicle_length = any_heading.vehicle_width = 0.0;
  auto old = NavigabilityGrid::build(*map, pts, any_heading);
  EXPECT_TRUE(old.ok());
  const auto& geo = g->geometry();
  AlleyStands out;
  const motion::FootprintChecker checker(*g, car);
  for (int j = 0; j < geo.height; ++j)
    for (int i = 0; i < geo.width; ++i) {
      out.stand_any_heading += old->standable(i, j);
      if (!g->standable(i, j)) continue;
      ++out.stand;
      // The drive agrees: the footprint fits there in some heading of its 72.
      const Vec2d c = geo.center(i, j);
      bool fits = false;
      for (int b = 0; b < 72 && !fits; ++b) fits = checker.free(c.x(), c.y(), b * M_PI / 36 - M_PI);
      EXPECT_TRUE(fits) << "cell " << i << ", " << j;
      // ... and the car does fit: its centre at least half its width from each wall.
      EXPECT_LE(std::abs(c.y()), 0.5 * width - 0.9 + 1e-6);
    }
  if (width >= 2.0 + 0.5) {
    // Along the alley's middle, away from its open ends, the car stands.
    for (double x = 5.0; x <= 25.0; x += 1.0) {
      const auto c = geo.cell_of(x, 0.05);
      EXPECT_TRUE(c && g->standable(c->first, c->second)) << width << " m alley at x " << x;
    }
  }
  return out;
}

TEST(Stand, ACarStandsInNarrowAlleysWhereItFitsInSomeHeading) {
  // 6 m: both rules find a strip in the middle; the footprint rule a wider one.
  const AlleyStands six = car_in_alley(6.0);
  EXPECT_GT(six.stand, six.stand_any_heading);
  EXPECT_GT(six.stand, 1000u);
  // 4 m: less than the car's diagonal, so no heading-free place, but it fits along the alley.
  const AlleyStands four = car_in_alley(4.0);
  EXPECT_EQ(four.stand_any_heading, 0u);
  EXPECT_GT(four.stand, 1000u);
  // 2 m: too narrow for the car (1.8 m wide, the walls' cells taken) in any heading.
  const AlleyStands two = car_in_alley(2.0);
  EXPECT_EQ(two.stand, 0u);
  std::cout << "standable cells (footprint rule / any heading): 6 m " << six.stand << " / "
            << six.stand_any_heading << ", 4 m " << four.stand << " / " << four.stand_any_heading
            << ", 2 m " << two.stand << "\n";
}

TEST(Ground, ScenarioKeys) {
  const std::string base =
      "format: scantour-scenario/1\nstart: {x: 0, y: 0}\npois:\n  - {id: A, x: 1, y: 1, z: 1}\n";
  auto sc = io::parse_scenario(base +
                                   "map: {ground: sweep, sensor_origin: [1, 2, 3], beam_spacing: "
                                   "0.007, max_gap: 4, self_radius: 0}\n",
                               "s.yaml");
  ASSERT_TRUE(sc.ok()) << sc.status().message();
  EXPECT_EQ(sc->map.ground, MapParams::Ground::kSweep);
  ASSERT_TRUE(sc->map.sensor_origin);
  EXPECT_EQ(*sc->map.sensor_origin, Vec3d(1, 2, 3));
  EXPECT_DOUBLE_EQ(sc->map.beam_spacing, 0.007);
  EXPECT_DOUBLE_EQ(sc->map.max_gap, 4.0);
  EXPECT_EQ(sc->map.self_radius, 0.0);
  // Written and read back the same.
  auto again = io::parse_scenario(io::format_scenario(*sc, ""), "again.yaml");
  ASSERT_TRUE(again.ok()) << again.status().message();
  EXPECT_EQ(again->map.ground, MapParams::Ground::kSweep);
  EXPECT_EQ(*again->map.sensor_origin, Vec3d(1, 2, 3));
  EXPECT_EQ(again->map.self_radius, 0.0);
  // The sensor reaches the grid's options in the local frame.
  const auto o = NavigabilityOptions::from_scenario(*sc, Vec3d(1, 1, 1));
  ASSERT_TRUE(o.sensor);
  EXPECT_EQ(*o.sensor, Vec3d(0, 1, 2));
  EXPECT_EQ(o.self_radius, 0.0);
  for (const char* bad :
       {"map: {ground: rings}\n", "map: {sensor_origin: [1, 2]}\n", "map: {beam_spacing: 0}\n",
        "map: {max_gap: -1}\n", "map: {self_radius: .nan}\n"}) {
    auto b = io::parse_scenario(base + bad, "bad.yaml");
    EXPECT_FALSE(b.ok()) << bad;
    if (!b.ok()) {
      EXPECT_NE(b.status().message().find("map."), std::string::npos) << b.status().message();
    }
  }
}

TEST(Stand, ACarGetsViewpointsInTheSixMetreAlleysOfASyntheticDistrict) {
  synthetic::DistrictParams dp;
  dp.blocks = 2;
  dp.pois = 30;
  dp.seed = 1;
  dp.alley_min = dp.alley_max = 6.0;
  auto d = synthetic::make_district(dp);
  ASSERT_TRUE(d.ok()) << d.status().message();
  Scenario sc = d->scenario;
  sc.vehicle.length = 4.5;
  sc.vehicle.width = 1.8;
  sc.vehicle.min_turning_radius = 5.0;
  const auto pts = synthetic::sample_district(*d);
  auto map = density::OccupancyMap::from_points(pts, sc.map.resolution);
  ASSERT_TRUE(map.ok());
  const auto opt = NavigabilityOptions::from_scenario(sc, Vec3d::Zero());
  auto grid = NavigabilityGrid::build(*map, pts, opt);
  ASSERT_TRUE(grid.ok()) << grid.status().message();
  NavigabilityOptions any_heading = opt;
  any_heading.vehicle_length = any_heading.vehicle_width = 0.0;
  auto old = NavigabilityGrid::build(*map, pts, any_heading);
  ASSERT_TRUE(old.ok());
  const auto& geo = grid->geometry();
  std::size_t alleys = 0;
  for (const auto& b : d->blocks) {
    if (!b.has_alley) continue;
    ++alleys;
    std::size_t stand = 0, stand_old = 0;
    for (int j = 0; j < geo.height; ++j)
      for (int i = 0; i < geo.width; ++i) {
        const Vec2d c = geo.center(i, j);
        if (c.x() < b.alley.min.x() || c.x() > b.alley.max.x() || c.y() < b.alley.min.y() ||
            c.y() > b.alley.max.y())
          continue;
        stand += grid->standable(i, j);
        stand_old += old->standable(i, j);
      }
    std::cout << "alley of block " << b.bx << "," << b.by << ": " << stand
              << " standable cells for the car (" << stand_old << " in any heading)\n";
    EXPECT_GT(stand, 10u) << "alley of block " << b.bx << "," << b.by;
    EXPECT_GE(stand, stand_old);
  }
  ASSERT_GT(alleys, 0u);
  // And the POIs are seen from stands the car can take: none is out of range.
  std::vector<Vec3d> pois;
  for (const Poi& p : sc.pois) pois.push_back(p.position);
  auto occ = visibility::make_embree_occlusion(*map);
  ASSERT_TRUE(occ.ok());
  auto vs = visibility::compute_viewpoints(*grid, *map, **occ, pois, {sc.start.x, sc.start.y},
                                           visibility::ViewpointOptions::from_scenario(sc));
  ASSERT_TRUE(vs.ok()) << vs.status().message();
  EXPECT_FALSE(vs->viewpoints.empty());
  for (const auto& u : vs->unobserved)
    EXPECT_NE(u.reason, visibility::Unobservable::kOutOfRange) << sc.pois[u.poi.index()].id;
  std::cout << "district: " << vs->viewpoints.size() << " viewpoints, " << vs->unobserved.size()
            << " of " << pois.size() << " POIs unobserved\n";
}

// ---- Real single sweeps -------------------------------------------------------------------

std::string real(const std::string& rel) {
  return std::string(SCANTOUR_SHARED_DIR) + "/data/real/" + rel;
}

struct Sweep {
  std::string name, file;
  /// The car (4.5 x 1.8 m, 5 m turning radius) or, where the scanner stood too tight for it
  /// (smrt-velodyne: returns up to 0.5 m above the sensor 2 to 3.5 m from it over two thirds
  /// of the circle), the default survey robot (1.2 x 0.8 m).
  bool car = true;
  /// The least share of the passable area in the scanner's piece. On the pjlab street the
  /// road (about 13 m wide, filled over 60 m) lies between kerbs (steps over 0.15 m) and tree
  /// rows; the fields beyond them are separate pieces of about the same area (the road is 48%
  /// at 0.2 m). On smrt-velodyne returns ring the scanner at 2.5 m with narrow openings: its
  /// piece is the blind circle and a little more (about 21%), so only a plan is asked for there.
  double min_share = 0.6;
};
void PrintTo(const Sweep& s, std::ostream* os) {
  *os << s.name;
}

class RealSweep : public ::testing::TestWithParam<Sweep> {};

Scenario sweep_scenario(bool car) {
  Scenario s;
  s.start = {0.0, 0.0, 0.0};
  if (car) {
    s.vehicle.length = 4.5;
    s.vehicle.width = 1.8;
    s.vehicle.height = 1.6;
    s.vehicle.min_turning_radius = 5.0;
  }
  s.sensor.height = 1.8;
  s.sensor.max_range = 30.0;
  // 0.2 m keeps each case to a second or two; SCANTOUR_SWEEP_RESOLUTION (m) measures at another.
  s.map.resolution = 0.2;
  if (const char* r = std::getenv("SCANTOUR_SWEEP_RESOLUTION")) s.map.resolution = std::atof(r);
  s.map.max_step = 0.15;
  return s;
}

/// POIs from the cloud's own points: points 0.15 to 2.5 m above the ground near them (kerbs,
/// walls, poles, trunks), 5 to 25 m from the sensor, spread over the azimuth (the first such
/// point, in file order, of each of `n` sectors).
std::vector<Poi> pois_from_cloud(const cloud::PointCloud& c, const NavigabilityGrid& g, int n) {
  std::vector<Poi> out;
  std::vector<char> taken(static_cast<std::size_t>(n), 0);
  const auto& geo = g.geometry();
  for (const Vec3f& p : c.points) {
    const double d = p.head<2>().norm();
    if (d < 5.0 || d > 25.0) continue;
    const auto cell = geo.cell_of(p.x(), p.y());
    if (!cell) continue;
    // The ground within 1 m (any free cell).
    float ground = std::numeric_limits<float>::quiet_NaN();
    for (int dj = -5; dj <= 5 && std::isnan(ground); ++dj)
      for (int di = -5; di <= 5 && std::isnan(ground); ++di)
        if (geo.contains(cell->first + di, cell->second + dj) &&
            g.state(cell->first + di, cell->second + dj) == Traversability::kFree)
          ground = g.ground(cell->first + di, cell->second + dj);
    if (std::isnan(ground) || p.z() - ground < 0.15 || p.z() - ground > 2.5) continue;
    const int k =
        std::clamp(static_cast<int>((std::atan2(p.y(), p.x()) + M_PI) / (2 * M_PI) * n), 0, n - 1);
    if (taken[static_cast<std::size_t>(k)]) continue;
    taken[static_cast<std::size_t>(k)] = 1;
    // 0.3 m toward the sensor, off the surface (a POI in an occupied voxel is another part of
    // issue 13).
    const Vec3f off = -p.normalized() * 0.3f;
    const Vec3d q = (p + Vec3f(off.x(), off.y(), 0.0f)).cast<double>() + c.origin;
    out.push_back({"P" + std::to_string(out.size()), q});
  }
  return out;
}

TEST_P(RealSweep, TheScannersPieceCoversMostOfTheGroundAndACarGetsAPlan) {
  const Sweep& sw = GetParam();
  if (!std::filesystem::exists(sw.file)) GTEST_SKIP() << sw.file << " is absent (../shared)";
  Scenario sc = sweep_scenario(sw.car);
  planner::MapJobOptions mo;
  mo.viewpoints = false;
  // Today's ground (map.ground: scan) against the sweep's.
  Scenario scan_sc = sc;
  scan_sc.map.ground = MapParams::Ground::kScan;
  auto before = planner::run_map_job(sw.file, scan_sc, mo);
  ASSERT_TRUE(before.ok()) << before.status().message();
  auto job = planner::run_map_job(sw.file, sc, mo);
  ASSERT_TRUE(job.ok()) << job.status().message();
  const auto& g = *job->grid;
  const double res = g.geometry().resolution;
  auto m2 = [&](std::size_t n) { return static_cast<double>(n) * res * res; };
  const Pieces b = pieces(*before->grid, Vec2d::Zero() - job->origin.head<2>());
  const Pieces a = pieces(g, Vec2d::Zero() - job->origin.head<2>());
  std::cout << sw.name << " (" << g.geometry().width << " x " << g.geometry().height << " cells of "
            << g.geometry().resolution << " m): free " << b.free << " -> " << a.free
            << "; largest piece " << m2(b.largest) << " -> " << m2(a.largest)
            << " m2; the scanner's piece " << m2(b.in_sensor) << " -> " << m2(a.in_sensor)
            << " m2 = " << a.share() * 100 << "% of the free, " << a.passable_share() * 100
            << "% of the passable area; sensor " << g.sensor_height()
            << " m above the ground; filled " << g.num_gap_filled() << " gap + "
            << g.num_blind_filled() << " blind cells, " << g.num_self_cleared()
            << " cleared as the scanning vehicle, in " << job->times.navigability << " s\n";
  RecordProperty("free_share_in_scanner_piece", std::to_string(a.share()));
  RecordProperty("passable_share_in_scanner_piece", std::to_string(a.passable_share()));
  ASSERT_TRUE(a.sensor_passable) << "the scanner's own position must be drivable";
  EXPECT_GE(a.passable_share(), sw.min_share);
  if (sw.min_share > 0.5) {
    EXPECT_EQ(a.in_sensor, a.largest) << "the scanner's piece is the largest";
  }
  EXPECT_GT(a.in_sensor, 2 * b.in_sensor);

  // A car starting where the scanner stood, with POIs on the cloud's own points.
  sc.pois = pois_from_cloud(*job->cloud, g, 24);
  ASSERT_GE(sc.pois.size(), 5u);
  PlannerOptions po;
  po.tour_seconds = 10.0;
  po.arc_seconds = 2.0;
  po.arc_expansions = 30000;
  po.prove_steps = 0;
  po.refine_arcs = 40;
  Planner planner(sc, po);
  auto plan = planner.plan(sw.file);
  ASSERT_TRUE(plan.ok()) << plan.status().message();
  std::cout << sw.name << ": " << plan->stops.size() << " stops, "
            << sc.pois.size() - plan->unobserved.size() << " of " << sc.pois.size()
            << " POIs observed, " << plan->length << " m\n";
  for (std::size_t k = 0; k < std::min<std::size_t>(3, plan->unobserved.size()); ++k)
    std::cout << "  " << plan->unobserved[k].id << ": " << plan->unobserved[k].reason << ": "
              << plan->unobserved[k].message << "\n";
  EXPECT_GE(plan->stops.size(), 1u);
  EXPECT_FALSE(plan->drive.empty());
}

INSTANTIATE_TEST_SUITE_P(
    Shared, RealSweep,
    ::testing::Values(
        Sweep{"pjlab_street", real("pjlab-street/lidar2camera_manual_calib_0.pcd"), true, 0.4},
        Sweep{"pjlab_open_area", real("pjlab-street/top_center_lidar_2021-10-26-16-21-29-468.pcd")},
        Sweep{"smrt_velodyne_robot", real("smrt-velodyne/251370668.pcd"), false, 0.0},
        Sweep{"kitti00_frame0", real("kitti00/000000.bin")}),
    [](const auto& param_info) { return param_info.param.name; });

}  // namespace
}  // namespace scantour
