// scantour info FILE...: what is in a point-cloud file and what cleaning keeps of it.

#include <cmath>
#include <iomanip>
#include <sstream>

#include "cli.hpp"
#include "scantour/cloud/cloud.hpp"
#include "scantour/io/scenario_io.hpp"

namespace scantour::cli {
namespace {

struct InfoOptions {
  std::vector<std::string> files;
  CleanFlags clean;
  std::vector<double> origin;
  std::string scenario;
};

std::string f3(double v) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(3) << v;
  return s.str();
}

nlohmann::json vec(const Vec3d& v) {
  return {v.x(), v.y(), v.z()};
}

nlohmann::json to_json(const cloud::PointCloud& c) {
  nlohmann::json fields = nlohmann::json::array();
  for (const auto& f : c.fields)
    fields.push_back({{"name", f.name}, {"type", f.type}, {"count", f.count}});
  const auto& s = c.stats;
  return {{"path", c.source},
          {"format", cloud::to_string(c.format)},
          {"encoding", c.encoding},
          {"fields", fields},
          {"points_read", s.points_read},
          {"points_kept", s.kept},
          {"dropped",
           {{"nonfinite", s.dropped_nonfinite},
            {"zero", s.dropped_zero},
            {"crop", s.dropped_crop},
            {"range", s.dropped_range},
            {"merged_by_voxel", s.merged_by_voxel}}},
          {"bounds", {{"min", vec(c.bounds.min)}, {"max", vec(c.bounds.max)}}},
          {"local_origin", vec(c.origin)},
          {"warnings", c.warnings}};
}

void print_text(const cloud::PointCloud& c) {
  const auto& s = c.stats;
  std::cout << c.source << "\n";
  std::cout << "  format:   " << cloud::to_string(c.format) << " (" << c.encoding << ")\n";
  std::cout << "  fields:  ";
  for (const auto& f : c.fields)
    std::cout << " " << f.name << ":" << f.type
              << (f.count > 1 ? "[" + std::to_string(f.count) + "]" : "");
  std::cout << "\n";
  std::cout << "  points:   " << s.points_read << " read, " << s.kept << " kept\n";
  std::cout << "  dropped:  " << s.dropped_nonfinite << " NaN/Inf, " << s.dropped_zero
            << " at (0,0,0), " << s.dropped_crop << " by the crop box, " << s.dropped_range
            << " by the range filter; " << s.merged_by_voxel << " merged into voxels\n";
  const Vec3d size = c.bounds.size();
  std::cout << "  bounds:   x " << f3(c.bounds.min.x()) << " .. " << f3(c.bounds.max.x()) << ", y "
            << f3(c.bounds.min.y()) << " .. " << f3(c.bounds.max.y()) << ", z "
            << f3(c.bounds.min.z()) << " .. " << f3(c.bounds.max.z()) << "  (" << f3(size.x())
            << " x " << f3(size.y()) << " x " << f3(size.z()) << " m, scan frame)\n";
  std::cout << "  origin:   " << f3(c.origin.x()) << " " << f3(c.origin.y()) << " "
            << f3(c.origin.z()) << "  (local = scan - origin)\n";
  for (const auto& w : c.warnings) std::cout << "  warning:  " << w << "\n";
}

int run(const InfoOptions& o, const GlobalOptions& g) {
  cloud::CleanOptions opt = clean_options(o.clean);
  if (!o.origin.empty()) opt.origin = Vec3d(o.origin[0], o.origin[1], o.origin[2]);
  if (auto s = opt.validate(); !s.ok()) return usage_error(g, s.with_context("options"), "info");
  std::optional<Scenario> scenario;
  if (!o.scenario.empty()) {
    auto sc = io::read_scenario(o.scenario);
    if (!sc.ok()) {
      report_error(g, sc.status());
      return kExitError;
    }
    scenario = std::move(sc).value();
  }
  int code = kExitOk;
  nlohmann::json all = nlohmann::json::array();
  for (const auto& path : o.files) {
    if (cloud::is_octomap_file(path)) {
      auto h = cloud::read_octomap_header(path);
      if (!h.ok()) {
        error_line(h.status().message());
        all.push_back({{"path", path}, {"error", h.status().message()}});
        code = kExitError;
        continue;
      }
      if (g.json) {
        all.push_back({{"path", path},
                       {"format", "OctoMap"},
                       {"tree", h->id},
                       {"resolution", h->resolution},
                       {"nodes", h->nodes},
                       {"data_bytes", h->data_bytes}});
      } else {
        std::cout << path << "\n  format:   OctoMap " << h->id << " (binary), resolution "
                  << h->resolution << " m, " << h->nodes << " nodes, " << h->data_bytes
                  << " bytes of tree data\n  note:     an occupancy map, not a point cloud\n";
      }
      continue;
    }
    auto c = cloud::load_cloud(path, opt);
    if (!c.ok()) {
      error_line(c.status().message());
      all.push_back({{"path", path}, {"error", c.status().message()}});
      code = kExitError;
      continue;
    }
    nlohmann::json j = to_json(*c);
    if (scenario) {
      const Status s = scenario->validate_against(c->bounds, 0.5 * scenario->sensor.max_range);
      j["scenario"] = {{"path", o.scenario}, {"fits", s.ok()}, {"message", s.message()}};
      if (!s.ok()) {
        error_line(o.scenario + ": " + s.message());
        code = kExitError;
      }
    }
    if (g.json) {
      all.push_back(j);
    } else if (!g.quiet) {
      print_text(*c);
      if (scenario && j["scenario"]["fits"].get<bool>())
        std::cout << "  scenario: " << o.scenario << " fits this scan\n";
    }
  }
  if (g.json) std::cout << json_text(nlohmann::json{{"files", all}}, 2) << "\n";
  return code;
}

}  // namespace

Runner add_info(CLI::App& app, const GlobalOptions& g) {
  auto o = std::make_shared<InfoOptions>();
  app.add_option("files", o->files, "Point-cloud files (.pcd .ply .las .bin .xyz .csv .txt .pts)")
      ->required();
  add_clean_flags(app, o->clean);
  app.add_option("--origin", o->origin, "Local origin x,y,z (default: automatic)")
      ->delimiter(',')
      ->expected(3);
  app.add_option("--scenario", o->scenario, "Check a scenario file against each scan's bounds");
  return [o, &g] { return run(*o, g); };
}

}  // namespace scantour::cli
