// scantour dataset city --tiles N --pois K [--tile-size M] [--seed S] -o DIR: a synthetic city
// as N x N LAS tiles in EPSG 25832 with a campaign file (docs/cli.md, docs/formats.md).

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <memory>
#include <sstream>

#include "dataset_city.hpp"
#include "progress.hpp"
#include "scantour/io/files.hpp"
#include "scantour/io/las.hpp"
#include "scantour/io/render.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/planner/tile.hpp"
#include "scantour/synthetic/city.hpp"

namespace scantour::cli {
namespace {

std::uint8_t asprs_class(synthetic::Surface s) {
  switch (s) {
    case synthetic::Surface::kGround:
    case synthetic::Surface::kKerb:
      return 2;  // ground
    case synthetic::Surface::kFacade:
      return 6;  // building
    default:
      return 1;  // unclassified: parked cars, lamp posts
  }
}

std::string tile_name(int i, int j) {
  return "tile_" + std::to_string(i) + "_" + std::to_string(j);
}

/// Streams the points of `region` into a LAS file whose offset is the region's south-west
/// corner (the points' millimetres are its integers).
Status write_region_las(const synthetic::City& city, const synthetic::Region& region,
                        const std::string& path, std::uint64_t& points) {
  io::LasInfo info;
  info.offset = Vec3d(
      static_cast<double>(city.params.easting) + static_cast<double>(region.x0) / 1000.0,
      static_cast<double>(city.params.northing) + static_cast<double>(region.y0) / 1000.0, 0.0);
  info.epsg = city.params.epsg;
  io::LasFileWriter las(path, info);
  std::vector<io::LasPoint> chunk;
  points = synthetic::sample_city(city, region, [&](std::span<const synthetic::CityPoint> pts) {
    chunk.resize(pts.size());
    for (std::size_t k = 0; k < pts.size(); ++k)
      chunk[k] = {pts[k].x, pts[k].y, pts[k].z, asprs_class(pts[k].surface)};
    las.add(chunk);
  });
  return las.finish();
}

/// Points the layout will give, from its surface areas (a check of the disk before the work).
double estimated_points(const synthetic::City& c) {
  const synthetic::District& d = c.district;
  double area = d.extent.size().x() * d.extent.size().y();
  for (const auto& f : d.footprints) area -= f.box.size().x() * f.box.size().y();
  for (const auto& f : d.facades) area += (f.wall.u1 - f.wall.u0) * (f.wall.z1 - f.wall.z0);
  const double s = d.params.resolution / 2;
  return area / (s * s) * 1.03;  // kerbs, cars and posts add about 3%
}

/// The nearest existing folder at or above `dir` (where its files will go).
std::filesystem::path existing_ancestor(std::filesystem::path p) {
  std::error_code ec;
  p = std::filesystem::absolute(p, ec);
  while (!p.empty() && !std::filesystem::exists(p, ec) && p != p.parent_path()) p = p.parent_path();
  return p;
}

std::string gigabytes(double bytes) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(1) << bytes / 1e9 << " GB";
  return o.str();
}

std::string campaign_yaml(const synthetic::City& c, const std::string& comment) {
  const Scenario& s = c.scenario;
  const auto d = [](double v) { return io::format_double(v); };
  std::ostringstream o;
  o << "# " << comment << "\n"
    << "format: scantour-campaign/1\n"
    << "name: city\n"
    << "epsg: " << c.params.epsg << "\n"
    << "scans: tiles\n"
    << "tile_size: " << c.params.tile_size << "\n"
    << "tile_origin: [" << c.params.easting << ", " << c.params.northing << "]\n"
    << "# halo: " << d(std::round(100.0 * planner::default_halo(s, s.sensor.max_range)) / 100.0)
    << "  # m read around a tile; unset: 2R + B + half-diagonal + window + 1 m, this\n"
    << "start: {x: " << d(s.start.x) << ", y: " << d(s.start.y) << ", yaw: " << d(s.start.yaw)
    << "}\n"
    << "end: {x: " << d(s.start.x) << ", y: " << d(s.start.y) << ", yaw: " << d(s.start.yaw)
    << "}\n"
    << "observe: " << to_string(s.observe) << "\n"
    << io::format_platform(s) << "pois: pois.yaml\n";
  return o.str();
}

io::CityPicture city_picture(const synthetic::City& c, const std::string& title) {
  io::CityPicture pic;
  pic.min = Vec2d(static_cast<double>(c.params.easting), static_cast<double>(c.params.northing));
  pic.tiles = c.params.tiles;
  pic.tile_size = c.params.tile_size;
  auto moved = [&](const Box3d& b) {
    Box3d m = b;
    const Vec2d lo = c.to_scan(b.min.x(), b.min.y()), hi = c.to_scan(b.max.x(), b.max.y());
    m.min.x() = lo.x();
    m.min.y() = lo.y();
    m.max.x() = hi.x();
    m.max.y() = hi.y();
    return m;
  };
  for (const auto& f : c.district.footprints) pic.buildings.push_back(moved(f.box));
  for (const auto& b : c.district.sidewalks) pic.sidewalks.push_back(moved(b));
  for (const auto& car : c.district.cars) pic.cars.push_back(moved(car.box));
  for (const Poi& p : c.scenario.pois) pic.pois.push_back(p.position);
  pic.start = c.scenario.start;
  pic.title = title;
  pic.pixels_per_metre = std::clamp(2000.0 / c.params.side(), 0.1, 8.0);
  return pic;
}

/// The checks a city's arguments need beyond each option's own range, before any work; a
/// usage error names the option.
int check_sizes(const CityArgs& a, const GlobalOptions& g) {
  const long long side = static_cast<long long>(a.tiles) * a.tile_size;
  if (side > synthetic::CityParams::kMaxSide)
    return usage_error(
        g,
        Status::Invalid("--tiles " + std::to_string(a.tiles) + " x --tile-size " +
                        std::to_string(a.tile_size) + " make a city " + std::to_string(side) +
                        " m across; at most " + std::to_string(synthetic::CityParams::kMaxSide) +
                        " m (400 km^2)"),
        "dataset");
  if (a.merged && side > 5000)
    return usage_error(g,
                       Status::Invalid("--merged writes one file of the whole city, for cities "
                                       "up to 5000 m across (this one is " +
                                       std::to_string(side) + " m)"),
                       "dataset");
  return kExitOk;
}

void progress(const GlobalOptions& g, std::size_t done, std::size_t total,
              const std::string& what) {
  if (g.quiet || g.json) return;
  const auto filled = done * 20 / std::max<std::size_t>(total, 1);
  if (!stderr_is_terminal()) {
    // Not a terminal (a log): a line at each tenth of the files, no frames.
    const std::size_t step = std::max<std::size_t>(total / 10, 1);
    if (done % step == 0 || done == total)
      std::cerr << "progress: " << done << " of " << total << " files (" << what << ")\n";
    return;
  }
  std::cerr << "\r[" << std::string(filled, '#') << std::string(20 - filled, ' ') << "] " << done
            << " of " << total << " files (" << what << ")" << std::string(8, ' ') << std::flush;
  if (done == total) std::cerr << "\n";
}

std::size_t alley_count(const synthetic::City& c) {
  std::size_t alleys = 0;
  for (const auto& b : c.district.blocks) alleys += b.has_alley;
  return alleys;
}

/// campaign.yaml, pois.yaml, city.scenario.yaml and city.png.
void add_small_files(io::OutputSet& set, const synthetic::City& c, const std::string& comment,
                     const CityArgs& a) {
  const int n = a.tiles;
  set.add("campaign.yaml", campaign_yaml(c, comment));
  set.add("pois.yaml",
          "# " + comment + "\nformat: scantour-pois/1\n" + io::format_pois(c.scenario.pois));
  set.add("city.scenario.yaml", io::format_scenario(c.scenario, comment));
  const std::string title = "city " + std::to_string(n) + " x " + std::to_string(n) + " tiles of " +
                            std::to_string(a.tile_size) + " m (EPSG " +
                            std::to_string(c.params.epsg) + "): " + std::to_string(a.pois) +
                            " POIs";
  set.add("city.png", io::render_city_png(city_picture(c, title)));
}

/// The summary: text, or JSON under --json.
void report(const GlobalOptions& g, const synthetic::City& c, const CityArgs& a,
            const std::vector<std::pair<int, int>>& tiles, const std::vector<std::uint64_t>& points,
            const std::vector<std::string>& paths, const std::vector<std::uintmax_t>& sizes) {
  std::uint64_t total = 0;
  for (std::size_t k = 0; k < tiles.size(); ++k) total += points[k];
  const int n = a.tiles;
  if (g.json) {
    nlohmann::json list = nlohmann::json::array(), out = nlohmann::json::array();
    for (std::size_t k = 0; k < tiles.size(); ++k) {
      const Box3d b = c.tile_bounds(tiles[k].first, tiles[k].second);
      list.push_back({{"name", tile_name(tiles[k].first, tiles[k].second)},
                      {"path", paths[k]},
                      {"min", {b.min.x(), b.min.y()}},
                      {"max", {b.max.x(), b.max.y()}},
                      {"points", points[k]}});
    }
    for (std::size_t k = 0; k < paths.size(); ++k)
      out.push_back({{"path", paths[k]}, {"bytes", sizes[k]}});
    std::cout << json_text(nlohmann::json{{"scene", "city"},
                                          {"tiles", n},
                                          {"tile_size_m", a.tile_size},
                                          {"pois", a.pois},
                                          {"seed", a.seed},
                                          {"epsg", c.params.epsg},
                                          {"origin", {c.params.easting, c.params.northing}},
                                          {"extent_m", {c.params.side(), c.params.side()}},
                                          {"blocks", c.district.params.blocks},
                                          {"alleys", alley_count(c)},
                                          {"parked_cars", c.district.cars.size()},
                                          {"lamp_posts", c.district.posts.size() / 2},
                                          {"facades", c.district.facades.size()},
                                          {"points", total},
                                          {"tile_files", list},
                                          {"files", out}},
                           2)
              << "\n";
  } else if (!g.quiet) {
    std::printf(
        "city: %d x %d tiles of %d m (EPSG %d, south-west corner %lld, %lld); %d x %d "
        "blocks, %zu alleys, %zu parked cars, %zu lamp posts; %d POIs; %llu points in "
        "%zu tiles\n",
        n, n, a.tile_size, c.params.epsg, static_cast<long long>(c.params.easting),
        static_cast<long long>(c.params.northing), c.district.params.blocks,
        c.district.params.blocks, alley_count(c), c.district.cars.size(),
        c.district.posts.size() / 2, a.pois, static_cast<unsigned long long>(total), tiles.size());
    for (std::size_t k = 0; k < paths.size(); ++k)
      std::cout << "  wrote " << paths[k] << " (" << sizes[k] << " bytes)\n";
  }
}

}  // namespace

int run_city(const CityArgs& a, const GlobalOptions& g) {
  if (const int rc = check_sizes(a, g); rc != kExitOk) return rc;
  synthetic::CityParams params;
  params.tiles = a.tiles;
  params.tile_size = a.tile_size;
  params.pois = a.pois;
  params.seed = a.seed;
  auto built = synthetic::make_city(params);
  if (!built.ok()) return usage_error(g, built.status(), "dataset");
  const synthetic::City& c = *built;
  double facade_m = 0.0;
  for (const auto& f : c.district.facades)
    if (f.footprint >= 0) facade_m += f.wall.u1 - f.wall.u0;
  if (a.pois > facade_m)
    return usage_error(
        g,
        Status::Invalid("--pois " + std::to_string(a.pois) +
                        " is more than one POI a metre of the city's " +
                        std::to_string(static_cast<long long>(facade_m)) + " m of facades"),
        "dataset");
  // The disk: the tiles (and the merged file) at 20 bytes a point, before any is generated.
  const double points_guess = estimated_points(c);
  const double share = a.only.empty() ? (a.merged ? 2.0 : 1.0)
                                      : static_cast<double>(a.only.size()) / (a.tiles * a.tiles);
  const double bytes_guess = points_guess * 20.0 * share;  // with --tile, those tiles' share
  std::error_code ec;
  const auto space = std::filesystem::space(existing_ancestor(a.out_dir), ec);
  if (!ec && bytes_guess > static_cast<double>(space.available))
    return fail(g, Status::Io(a.out_dir + ": the city needs about " + gigabytes(bytes_guess) +
                              " and the file system has " +
                              gigabytes(static_cast<double>(space.available)) + " free"));

  const int n = a.tiles;
  if (a.merged && !a.only.empty())
    return usage_error(g, Status::Invalid("--merged writes the whole city: not with --tile"),
                       "dataset");
  for (const auto& [i, j] : a.only)
    if (i < 0 || i >= n || j < 0 || j >= n)
      return usage_error(
          g,
          Status::Invalid("--tile " + std::to_string(i) + "," + std::to_string(j) +
                          " is not a tile of " + std::to_string(n) + " x " + std::to_string(n) +
                          " (columns and rows 0 to " + std::to_string(n - 1) + ")"),
          "dataset");
  const std::string comment = "scantour synthetic city: " + std::to_string(n) + " x " +
                              std::to_string(n) + " tiles of " + std::to_string(a.tile_size) +
                              " m, " + std::to_string(a.pois) + " POIs, seed " +
                              std::to_string(a.seed) + ", EPSG " + std::to_string(params.epsg);
  io::OutputSet set(a.out_dir, overwrite_rule(a.overwrite));
  // The tiles row by row from the south-west (or those asked for), then the merged file.
  std::vector<std::pair<int, int>> tiles = a.only;
  if (tiles.empty())
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) tiles.emplace_back(i, j);
  std::vector<std::string> names;
  for (const auto& [i, j] : tiles) names.push_back("tiles/" + tile_name(i, j) + ".las");
  const bool whole = a.only.empty();
  if (whole && a.merged) names.push_back("city.las");
  const std::size_t files = names.size();
  if (whole)
    for (const char* f : {"campaign.yaml", "pois.yaml", "city.scenario.yaml", "city.png"})
      names.push_back(f);
  for (const auto& name : names) set.expect(name);
  if (auto s = set.check(); !s.ok()) return fail(g, s);  // before the work

  std::vector<std::uint64_t> points(files, 0);
  std::size_t done = 0;
  for (std::size_t k = 0; k < files; ++k) {
    const bool merged = k == tiles.size();
    const synthetic::Region region =
        merged ? synthetic::city_region(c)
               : synthetic::tile_region(c, tiles[k].first, tiles[k].second);
    set.add_writer(names[k], [&, region, k](const std::string& path) {
      Status s = write_region_las(c, region, path, points[k]);
      progress(g, ++done, files, names[k]);
      return s;
    });
  }
  if (whole) add_small_files(set, c, comment, a);
  std::vector<std::string> paths = set.paths();
  std::vector<std::uintmax_t> sizes;
  if (auto s = set.commit(); !s.ok()) return fail(g, s);
  for (const auto& p : paths) sizes.push_back(std::filesystem::file_size(p, ec));
  report(g, c, a, tiles, points, paths, sizes);
  return kExitOk;
}

}  // namespace scantour::cli
