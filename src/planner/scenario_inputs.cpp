// A scenario completed from the scan's CRS and a POI file (planner/scenario_inputs.hpp).

#include "scantour/planner/scenario_inputs.hpp"

#include <filesystem>

#include "scantour/io/las.hpp"
#include "scantour/io/poi_layer.hpp"

namespace scantour::planner {

Result<CompletedScenario> complete_scenario(Scenario scenario, const ScenarioInputs& in) {
  CompletedScenario out;
  const std::optional<int> given = scenario.epsg;
  // Only a regular file is opened here (a FIFO would block the open): the scan's reader refuses
  // the others with its own message.
  std::error_code ec;
  if (!in.scan.empty() && std::filesystem::is_regular_file(in.scan, ec) &&
      !cloud::is_octomap_file(in.scan)) {
    auto w = io::adopt_scan_crs(scenario, in.scenario_file, in.scan);
    if (!w.ok()) return w.status();
    if (!w->empty()) out.warnings.push_back(*w);
  }
  out.changed = scenario.epsg != given;
  if (!in.pois_file.empty()) {
    auto layer = io::read_poi_layer(in.pois_file, scenario.epsg);
    if (!layer.ok()) return layer.status();
    if (layer->needs_heights() && in.scan.empty() && in.points) {
      if (auto s = io::fill_poi_heights(*layer, *in.points); !s.ok()) return s;
    } else if (layer->needs_heights()) {
      if (in.scan.empty() || cloud::is_octomap_file(in.scan))
        return Status::Invalid(in.pois_file +
                               ": holds 2-D points, whose heights come from the scan's points "
                               "(a point cloud, not " +
                               (in.scan.empty() ? std::string("stored stages") : in.scan) +
                               "): give their z");
      auto cloud = cloud::load_cloud(in.scan, in.clean);
      if (!cloud.ok()) return cloud.status();
      std::vector<double> xyz;
      xyz.reserve(cloud->points.size() * 3);
      for (const Vec3f& p : cloud->points) {
        const Vec3d q = cloud->origin + p.cast<double>();
        xyz.insert(xyz.end(), {q.x(), q.y(), q.z()});
      }
      if (auto s = io::fill_poi_heights(*layer, xyz); !s.ok()) return s;
    }
    scenario.pois = layer->to_pois();
    out.changed = true;
  }
  if (auto s = scenario.validate(); !s.ok()) return s.with_context(in.scenario_file);
  out.scenario = std::move(scenario);
  return out;
}

}  // namespace scantour::planner
