// scantour plan SCAN --scenario S -o DIR: from a scan to a drive.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "cli.hpp"
#include "progress.hpp"
#include "scantour/core/input_file.hpp"
#include "scantour/io/plan_files.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/planner/planner.hpp"

namespace scantour::cli {
namespace {

std::string clock_time(double seconds);

/// The fleet's shifts in one line and one line each (plan.json's shifts and fleet).
std::string fleet_text(const planner::PlanFleet& f) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(1) << "  shifts: " << f.shifts.size();
  if (f.bound_shifts > 0)
    o << " (bound " << f.bound_shifts << "), " << f.duration << " s in all (bound "
      << f.bound_duration << " s)";
  else
    o << ", " << f.duration << " s in all (no bound: some stop fits no shift alone)";
  if (!f.left_out_stops.empty())
    o << "; " << count_text(f.left_out_stops.size(), "stop") << " in no shift (no_capacity)";
  o << "\n";
  for (const auto& s : f.shifts)
    o << "    " << s.vehicle << " shift " << s.shift << ": " << s.duration << " s ("
      << clock_time(s.duration) << "), " << s.length << " m, " << count_text(s.stops.size(), "stop")
      << ", " << count_text(s.pois.size(), "POI") << "\n";
  return o.str();
}

struct PlanOptions : ScanArgs {
  std::string method = "ours";
  std::string cost = "length";
  std::uint64_t seed = 1;
  int threads = 2;
  double time_limit = 3600.0;
  const CLI::Option* time_limit_given = nullptr;
  bool no_smooth = false;
  bool no_pass_by = false;
  bool show_candidates = false;
  int sheets = 0;           ///< --sheets N: N x N map sheets of plan.png
  double sheet_size = 0.0;  ///< --sheet-size M: map sheets of M x M metres
  std::string observe;      ///< empty: the scenario's
  std::string artefacts;    ///< --artefacts DIR: store and reuse the stages there
  std::string from;         ///< --from DIR: plan from the stages stored there
};

/// The scenario a stage store keeps beside its stages (written by `plan --artefacts` and
/// `tile`, read by `plan --from` when no --scenario is given).
std::string stored_scenario(const std::string& dir) {
  return dir + "/scenario.yaml";
}

/// Checks the combination of SCAN, --scenario, --from and --artefacts, and reads the scenario
/// (from --from's folder when not given). The error is reported and its exit code returned.
int read_plan_inputs(const PlanOptions& o, const GlobalOptions& g, ScanInputs& in) {
  if (o.scan.empty() == o.from.empty())
    return usage_error(g,
                       Status::Invalid(o.from.empty() ? "give the scan to plan on, or --from DIR"
                                                      : "give the scan or --from DIR, not both"),
                       "plan");
  if (!o.from.empty() && !o.artefacts.empty())
    return usage_error(g,
                       Status::Invalid("--from DIR reads and extends the stages in DIR; "
                                       "--artefacts names another folder"),
                       "plan");
  if (o.from.empty() && o.scenario.empty())
    return usage_error(g, Status::Invalid("--scenario is required with a scan"), "plan");
  const CleanFlags& f = o.clean;
  if (!o.from.empty() && (!f.crop.empty() || !f.range_origin.empty() || f.min_range > 0.0 ||
                          std::isfinite(f.max_range) || f.voxel > 0.0 || o.resolution > 0))
    return usage_error(g,
                       Status::Invalid("--from DIR plans on the map stored there: --crop, the "
                                       "range filters, --voxel and --resolution do not apply"),
                       "plan");
  if (const int rc = read_scan_inputs(g, o, "plan", in); rc != kExitOk) return rc;
  if (!in.scenario && !o.from.empty())
    if (const int rc = complete_scenario_arg(g, stored_scenario(o.from), o, in); rc != kExitOk)
      return rc;
  return kExitOk;
}

/// Keeps the scenario's text beside the stored stages, for `plan --from DIR`: replacing the
/// store's own (a folder with a stored map stage), another file of the name only with
/// --overwrite. A scenario completed from other files (POIs from a file, the scan's CRS) is
/// stored as completed, its POIs inline.
Status store_scenario(const std::string& scenario_path, const ScanInputs& in,
                      const std::string& dir, bool overwrite) {
  auto text = in.scenario_changed ? Result<std::string>(io::format_scenario(*in.scenario))
                                  : read_input_file(scenario_path, "scenario");
  if (!text.ok()) return text.status();
  std::error_code ec;
  const bool store = std::filesystem::exists(dir + "/map/manifest.json", ec);
  io::OutputSet out(dir, store || overwrite ? io::Overwrite::kYes : io::Overwrite::kNo);
  out.add("scenario.yaml", std::move(text).value());
  return out.commit();
}

/// Ctrl-C cancels the plan (Planner::cancel: an atomic store, safe in a signal handler); a
/// second Ctrl-C ends the process as before.
std::atomic<Planner*> g_planner{nullptr};
extern "C" void on_interrupt(int) {
  std::signal(SIGINT, SIG_DFL);
  if (Planner* p = g_planner.load()) p->cancel();
}

/// Seconds as h:mm:ss (rounded to the second).
std::string clock_time(double seconds) {
  const long long t = std::llround(std::max(0.0, seconds));
  std::ostringstream s;
  s << t / 3600 << ":" << std::setw(2) << std::setfill('0') << (t / 60) % 60 << ":" << std::setw(2)
    << std::setfill('0') << t % 60;
  return s.str();
}

std::string fixed2(double x) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(2) << x;
  return s.str();
}

int run(const PlanOptions& o, const GlobalOptions& g) {
  ScanInputs in;
  if (const int rc = read_plan_inputs(o, g, in); rc != kExitOk) return rc;
  const Scenario& sc = *in.scenario;
  PlannerOptions po;
  po.clean = in.clean;
  po.method = o.method == "paper" ? PlannerOptions::Method::kPaper : PlannerOptions::Method::kOurs;
  po.cost = o.cost == "time" ? planner::CostKind::kTime : planner::CostKind::kLength;
  po.seed = o.seed;
  po.threads = o.threads;
  // The whole plan's budget; the tour stage keeps its own 60 s unless the limit is given.
  po.time_limit = o.time_limit;
  if (o.time_limit_given && o.time_limit_given->count() > 0) {
    po.tour_seconds = o.time_limit;
    // The files written after the plan take about a microsecond a grid cell and 150 us a POI
    // (plan.png and plan.svg draw each; 3 s for 20,000 POIs on 2 cores): kept back.
    po.output_seconds_per_cell = 1.2e-6;
    po.output_seconds_per_poi = 1.5e-4;  // kept back at once, below
  }
  po.smoothing.enabled = !o.no_smooth;
  po.pass_by = !o.no_pass_by;
  if (o.observe == "drive") po.observe = ObserveMode::kDrive;
  if (o.observe == "stops") po.observe = ObserveMode::kStops;
  if (o.resolution > 0) po.resolution = o.resolution;
  po.artefacts = o.artefacts;
  if (!o.artefacts.empty())
    if (auto s = store_scenario(o.scenario, in, o.artefacts, o.overwrite); !s.ok())
      return fail(g, s);
  // The output folder before the work, not after it (both modes): a finished plan is never
  // refused because the folder holds another.
  const ObserveMode mode = po.observe.value_or(sc.observe);
  io::PictureOptions pictures;
  pictures.whole_map = o.whole_map;
  pictures.show_candidates = o.show_candidates;
  pictures.sheets = o.sheets;
  pictures.sheet_size = o.sheet_size;
  if (auto s = io::check_plan_folder(o.out_dir, overwrite_rule(o.overwrite), sc, mode, pictures);
      !s.ok())
    return fail(g, s);
  // The limit is the command's: reading the scan's scenario and POIs came off it.
  if (o.time_limit_given && o.time_limit_given->count() > 0) {
    const double used = seconds_since_process_start();
    if (used >= o.time_limit)
      return fail(g,
                  Status::BudgetSpent("the time limit ran out while the inputs were read (" +
                                      seconds_text(used) + " of " + seconds_text(o.time_limit) +
                                      "); nothing was planned"),
                  kExitPartial);
    // The files written after the plan draw every POI (about 150 us each): kept back from the
    // start, since a plan cut short in its map stage writes them too (at most half the limit).
    const double files = std::min(0.5 * (o.time_limit - used),
                                  po.output_seconds_per_poi * static_cast<double>(sc.pois.size()));
    po.time_limit = o.time_limit - used - files;
  }
  Planner planner(sc, po);
  // SCANTOUR_PROGRESS=frames: frames as on a terminal (for tests that read them from a file).
  const char* frames = std::getenv("SCANTOUR_PROGRESS");
  ProgressPrinter progress(std::cerr,
                           stderr_is_terminal() || (frames && std::string(frames) == "frames"),
                           stderr_columns());
  if (!g.quiet && !g.json)
    planner.set_progress_report([&progress](const ProgressReport& r) { return progress(r); });
  g_planner.store(&planner);
  const auto previous = std::signal(SIGINT, on_interrupt);
  auto plan = o.from.empty() ? planner.plan(o.scan) : planner.plan_from_artefacts(o.from);
  std::signal(SIGINT, previous == SIG_ERR ? SIG_DFL : previous);
  g_planner.store(nullptr);
  if (!plan.ok() && plan.status().cancelled()) {
    progress.finish();
    report_error(g, plan.status());
    return kExitCancelled;
  }
  if (!plan.ok()) {
    progress.finish();
    // When the maps were built (the start is off navigable ground, say), they are written all
    // the same: map.png shows where the vehicle can drive. The time limit ran out in the map
    // stage: the maps (when built) are the partial result.
    return fail_after_maps(g, planner.job(), o, plan.status(),
                           planner.out_of_time().empty() ? kExitError : kExitPartial);
  }
  if (auto s =
          io::write_plan(*plan, *planner.job(), o.out_dir, overwrite_rule(o.overwrite), pictures);
      !s.ok())
    return fail(g, s);
  const Plan& p = *plan;
  // A plan cancelled after its tour was found: the best plan so far is written, exit 130.
  const int done_code = p.tour_status == tour::TourStatus::kCancelled ? kExitCancelled
                        : p.complete()                                ? kExitOk
                                                                      : kExitPartial;
  const bool drive = p.observe == ObserveMode::kDrive;
  if (g.json) {
    nlohmann::json summary = nlohmann::json{
        {"status", p.complete() ? "complete" : "partial"},
        {"length", p.length},
        {"cost", p.cost},
        {"duration_s", p.duration},
        {"stops", p.stops.size()},
        {"tour_status", tour::to_string(p.tour_status)},
        // A drive-by plan's bound is its stop-and-go tour's (plan.json).
        {"bound", drive ? nlohmann::json() : nlohmann::json(p.bound)},
        {"gap", drive ? nlohmann::json() : nlohmann::json(p.gap)},
        {"proved_optimal", p.proof.proved()},
        {"arcs_planned", p.arcs_planned},
        {"arcs_full_graph", p.arcs_full_graph},
        {"unobserved", p.unobserved.size()},
        {"unplanned_legs", p.unplanned_legs()},
        {"observe", to_string(p.observe)},
        {"observed_while_driving",
         std::count_if(p.observations.begin(), p.observations.end(),
                       [](const PlanObservation& x) { return x.while_driving; })},
        {"seconds", p.seconds.total},
        {"time_limit_hit",
         p.time_limit_hit.empty() ? nlohmann::json() : nlohmann::json(p.time_limit_hit)},
        {"output", o.out_dir}};
    // Only with the scenario's vehicles:, so that other plans' summaries stay as they were.
    if (p.fleet) {
      summary["shifts"] = p.fleet->shifts.size();
      summary["shifts_duration_s"] = p.fleet->duration;
    }
    std::cout << json_text(summary, 2) << "\n";
  } else if (!g.quiet) {
    std::cout << std::fixed << std::setprecision(2) << (p.complete() ? "complete" : "partial")
              << " plan (" << p.method << "): " << count_text(p.stops.size(), "stop") << ", "
              << p.length << " m (cost " << p.cost
              << (p.cost_kind == planner::CostKind::kTime ? " s" : "") << "), duration "
              << p.duration << " s (" << clock_time(p.duration) << ")"
              << (p.tour_status == tour::TourStatus::kOptimal ? ", proved optimal"
                  : drive ? ", " + std::string(tour::to_string(p.tour_status))
                          : ", " + std::string(tour::to_string(p.tour_status)) + ", bound " +
                                fixed2(p.bound) + " (gap " + fixed2(100.0 * p.gap) + "%)")
              << "; " << count_text(p.arcs_planned, "arc planned", "arcs planned") << " ("
              << count_text(p.arcs_full_graph, "node pair") << "); "
              << seconds_text(p.seconds.total) << "\n";
    if (!p.time_limit_hit.empty())
      std::cout << "  the time limit (" << seconds_text(o.time_limit) << ") cut the "
                << p.time_limit_hit << " stage short: the best result so far\n";
    if (const std::size_t u = p.unplanned_legs())
      std::cout << "  " << u << " of the " << count_text(p.legs.size(), "leg")
                << " were not planned before the time limit: the drive takes them as "
                   "straight lines, their length and cost are estimates (plan.json: "
                   "\"planned\": false)\n";
    if (p.fleet) std::cout << fleet_text(*p.fleet);
    if (p.observe == ObserveMode::kDrive) {
      std::size_t driving = 0;
      for (const auto& x : p.observations) driving += x.while_driving ? 1 : 0;
      std::cout << std::setprecision(2)
                << "  stop and go: " << count_text(p.stop_and_go_stops, "stop") << ", "
                << p.stop_and_go_length << " m (cost " << p.stop_and_go_cost << ", bound "
                << p.bound << ", gap " << 100.0 * p.gap << "%), "
                << count_text(p.observations.size(), "POI")
                << " observed; drive-by: " << count_text(p.stops.size(), "stop") << ", " << p.length
                << " m, " << count_text(p.observations.size(), "POI") << " observed (" << driving
                << " while driving, " << count_text(p.pass_by.size(), "viewpoint")
                << " passed through)\n";
    }
    for (std::size_t k = 0; k < p.stops.size(); ++k) {
      std::cout << "  " << k + 1 << ". (" << std::setprecision(2) << p.stops[k].sensor.x() << ", "
                << p.stops[k].sensor.y() << ") observes";
      for (const auto& id : p.stops[k].observes) std::cout << " " << id;
      std::cout << "\n";
    }
    for (const auto& u : p.unobserved)
      std::cout << "  unobserved " << u.id << ": " << u.reason << ": " << u.message << "\n";
    std::string names;
    io::PictureOptions sheets;
    sheets.sheets = o.sheets;
    sheets.sheet_size = o.sheet_size;
    for (const auto& f : io::plan_file_names(planner.job()->scenario, p.observe, sheets))
      names += f + ", ";
    if (o.sheets <= 0 && o.sheet_size > 0.0) names += "plan-sheet-*.png, ";
    std::cout << "wrote " << o.out_dir << "/{" << names << "timings.json}\n";
    std::cout << "summary: " << p.summary().brief_report() << "\n";
  }
  return done_code;
}

}  // namespace

Runner add_plan(CLI::App& app, const GlobalOptions& g) {
  auto o = std::make_shared<PlanOptions>();
  add_scan_args(app, *o, false,
                "Scenario: POIs, start, vehicle, sensor (required with a scan; with --from, "
                "default the one stored there)",
                "Output folder", false);
  app.add_option("--artefacts", o->artefacts,
                 "Store the map, visibility, pass-by and arc stages in this folder, and read "
                 "back each whose inputs and options are unchanged (docs/formats.md)");
  app.add_option("--from", o->from,
                 "Plan from the stages stored in this folder by --artefacts, instead of a scan "
                 "(nothing is written there)");
  app.add_option("--method", o->method, "paper (Gehrung et al. + 2-opt) or ours (default)")
      ->check(CLI::IsMember({"paper", "ours"}));
  app.add_option("--cost", o->cost,
                 "What the tour search minimises: length (the planner's metres, default) or time "
                 "(seconds by the scenario's time: model)")
      ->check(CLI::IsMember({"length", "time"}));
  app.add_option("--seed", o->seed, "Seed of our search");
  o->time_limit_given =
      app.add_option("--time-limit", o->time_limit,
                     "Seconds the whole plan may take (default 3600), and the tour stage (search, "
                     "refinement, bound, proof; default 60)")
          ->check(finite_range(0.01, 86400.0));
  app.add_option("--threads", o->threads, "Threads for ray casting")->check(CLI::Range(1, 64));
  app.add_flag("--no-smooth", o->no_smooth, "Keep the hybrid A*'s poses (no smoothing)");
  app.add_option("--observe", o->observe,
                 "stops (POIs count only at stops) or drive (also while driving); default: the "
                 "scenario's observe key")
      ->check(CLI::IsMember({"stops", "drive"}));
  app.add_flag("--show-candidates", o->show_candidates,
               "plan.png and plan.svg: also draw the candidate viewpoints the plan did not "
               "choose (pale); by default only the stops");
  auto* sheets = app.add_option("--sheets", o->sheets,
                                "Also draw plan.png as N x N map sheets (plan-sheet-r1c1.png ...) "
                                "with an overview of the sheet grid (plan-sheets.png)")
                     ->check(CLI::Range(1, 20));
  app.add_option("--sheet-size", o->sheet_size,
                 "Also draw plan.png as map sheets of M x M metres (from its north-west "
                 "corner), with the overview")
      ->check(finite_range(1.0, 1e6))
      ->excludes(sheets);
  app.add_flag("--no-pass-by", o->no_pass_by,
               "Drive-by plans: no pass-by candidates (the tour visits viewpoints only)");
  return [o, &g] { return run(*o, g); };
}

}  // namespace scantour::cli
