// scantour dataset NAME -o DIR: the synthetic benchmark scenes as point clouds + scenario;
// scantour dataset district --blocks N --pois K --seed S -o DIR: a synthetic city district;
// scantour dataset city --tiles N --pois K -o DIR: a synthetic city in tiles (cmd_dataset_city).

#include <algorithm>
#include <cstdio>

#include "cli.hpp"
#include "dataset_city.hpp"
#include "scantour/io/files.hpp"
#include "scantour/io/render.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/synthetic/district.hpp"
#include "scantour/synthetic/scenes.hpp"

namespace scantour::cli {
namespace {

struct DatasetOptions {
  std::string scene;
  std::string out_dir;
  bool overwrite = false;
  int blocks = 4;
  int pois = 100;
  std::uint64_t seed = 1;
  bool pcd = false;
  int tiles = 2;
  int tile_size = 1000;
  bool merged = false;
  std::vector<std::string> only_tiles;
  const CLI::Option* tiles_option = nullptr;
  const CLI::Option* pois_option = nullptr;
  // The options of one scene or two, and the scenes they apply to.
  std::vector<std::pair<const CLI::Option*, std::vector<std::string>>> scene_options;
};

struct Out {
  std::string path;
  std::string bytes;
  std::size_t size = 0;  ///< of the bytes, kept when they move to the writer
};

/// Writes the files into `dir` all or nothing (io::OutputSet): a refusal or a failure leaves the
/// folder as it was.
int write_all(const std::string& dir, std::vector<Out>& outs, io::Overwrite ow,
              const GlobalOptions& g) {
  io::OutputSet set(dir, ow);
  for (auto& f : outs) {
    f.size = f.bytes.size();
    set.add(f.path.substr(dir.size() + 1), std::move(f.bytes));
  }
  if (auto s = set.commit(); !s.ok()) return fail(g, s);
  return kExitOk;
}

int run_district(const DatasetOptions& o, const GlobalOptions& g) {
  if (o.pois > 20000)
    return usage_error(g,
                       Status::Invalid("--pois: a district holds 1 to 20000 POIs (got " +
                                       std::to_string(o.pois) + ")"),
                       "dataset");
  synthetic::DistrictParams params;
  params.blocks = o.blocks;
  params.pois = o.pois;
  params.seed = o.seed;
  auto district = synthetic::make_district(params);
  if (!district.ok()) {
    return usage_error(g, district.status(), "dataset");
  }
  const synthetic::District& d = *district;
  const std::vector<Vec3f> points = synthetic::sample_district(d);
  const std::string base = o.out_dir + "/district";
  const std::string comment = "scantour synthetic district, " + std::to_string(o.blocks) + " x " +
                              std::to_string(o.blocks) + " blocks, " + std::to_string(o.pois) +
                              " POIs, seed " + std::to_string(o.seed);
  std::size_t alleys = 0;
  for (const auto& b : d.blocks) alleys += b.has_alley;
  io::TopDownStyle style;
  style.title = "district " + std::to_string(o.blocks) + " x " + std::to_string(o.blocks) +
                " blocks: " + std::to_string(points.size()) + " points, " + std::to_string(o.pois) +
                " POIs";
  const double extent = std::max(d.extent.size().x(), d.extent.size().y());
  style.pixels_per_metre = std::clamp(2000.0 / extent, 0.5, 16.0);
  auto png = io::render_topdown_png(points, Vec3d::Zero(), d.scenario, style);
  if (!png.ok()) return fail(g, png.status().with_context(base + ".png"));
  std::vector<Out> outs;
  outs.push_back({base + ".ply", io::encode_ply_binary(points, comment)});
  if (o.pcd) outs.push_back({base + ".pcd", io::encode_pcd_binary(points)});
  outs.push_back({base + ".scenario.yaml", io::format_scenario(d.scenario, comment)});
  outs.push_back({base + ".png", std::move(png).value()});
  if (const int rc = write_all(o.out_dir, outs, overwrite_rule(o.overwrite), g); rc != kExitOk)
    return rc;
  if (g.json) {
    nlohmann::json files = nlohmann::json::array();
    for (const auto& f : outs) files.push_back({{"path", f.path}, {"bytes", f.size}});
    std::cout << json_text(nlohmann::json{{"scene", "district"},
                                          {"blocks", o.blocks},
                                          {"pois", o.pois},
                                          {"seed", o.seed},
                                          {"extent_m", {d.extent.size().x(), d.extent.size().y()}},
                                          {"alleys", alleys},
                                          {"parked_cars", d.cars.size()},
                                          {"lamp_posts", d.posts.size() / 2},
                                          {"facades", d.facades.size()},
                                          {"points", points.size()},
                                          {"files", files}},
                           2)
              << "\n";
  } else if (!g.quiet) {
    auto count = [](std::size_t n, const char* one, const char* many) {
      return std::to_string(n) + " " + (n == 1 ? one : many);
    };
    std::printf("district: %d x %d blocks, %.0f x %.0f m; %s, %s, %s; %s; %zu points\n", o.blocks,
                o.blocks, d.extent.size().x(), d.extent.size().y(),
                count(alleys, "alley", "alleys").c_str(),
                count(d.cars.size(), "parked car", "parked cars").c_str(),
                count(d.posts.size() / 2, "lamp post", "lamp posts").c_str(),
                count(static_cast<std::size_t>(o.pois), "POI", "POIs").c_str(), points.size());
    for (const auto& f : outs) std::cout << "  wrote " << f.path << " (" << f.size << " bytes)\n";
  }
  return kExitOk;
}

int run(const DatasetOptions& o, const GlobalOptions& g) {
  for (const auto& [opt, scenes] : o.scene_options) {
    if (opt->count() == 0 || std::find(scenes.begin(), scenes.end(), o.scene) != scenes.end())
      continue;
    std::string where;
    for (const auto& sc : scenes)
      where += (where.empty() ? "'dataset " : " and 'dataset ") + sc + "'";
    return usage_error(g,
                       Status::Invalid(opt->get_name() + " applies to " + where +
                                       " only, not to '" + o.scene + "'"),
                       "dataset");
  }
  if (o.scene == "district") return run_district(o, g);
  if (o.scene == "city") {
    for (const CLI::Option* opt : {o.tiles_option, o.pois_option})
      if (opt->count() == 0)
        return usage_error(
            g, Status::Invalid("'dataset city' needs " + opt->get_name() + " (--tiles N --pois K)"),
            "dataset");
    CityArgs a;
    a.out_dir = o.out_dir;
    a.overwrite = o.overwrite;
    a.tiles = o.tiles;
    a.tile_size = o.tile_size;
    a.pois = o.pois;
    a.seed = o.seed;
    a.merged = o.merged;
    for (const std::string& t : o.only_tiles) {
      int i = -1, j = -1;
      char tail = 0;
      if (std::sscanf(t.c_str(), "%d,%d%c", &i, &j, &tail) != 2)
        return usage_error(
            g, Status::Invalid("--tile '" + t + "' is not I,J (a column and a row, from 0)"),
            "dataset");
      a.only.emplace_back(i, j);
    }
    return run_city(a, g);
  }
  auto scene = synthetic::scene_by_name(o.scene);
  if (!scene.ok()) {
    return usage_error(g, scene.status(), "dataset");
  }
  const std::vector<Vec3f> points = synthetic::sample_surfaces(*scene);
  const std::string base = o.out_dir + "/" + scene->name;
  const std::string comment =
      "scantour synthetic scene " + scene->name + ", seed " + std::to_string(scene->seed);
  // A picture to check the scene by eye.
  io::TopDownStyle style;
  style.title = scene->name + ": " + std::to_string(points.size()) + " points, " +
                std::to_string(scene->scenario.pois.size()) + " POIs";
  style.pixels_per_metre = scene->interior.size().x() > 30 ? 16.0 : 40.0;
  auto png = io::render_topdown_png(points, Vec3d::Zero(), scene->scenario, style);
  if (!png.ok()) return fail(g, png.status().with_context(base + ".png"));
  std::vector<Out> outs = {{base + ".ply", io::encode_ply_binary(points, comment)},
                           {base + ".pcd", io::encode_pcd_binary(points)},
                           {base + ".scenario.yaml", io::format_scenario(scene->scenario, comment)},
                           {base + ".png", std::move(png).value()}};
  if (const int rc = write_all(o.out_dir, outs, overwrite_rule(o.overwrite), g); rc != kExitOk)
    return rc;
  if (g.json) {
    nlohmann::json files = nlohmann::json::array();
    for (const auto& f : outs) files.push_back({{"path", f.path}, {"bytes", f.size}});
    std::cout << json_text(
                     nlohmann::json{
                         {"scene", scene->name}, {"points", points.size()}, {"files", files}},
                     2)
              << "\n";
  } else if (!g.quiet) {
    std::cout << scene->name << ": " << points.size() << " points\n";
    for (const auto& f : outs) std::cout << "  wrote " << f.path << " (" << f.size << " bytes)\n";
  }
  return kExitOk;
}

}  // namespace

Runner add_dataset(CLI::App& app, const GlobalOptions& g) {
  auto o = std::make_shared<DatasetOptions>();
  app.add_option("scene", o->scene,
                 "cross-room (the paper's scene A), nine-rooms (scene B), district (a synthetic "
                 "city district) or city (a synthetic city in LAS tiles with a campaign file)")
      ->required();
  add_output_args(app, o->out_dir, o->overwrite,
                  "Folder to write NAME.ply, NAME.pcd, NAME.scenario.yaml, NAME.png (city: "
                  "tiles/, campaign.yaml, pois.yaml, city.scenario.yaml, city.png)");
  auto only = [&](CLI::Option* opt, std::vector<std::string> scenes) {
    o->scene_options.emplace_back(opt, std::move(scenes));
  };
  only(app.add_option("--blocks", o->blocks,
                      "district: N x N blocks (1 to " +
                          std::to_string(synthetic::kMaxDistrictBlocks) + "; default 4)")
           ->check(CLI::Range(1, synthetic::kMaxDistrictBlocks)),
       {"district"});
  CLI::Option* pois = app.add_option("--pois", o->pois,
                                     "district, city: number of POIs (district 1 to 20000, "
                                     "default 100; city 1 to 200000, required)")
                          ->check(CLI::Range(1, 200000));
  o->pois_option = pois;
  only(pois, {"district", "city"});
  only(app.add_option("--seed", o->seed,
                      "district, city: seed of the layout and the sampling (default 1)")
           ->check(CLI::NonNegativeNumber),
       {"district", "city"});
  only(app.add_flag("--pcd", o->pcd,
                    "district: also write district.pcd (the same points as district.ply)"),
       {"district"});
  CLI::Option* tiles = app.add_option("--tiles", o->tiles, "city: N x N tiles (1 to 20; required)")
                           ->check(CLI::Range(1, 20));
  o->tiles_option = tiles;
  only(tiles, {"city"});
  only(app.add_option("--tile-size", o->tile_size,
                      "city: a tile's side in whole metres (100 to 5000; default 1000)")
           ->check(CLI::Range(100, 5000)),
       {"city"});
  only(app.add_flag("--merged", o->merged,
                    "city: also write city.las, every tile's points in one file (cities up to "
                    "5000 m across)"),
       {"city"});
  only(app.add_option("--tile", o->only_tiles,
                      "city: write only tile I,J (column I from the west, row J from the south, "
                      "from 0; repeatable): to rewrite a tile or split the work")
           ->take_all(),
       {"city"});
  return [o, &g] { return run(*o, g); };
}

}  // namespace scantour::cli
