// scantour: tour planning for mobile laser scanning. See docs/cli.md.

#include <iostream>
#include <map>

#include "cli.hpp"
#include "last_handler.hpp"
#include "scantour/core/version.hpp"

namespace {

using namespace scantour::cli;

int scantour_main(int argc, char** argv, GlobalOptions& g) {
  CLI::App app{"scantour: plan a survey vehicle's drive to re-scan points of interest", "scantour"};
  app.set_version_flag("--version", std::string("scantour ") + scantour::kVersion);
  app.add_flag("-q,--quiet", g.quiet, "Print nothing but errors and requested output");
  app.add_flag("--json", g.json, "Print results as JSON on stdout");
  app.require_subcommand(1);
  app.fallthrough();

  std::map<CLI::App*, Runner> runners;
  auto add = [&](const char* name, const char* help,
                 Runner (*fn)(CLI::App&, const GlobalOptions&)) {
    CLI::App* sub = app.add_subcommand(name, help);
    runners[sub] = fn(*sub, g);
  };
  add("plan", "Plan the drive that re-scans the scenario's POIs: the whole pipeline", &add_plan);
  add("info", "Describe point-cloud files: format, points kept and dropped, bounds, origin",
      &add_info);
  add("map", "Build the occupancy and navigability maps and the viewpoints of a scan", &add_map);
  add("tile", "Compute the stages up to the arc table for one square of a larger scan", &add_tile);
  add("campaign", "Plan a city campaign: many scan tiles, on one process or under mpirun",
      &add_campaign);
  add("path", "Plan one drive of the car-like vehicle (hybrid A*)", &add_path);
  add("solve", "Solve a tour instance (coverage JSON, TSPLIB, GTSP-LIB)", &add_solve);
  add("bench", "Reproduce the tour-planning paper's benchmark (bench paper)", &add_bench);
  add("revisit", "Covariance-TSP revisiting for landmark EKF-SLAM: the paper's study",
      &add_revisit);
  add("dataset", "Generate a synthetic benchmark scene (point cloud + scenario)", &add_dataset);
  refuse_non_finite_numbers(app);
  refuse_odd_forms(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help, --version
  } catch (const CLI::ParseError& e) {
    // Our own form: the error with the prefix, then where to look.
    std::string command;
    for (auto& [sub, run] : runners)
      if (sub->count() > 0) command += (command.empty() ? "" : " ") + sub->get_name();
    return usage_error(g, scantour::Status::Invalid(e.what()), command);
  }
  for (auto& [sub, run] : runners)
    if (sub->parsed()) return run();
  return kExitUsage;
}

}  // namespace

int main(int argc, char** argv) {
  // No exception leaves main: one that escapes is a bug of scantour (commands report bad input
  // as a Status); the last handler reports it, as JSON too once --json has been parsed.
  (void)seconds_since_process_start();  // its fallback clock starts here
  GlobalOptions g;
  return run_guarded([&] { return scantour_main(argc, argv, g); }, g.json, std::cout, std::cerr);
}
