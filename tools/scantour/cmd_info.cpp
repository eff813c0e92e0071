// scantour info FILE...: what is in a point-cloud file and what cleaning keeps of it.

#include <cmath>
#include <iomanip>
#include <sstream>

#include "cli.hpp"
#include "scantour/cloud/cloud.hpp"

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
  if (const int rc = read_scenario_arg(g, o.scenario, scenario); rc != kExitOk) return rc;
  int code = kExitOk;
  Status first_error;  // under --json also the result's "error"
  auto file_error = [&](const Status& s) {
    error_line(s);
    if (first_error.ok()) first_error = s;
    code = kExitError;
  };
  nlohmann::json all = nlohmann::json::array();
  for (const auto& path : o.files) {
    if (cloud::is_octomap_file(path)) {
      auto h = cloud::read_octomap_header(path);
      if (!h.ok()) {
        file_error(h.status());
        all.push_back({{"path", path}, {"error", h.status().message()}});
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
      file_error(c.status());
      all.push_back({{"path", path}, {"error", c.status().message()}});
      continue;
    }
    nlohmann::json j = to_json(*c);
    if (scenario) {
      const Status s = scenario->validate_against(c->bounds, 0.5 * scenario->sensor.max_range);
      j["scenario"] = {{"path", o.scenario}, {"fits", s.ok()}, {"message", s.message()}};
      if (!s.ok()) file_error(s.with_context(o.scenario));
    }
    if (g.json) {
      all.push_back(j);
    } else if (!g.quiet) {
      print_text(*c);
      if (scenario && j["scenario"]["fits"].get<bool>())
        std::cout << "  scenario: " << o.scenario << " fits this scan\n";
    }
  }
  if (g.json) {
    nlohmann::json j = {{"files", all}};
    if (!first_error.ok()) j["error"] = error_json(first_error);
    std::cout << json_text(j, 2) << "\n";
  }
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
