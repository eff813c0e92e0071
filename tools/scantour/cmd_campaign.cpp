// scantour campaign CAMPAIGN.yaml -o DIR: a city's tiles as tasks (one process, or the ranks of
// `mpirun -np N scantour campaign ...`), then, on rank 0, one stitched plan.

#include <iomanip>
#include <sstream>

#include "cli.hpp"
#include "scantour/campaign/campaign.hpp"
#include "scantour/core/text.hpp"
#include "scantour/io/campaign_io.hpp"
#include "scantour/io/plan_files.hpp"

namespace scantour::cli {
namespace {

struct CampaignArgs {
  std::string file, out_dir;
  bool overwrite = false, tiles_only = false, stitch_only = false, whole_map = false;
  int threads = 1;
  std::uint64_t seed = 1;
  double time_limit = 3600.0;
  const CLI::Option* time_limit_given = nullptr;
  std::string observe;
};

/// plan.json's `tiles`: each task's core, scans, POIs owned and how it ran.
std::string tiles_member(const campaign::Layout& l, const std::vector<campaign::TaskReport>& runs) {
  nlohmann::json tiles = nlohmann::json::array();
  for (std::size_t k = 0; k < l.tasks.size(); ++k) {
    const auto& t = l.tasks[k];
    nlohmann::json scans = nlohmann::json::array();
    for (const auto& s : t.scans) scans.push_back(s);
    tiles.push_back({{"i", t.i},
                     {"j", t.j},
                     {"core", {t.tile.xmin, t.tile.ymin, t.tile.xmax, t.tile.ymax}},
                     {"folder", "tiles/tile_" + std::to_string(t.i) + "_" + std::to_string(t.j)},
                     {"scans", scans}});
  }
  (void)runs;  // which rank ran a tile, and when, change from run to run: not in plan.json
  return nlohmann::json{{"tiles", tiles}, {"tile_halo", l.halo}, {"cluster_block", l.cluster_block}}
      .dump();
}

void say_task(const GlobalOptions& g, const campaign::Layout& l, const campaign::TaskReport& r) {
  if (g.quiet || g.json) return;
  const auto& t = l.tasks[r.task];
  std::ostringstream line;
  line << std::fixed << std::setprecision(1) << "rank " << r.rank << ": tile " << t.i << " " << t.j
       << ": " << (r.computed ? "computed" : "read back") << " in " << r.seconds << " s ("
       << r.detail << ")\n";
  std::cerr << line.str() << std::flush;
}

int plan_stitched(const CampaignArgs& a, const GlobalOptions& g, const Campaign& c,
                  const campaign::Layout& l, const std::vector<campaign::TaskReport>& runs,
                  PlannerOptions po) {
  auto job = campaign::stitch(c, l);
  if (!job.ok()) return fail(g, job.status());
  Planner planner(c.scenario, po);
  auto plan = planner.plan(std::move(job).value());
  if (!plan.ok())
    return fail(g, plan.status(), plan.status().cancelled() ? kExitCancelled : kExitError);
  io::PictureOptions pictures;
  pictures.whole_map = a.whole_map;
  pictures.extra_plan_members = tiles_member(l, runs);
  for (const auto& t : l.tasks) {  // each core's outline
    const Vec2d sw(t.tile.xmin, t.tile.ymin), se(t.tile.xmax, t.tile.ymin);
    const Vec2d ne(t.tile.xmax, t.tile.ymax), nw(t.tile.xmin, t.tile.ymax);
    for (const auto& [p, q] :
         {std::pair{sw, se}, std::pair{se, ne}, std::pair{ne, nw}, std::pair{nw, sw}})
      pictures.grid_lines.emplace_back(p, q);
  }
  if (auto s =
          io::write_plan(*plan, *planner.job(), a.out_dir, overwrite_rule(a.overwrite), pictures);
      !s.ok())
    return fail(g, s);
  if (g.json) {
    std::cout << json_text(nlohmann::json{{"status", plan->complete() ? "complete" : "partial"},
                                          {"tiles", l.tasks.size()},
                                          {"stops", plan->stops.size()},
                                          {"length", plan->length},
                                          {"unobserved", plan->unobserved.size()},
                                          {"output", a.out_dir}},
                           2)
              << "\n";
  } else if (!g.quiet) {
    std::cout << "campaign of " << l.tasks.size() << (l.tasks.size() == 1 ? " tile" : " tiles")
              << ": " << plan->summary().brief_report() << "\nwrote " << a.out_dir << "/{";
    for (const auto& f : io::plan_file_names(planner.job()->scenario, plan->observe))
      std::cout << f << ", ";
    std::cout << "timings.json} and tiles/\n";
  }
  return plan->complete() ? kExitOk : kExitPartial;
}

int run(const CampaignArgs& a, const GlobalOptions& g) {
  auto c = io::read_campaign(a.file);
  if (!c.ok()) return fail(g, c.status());
  PlannerOptions po;
  po.threads = a.threads;
  po.seed = a.seed;
  po.time_limit = a.time_limit;
  if (a.time_limit_given && a.time_limit_given->count() > 0) po.tour_seconds = a.time_limit;
  if (a.observe == "drive") po.observe = ObserveMode::kDrive;
  if (a.observe == "stops") po.observe = ObserveMode::kStops;
  if (auto s = po.validate(); !s.ok()) return usage_error(g, s, "campaign");
  auto layout = campaign::lay_out(*c, a.out_dir);
  if (!layout.ok()) return fail(g, layout.status());
  auto engine = campaign::make_engine();
  std::vector<campaign::TaskReport> runs;
  if (!a.stitch_only) {
    campaign::RunOptions ro;
    ro.planner = po;
    ro.on_task = [&](const campaign::TaskReport& r) { say_task(g, *layout, r); };
    auto done = campaign::run_tasks(*c, *layout, *engine, ro);
    if (!done.ok()) return fail(g, done.status());
    runs = std::move(done).value();
  }
  if (engine->rank() != 0 || a.tiles_only) return kExitOk;
  return plan_stitched(a, g, *c, *layout, runs, po);
}

}  // namespace

Runner add_campaign(CLI::App& app, const GlobalOptions& g) {
  auto a = std::make_shared<CampaignArgs>();
  app.add_option("campaign", a->file, "Campaign file (YAML: scans, POIs, vehicle, sensor, tiles)")
      ->required();
  add_output_args(app, a->out_dir, a->overwrite,
                  "Output folder: tiles/ and the stitched plan's files");
  auto* tiles = app.add_flag("--tiles-only", a->tiles_only,
                             "Run the tiles' stages only (e.g. one batch job per tile), no plan");
  app.add_flag("--stitch", a->stitch_only,
               "Plan from the tiles stored in the output folder only (after `scantour tile` "
               "jobs or --tiles-only runs); compute no tile")
      ->excludes(tiles);
  app.add_option("--threads", a->threads, "Threads per process")->check(CLI::Range(1, 64));
  app.add_option("--seed", a->seed, "Seed of the tour search");
  a->time_limit_given =
      app.add_option("--time-limit", a->time_limit,
                     "Seconds the stitched plan may take (default 3600), and its tour stage "
                     "(default 60)")
          ->check(finite_range(0.01, 86400.0));
  app.add_option("--observe", a->observe, "stops or drive; default: the campaign file's")
      ->check(CLI::IsMember({"stops", "drive"}));
  app.add_flag("--whole-map", a->whole_map, "Draw the whole map in the pictures");
  return [a, &g] { return run(*a, g); };
}

}  // namespace scantour::cli
