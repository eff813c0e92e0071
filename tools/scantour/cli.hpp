#pragma once
// Shared by the subcommands of the scantour command.

#include <CLI/CLI.hpp>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scantour/cloud/cloud.hpp"
#include "scantour/core/status.hpp"
#include "scantour/core/text.hpp"

namespace scantour::cli {

/// kExitCancelled: the run was cancelled (Ctrl-C during `scantour plan`): 128 + SIGINT, as a
/// shell reports a command that the signal ended.
enum ExitCode : int {
  kExitOk = 0,
  kExitError = 1,
  kExitUsage = 2,
  kExitPartial = 3,
  kExitCancelled = 130
};

struct GlobalOptions {
  bool quiet = false;
  bool json = false;
};

/// Prints "scantour: error: MESSAGE" on stderr (or a JSON object on stdout with --json), the
/// message through safe_text (it may quote file names and file bytes that are not UTF-8).
inline void report_error(const GlobalOptions& g, const Status& s) {
  const std::string message = safe_text(s.message());
  if (g.json) {
    std::cout << json_text(nlohmann::json{{"error",
                                           {{"kind", to_string(s.code())}, {"message", message}}}},
                           2)
              << "\n";
  }
  std::cerr << "scantour: error: " << message << "\n";
}

/// "scantour: error: MESSAGE" on stderr only, through safe_text: for errors that a command's
/// JSON result already reports.
inline void error_line(const std::string& message) {
  std::cerr << "scantour: error: " << safe_text(message) << "\n";
}

/// Prints the error as report_error does, then a hint on how to call `command` right; returns
/// kExitUsage. For bad combinations of options that the parser cannot see.
inline int usage_error(const GlobalOptions& g, const Status& s, const std::string& command) {
  report_error(g, s);
  std::cerr << "hint: 'scantour " << command << " --help' lists the options and their forms\n";
  return kExitUsage;
}

/// A check for an option that takes numbers: each value must be a finite number within
/// [lo, hi] (NaN and infinities are refused; CLI::Range lets NaN through). A usage error
/// names the option and the bounds.
CLI::Validator finite_range(double lo, double hi);

/// Adds a finiteness check to every option of `app` and its subcommands that takes floating
/// point numbers (CLI11's type name FLOAT), so that none of them accepts nan or inf; their
/// bounds are checked by their own finite_range checks. Call it once all options are added.
void refuse_non_finite_numbers(CLI::App& app);

/// The cleaning flags of info, map, plan and path: --crop, --range-origin, --min-range,
/// --max-range, --voxel.
struct CleanFlags {
  std::vector<double> crop;          ///< xmin ymin zmin xmax ymax zmax
  std::vector<double> range_origin;  ///< x y z
  double min_range = 0.0;
  double max_range = INFINITY;
  double voxel = 0.0;
};
void add_clean_flags(CLI::App& app, CleanFlags& f);
/// The cleaning options the flags ask for; a range limit without --range-origin measures from
/// the scan frame's origin (where a single sweep's sensor sits). Not validated.
cloud::CleanOptions clean_options(const CleanFlags& f);

/// What map, plan and path share: the scan, the scenario, the output folder, the cleaning
/// flags, the resolution, --overwrite and the pictures' extent.
struct ScanArgs {
  std::string scan, scenario, out_dir;
  CleanFlags clean;
  double resolution = 0.0;
  bool overwrite = false;
  bool whole_map = false;
};
/// The filters apply to point clouds only: an error naming the scan when one is given with an
/// OctoMap file (a usage error), else ok.
Status filters_apply(const ScanArgs& a);
/// Registers them on `app`; the scenario is required when `scenario_required`.
void add_scan_args(CLI::App& app, ScanArgs& a, bool scenario_required,
                   const std::string& scenario_help, const std::string& output_help);

/// A subcommand registers its options on `app` and returns the function that runs it.
using Runner = std::function<int()>;
Runner add_info(CLI::App& app, const GlobalOptions& g);
Runner add_dataset(CLI::App& app, const GlobalOptions& g);
Runner add_map(CLI::App& app, const GlobalOptions& g);
Runner add_path(CLI::App& app, const GlobalOptions& g);
Runner add_solve(CLI::App& app, const GlobalOptions& g);
Runner add_plan(CLI::App& app, const GlobalOptions& g);
Runner add_bench(CLI::App& app, const GlobalOptions& g);
Runner add_revisit(CLI::App& app, const GlobalOptions& g);

}  // namespace scantour::cli
