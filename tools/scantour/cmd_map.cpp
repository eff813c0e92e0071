// scantour map SCAN [--scenario S] -o DIR: occupancy, navigability, viewpoints and a picture.

#include <chrono>
#include <iomanip>

#include "cli.hpp"
#include "scantour/core/text.hpp"
#include "scantour/planner/map_job.hpp"
#include "scantour/planner/poi_merge.hpp"

namespace scantour::cli {
namespace {

struct MapOptions : ScanArgs {
  double fill_radius = -1.0;
  std::vector<double> ray_origin;
  std::string geometry = "quads";
  int threads = 2;
};

/// The ids merged into POI k of the job's scenario (none when nothing merged).
const std::vector<std::string>& merged_of(const planner::MapJob& job, std::size_t k) {
  static const std::vector<std::string> none;
  return k < job.merged_ids.size() ? job.merged_ids[k] : none;
}

int run(const MapOptions& o, const GlobalOptions& g) {
  ScanInputs in;
  if (const int rc = read_scan_inputs(g, o, "map", in); rc != kExitOk) return rc;
  planner::MapJobOptions opt;
  opt.clean = in.clean;
  if (o.fill_radius >= 0.0) opt.fill_radius = o.fill_radius;
  if (o.resolution > 0) opt.resolution = o.resolution;
  if (!o.ray_origin.empty())
    opt.ray_origin = Vec3d(o.ray_origin[0], o.ray_origin[1], o.ray_origin[2]);
  opt.geometry = o.geometry == "boxes" ? visibility::EmbreeGeometry::kUserBoxes
                                       : visibility::EmbreeGeometry::kExposedQuads;
  opt.threads = o.threads;
  // Colocated POIs are one POI for the viewpoints and the picture (planner/poi_merge.hpp).
  std::vector<std::vector<std::string>> merged_ids;
  if (in.scenario && in.scenario->validate().ok()) {  // read checked; merged only then
    const auto merge =
        planner::merge_pois(*in.scenario, opt.resolution.value_or(in.scenario->map.resolution));
    if (merge.any()) {
      for (const auto& members : merge.members) {
        merged_ids.emplace_back();
        for (std::size_t m = 1; m < members.size(); ++m)
          merged_ids.back().push_back(in.scenario->pois[members[m]].id);
      }
      in.scenario = merge.merged;
    }
  }
  auto run = planner::run_map_job_partial(o.scan, in.scenario, opt);
  if (run.job) run.job->merged_ids = std::move(merged_ids);
  // When the grid was built, the maps are written all the same, so that the user can see where
  // the vehicle can drive (and pick a start there).
  if (!run.status.ok())
    return fail_after_maps(g, run.job ? &*run.job : nullptr, o, run.status, kExitError);
  auto job = &*run.job;
  io::PictureOptions pictures;
  pictures.whole_map = o.whole_map;
  const auto t_write = std::chrono::steady_clock::now();
  if (auto s = io::write_map_outputs(*job, o.out_dir, overwrite_rule(o.overwrite), pictures);
      !s.ok())
    return fail(g, s);
  const double write_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_write).count();
  const auto& grid = *job->grid;
  const bool partial = job->viewpoints && !job->viewpoints->unobserved.empty();
  if (g.json) {
    nlohmann::json j = {{"source", job->source},
                        {"output", o.out_dir},
                        {"resolution", job->map->resolution()},
                        {"occupied_voxels", job->map->occupied().size()},
                        {"grid",
                         {{"width", grid.geometry().width},
                          {"height", grid.geometry().height},
                          {"free", grid.count(density::Traversability::kFree)},
                          {"obstacle", grid.count(density::Traversability::kObstacle)},
                          {"unknown", grid.count(density::Traversability::kUnknown)}}},
                        {"seconds",
                         {{"load", job->times.load},
                          {"octree", job->times.octree},
                          {"navigability", job->times.navigability},
                          {"occlusion_build", job->times.occlusion_build},
                          {"viewpoints", job->times.viewpoints},
                          {"shut_in", job->times.shut_in},
                          {"write", write_seconds}}}};
    if (job->viewpoints) j["viewpoints"] = nlohmann::json::parse(io::viewpoints_json(*job));
    std::cout << json_text(j, 2) << "\n";
  } else if (!g.quiet) {
    std::cout << job->source << ": " << job->map->occupied().size() << " occupied voxels at "
              << job->map->resolution() << " m; grid " << grid.geometry().width << " x "
              << grid.geometry().height << ", " << grid.count(density::Traversability::kFree)
              << " free, " << grid.count(density::Traversability::kObstacle) << " obstacle, "
              << grid.count(density::Traversability::kUnknown) << " unknown cells\n";
    if (job->viewpoints) {
      const auto& vs = *job->viewpoints;
      int direct = 0;
      for (const auto& v : vs.viewpoints) direct += v.kind == visibility::ViewpointKind::kDirect;
      std::cout << "viewpoints: " << vs.viewpoints.size() << " (" << direct << " direct, "
                << vs.viewpoints.size() - static_cast<std::size_t>(direct) << " indirect), "
                << vs.rays_cast << " rays in " << std::fixed << std::setprecision(3)
                << vs.ray_seconds << " s\n";
      for (const auto& u : vs.unobserved)
        for (std::size_t m = 0; m <= merged_of(*job, u.poi.index()).size(); ++m)
          std::cout << "unobservable POI '"
                    << (m ? merged_of(*job, u.poi.index())[m - 1]
                          : job->scenario.pois[u.poi.index()].id)
                    << "': " << visibility::to_string(u.reason) << ": " << u.message << "\n";
    }
    const auto& t = job->times;
    std::cout << std::fixed << std::setprecision(2) << "seconds: load " << t.load << ", octree "
              << t.octree << ", navigability " << t.navigability << ", occlusion build "
              << t.occlusion_build << ", viewpoints " << t.viewpoints << " (shut-in check "
              << t.shut_in << "), write " << write_seconds << "\n";
    std::cout << "wrote " << o.out_dir << "/{occupancy.bt, navigability.pgm, navigability.yaml"
              << (job->viewpoints ? ", viewpoints.json" : "") << ", map.png}\n";
  }
  return partial ? kExitPartial : kExitOk;
}

}  // namespace

Runner add_map(CLI::App& app, const GlobalOptions& g) {
  auto o = std::make_shared<MapOptions>();
  add_scan_args(app, *o, false, "Scenario (POIs, start, vehicle, sensor): adds viewpoints",
                "Output folder");
  app.add_option("--fill-radius", o->fill_radius,
                 "Fill gaps in the scanned ground up to this radius (m, 0 to 10)")
      ->check(finite_range(0.0, 10.0));
  app.add_option("--ray-origin", o->ray_origin,
                 "Insert the scan by rays from this sensor position x,y,z")
      ->delimiter(',')
      ->expected(3);
  app.add_option("--geometry", o->geometry, "Embree geometry: quads (exposed voxel faces) or boxes")
      ->check(CLI::IsMember({"quads", "boxes"}));
  app.add_option("--threads", o->threads, "Threads for ray casting")->check(CLI::Range(1, 64));
  return [o, &g] { return run(*o, g); };
}

}  // namespace scantour::cli
