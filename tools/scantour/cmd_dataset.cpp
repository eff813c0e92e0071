// scantour dataset NAME -o DIR: the synthetic benchmark scenes as point clouds + scenario.

#include "cli.hpp"
#include "scantour/io/files.hpp"
#include "scantour/io/render.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/synthetic/scenes.hpp"

namespace scantour::cli {
namespace {

struct DatasetOptions {
  std::string scene;
  std::string out_dir;
  bool overwrite = false;
};

int run(const DatasetOptions& o, const GlobalOptions& g) {
  auto scene = synthetic::scene_by_name(o.scene);
  if (!scene.ok()) {
    report_error(g, scene.status());
    return kExitUsage;
  }
  if (auto s = io::ensure_directory(o.out_dir); !s.ok()) {
    report_error(g, s);
    return kExitError;
  }
  const std::vector<Vec3f> points = synthetic::sample_surfaces(*scene);
  const std::string base = o.out_dir + "/" + scene->name;
  const auto ow = o.overwrite ? io::Overwrite::kYes : io::Overwrite::kNo;
  const std::string comment =
      "scantour synthetic scene " + scene->name + ", seed " + std::to_string(scene->seed);
  struct Out {
    std::string path;
    std::string bytes;
  };
  // A picture to check the scene by eye.
  io::TopDownStyle style;
  style.title = scene->name + ": " + std::to_string(points.size()) + " points, " +
                std::to_string(scene->scenario.pois.size()) + " POIs";
  style.pixels_per_metre = scene->interior.size().x() > 30 ? 16.0 : 40.0;
  auto png = io::render_topdown_png(points, Vec3d::Zero(), scene->scenario, style);
  if (!png.ok()) {
    report_error(g, png.status().with_context(base + ".png"));
    return kExitError;
  }
  const std::vector<Out> outs = {
      {base + ".ply", io::encode_ply_binary(points, comment)},
      {base + ".pcd", io::encode_pcd_binary(points)},
      {base + ".scenario.yaml", io::format_scenario(scene->scenario, comment)},
      {base + ".png", std::move(png).value()}};
  // Check every target first, so that a refusal leaves nothing half written.
  for (const auto& f : outs) {
    if (auto s = io::check_target(f.path, f.bytes, ow); !s.ok()) {
      report_error(g, s);
      return kExitError;
    }
  }
  for (const auto& f : outs) {
    if (auto s = io::write_file_atomic(f.path, f.bytes, ow); !s.ok()) {
      report_error(g, s);
      return kExitError;
    }
  }
  if (g.json) {
    nlohmann::json files = nlohmann::json::array();
    for (const auto& f : outs) files.push_back({{"path", f.path}, {"bytes", f.bytes.size()}});
    std::cout << nlohmann::json{{"scene", scene->name}, {"points", points.size()}, {"files", files}}
                     .dump(2)
              << "\n";
  } else if (!g.quiet) {
    std::cout << scene->name << ": " << points.size() << " points\n";
    for (const auto& f : outs)
      std::cout << "  wrote " << f.path << " (" << f.bytes.size() << " bytes)\n";
  }
  return kExitOk;
}

}  // namespace

Runner add_dataset(CLI::App& app, const GlobalOptions& g) {
  auto o = std::make_shared<DatasetOptions>();
  app.add_option("scene", o->scene, "cross-room (the paper's scene A) or nine-rooms (scene B)")
      ->required();
  app.add_option("-o,--output", o->out_dir,
                 "Folder to write NAME.ply, NAME.pcd, NAME.scenario.yaml")
      ->required();
  app.add_flag("--overwrite", o->overwrite, "Replace files of the same name in the folder");
  return [o, &g] { return run(*o, g); };
}

}  // namespace scantour::cli
