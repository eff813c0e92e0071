// scantour path SCAN --scenario S --from x,y,yaw --to x,y[,yaw] -o DIR: one drive.

#include <iomanip>
#include <sstream>

#include "cli.hpp"
#include "scantour/core/text.hpp"
#include "scantour/io/files.hpp"
#include "scantour/motion/hybrid_astar.hpp"
#include "scantour/planner/map_job.hpp"

namespace scantour::cli {
namespace {

struct PathOptions : ScanArgs {
  std::vector<double> from, to;
  double time_limit = 10.0;
};

int run(const PathOptions& o, const GlobalOptions& g) {
  if (o.to.size() != 2 && o.to.size() != 3)
    return usage_error(g, Status::Invalid("--to takes x,y or x,y,yaw"), "path");
  ScanInputs in;
  if (const int rc = read_scan_inputs(g, o, "path", in); rc != kExitOk) return rc;
  const Scenario& sc = *in.scenario;  // required by the parser
  planner::MapJobOptions mo;
  mo.clean = in.clean;
  mo.viewpoints = false;
  if (o.resolution > 0) mo.resolution = o.resolution;
  auto job = planner::run_map_job(o.scan, sc, mo);
  if (!job.ok()) return fail(g, job.status());
  const Vec3d& origin = job->origin;
  ArcQuery q;
  // Headings as given, wrapped to (-pi, pi] (the parser refused non-finite numbers).
  q.from = {o.from[0] - origin.x(), o.from[1] - origin.y(), wrap_angle(o.from[2])};
  q.to = Vec2d(o.to[0] - origin.x(), o.to[1] - origin.y());
  if (o.to.size() == 3) q.to_yaw = wrap_angle(o.to[2]);
  const motion::HybridAStar planner(*job->grid, sc.vehicle);
  const ArcResult r = planner.plan(q, StopCondition::after_seconds(o.time_limit));

  // No drive: an error, reported with the result (the files are written all the same).
  std::ostringstream why;
  if (!r.found())
    why << "no drive from (" << o.from[0] << ", " << o.from[1] << ") to (" << o.to[0] << ", "
        << o.to[1] << "): " << to_string(r.status) << ": " << r.message;
  const Status no_drive = r.found() ? Status::Ok() : Status::Invalid(why.str());
  nlohmann::json poses = nlohmann::json::array();
  for (const auto& p : r.path)
    poses.push_back(
        {{"x", p.x + origin.x()}, {"y", p.y + origin.y()}, {"yaw", p.yaw}, {"reverse", p.reverse}});
  const nlohmann::json j = {
      {"status", to_string(r.status)},
      {"message", r.message},
      {"length", r.length},
      {"cost", r.cost},
      {"gear_changes", r.gear_changes},
      {"expansions", r.expansions},
      {"seconds", r.seconds},
      {"arrival",
       {{"x", r.arrival.x + origin.x()}, {"y", r.arrival.y + origin.y()}, {"yaw", r.arrival.yaw}}},
      {"local_origin", {origin.x(), origin.y(), origin.z()}},
      {"planner", planner.name()},
      {"poses", poses}};
  io::PictureOptions pictures;
  pictures.whole_map = o.whole_map;
  io::MapDrawing drawing = io::map_drawing(*job, r.path, {}, pictures);
  if (drawing.view)  // the work area also holds both ends of the drive asked for
    for (const Vec2d& p : {Vec2d(q.from.x, q.from.y), q.to}) {
      drawing.view->min = drawing.view->min.cwiseMin(p - Vec2d(4, 4));
      drawing.view->max = drawing.view->max.cwiseMax(p + Vec2d(4, 4));
    }
  drawing.subtitle = std::string("drive: ") + to_string(r.status);
  // The drive's own ends: its start pose (the scenario's start is another) and its goal.
  drawing.start = q.from;
  drawing.goal = q.to;
  drawing.goal_yaw = q.to_yaw;
  const std::string json_path = o.out_dir + "/path.json", png_path = o.out_dir + "/path.png";
  io::OutputSet out(o.out_dir, overwrite_rule(o.overwrite));  // all or nothing
  out.add("path.json", json_text(j, 2) + "\n");
  out.add("path.png", io::render_map_png(drawing));
  if (const Status st = out.commit(); !st.ok()) return fail(g, st);
  if (g.json) {
    nlohmann::json brief = j;
    brief.erase("poses");
    if (!no_drive.ok()) brief["error"] = error_json(no_drive);
    std::cout << json_text(brief, 2) << "\n";
  } else if (!g.quiet) {
    std::cout << std::fixed << std::setprecision(2) << to_string(r.status) << ": " << r.length
              << " m, cost " << r.cost << ", " << r.gear_changes << " gear changes, "
              << r.expansions << " expansions in " << std::setprecision(1) << r.seconds * 1e3
              << " ms\nwrote " << json_path << ", " << png_path << "\n";
  }
  if (!no_drive.ok()) {
    error_line(no_drive);  // under --json the result above holds it
    return kExitError;
  }
  return kExitOk;
}

}  // namespace

Runner add_path(CLI::App& app, const GlobalOptions& g) {
  auto o = std::make_shared<PathOptions>();
  add_scan_args(app, *o, true, "Scenario (vehicle and map parameters)",
                "Output folder (path.json, path.png)");
  app.add_option("--from", o->from, "Start pose x,y,yaw (scan frame, radians)")
      ->delimiter(',')
      ->expected(3)
      ->required();
  app.add_option("--to", o->to, "Goal x,y or x,y,yaw")->delimiter(',')->expected(2, 3)->required();
  app.add_option("--time-limit", o->time_limit, "Seconds the search may take")
      ->check(finite_range(0.001, 3600.0));
  return [o, &g] { return run(*o, g); };
}

}  // namespace scantour::cli
