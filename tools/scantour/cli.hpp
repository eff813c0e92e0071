#pragma once
// Shared by the subcommands of the scantour command.

#include <CLI/CLI.hpp>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scantour/cloud/cloud.hpp"
#include "scantour/core/scenario.hpp"
#include "scantour/core/status.hpp"
#include "scantour/core/text.hpp"
#include "scantour/io/files.hpp"
#include "scantour/io/plan_files.hpp"
#include "scantour/planner/map_job.hpp"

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

/// Seconds since this process started (the kernel's start time, so that loading the shared
/// libraries counts too; from the first call when /proc cannot be read). `--time-limit` is the
/// whole command's: what the command did before the planner started comes off it.
double seconds_since_process_start();

struct GlobalOptions {
  bool quiet = false;
  bool json = false;
};

// Errors (docs/cli.md): every error of every command goes through these, so that each is
// "scantour: error: MESSAGE" on stderr and, under --json, a JSON object on stdout: either
// {"error": {"kind", "message"}} alone, or an "error" member of the command's JSON result when
// the command prints one all the same (info, path, solve). Messages pass through safe_text
// (they may quote file names and file bytes that are not UTF-8).

/// {"kind": the status code's name, "message": the message through safe_text}.
nlohmann::json error_json(const Status& s);

/// Prints `s` on stderr, and under --json as {"error": ...} on stdout. `also`: errors that
/// came before it and did not stop the command (a write of the maps after a failed plan);
/// their lines come first on stderr, and under --json they are the error's "also" list.
void report_error(const GlobalOptions& g, const Status& s, const std::vector<Status>& also = {});

/// report_error, then returns `code`: `return fail(g, status);` ends a command.
inline int fail(const GlobalOptions& g, const Status& s, int code = kExitError) {
  report_error(g, s);
  return code;
}

/// "scantour: error: MESSAGE" on stderr only: for an error that the command's JSON result
/// reports itself (as an "error" member made by error_json).
void error_line(const Status& s);

/// Prints the error as report_error does, then a hint on how to call `command` right (a
/// subcommand's name; empty: scantour itself); returns kExitUsage. For what the parser refuses,
/// and for bad combinations of options that it cannot see.
int usage_error(const GlobalOptions& g, const Status& s, const std::string& command);

/// A check for an option that takes numbers: each value must be a finite number within
/// [lo, hi] (NaN and infinities are refused; CLI::Range lets NaN through). A usage error
/// names the option and the bounds.
CLI::Validator finite_range(double lo, double hi);

/// Adds a finiteness check to every option of `app` and its subcommands that takes floating
/// point numbers (CLI11's type name FLOAT), so that none of them accepts nan or inf; their
/// bounds are checked by their own finite_range checks. Call it once all options are added.
void refuse_non_finite_numbers(CLI::App& app);

/// Adds to every option of `app` and its subcommands the checks of the forms docs/cli.md
/// documents: numbers in decimal only (CLI11 would read 0x10 as 16 and 010 as 8), integers
/// without a sign where they cannot be negative and within 64 bits (CLI11 takes -1 and 2^64 as
/// 2^64 - 1; a narrower integer it checks itself), and no empty text (`-o ""` named the current
/// folder). A usage error names the option. Call it once all options are added.
void refuse_odd_forms(CLI::App& app);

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
  std::string pois;  ///< --pois FILE: the POIs from this file instead of the scenario's
  CleanFlags clean;
  double resolution = 0.0;
  bool overwrite = false;
  bool whole_map = false;
};
/// The filters apply to point clouds only: an error naming the scan when one is given with an
/// OctoMap file (a usage error), else ok.
Status filters_apply(const ScanArgs& a);
/// Registers them on `app`; the scenario is required when `scenario_required`, the scan when
/// `scan_required` (else the command checks what it needs).
void add_scan_args(CLI::App& app, ScanArgs& a, bool scenario_required,
                   const std::string& scenario_help, const std::string& output_help,
                   bool scan_required = true);

/// Reads a --scenario argument: none when `path` is empty. An unreadable or invalid file is
/// reported (fail) and its exit code returned; else kExitOk.
int read_scenario_arg(const GlobalOptions& g, const std::string& path,
                      std::optional<Scenario>& scenario);

/// What map, plan and path check and read before their work: the cleaning options and the
/// scenario (when given).
struct ScanInputs {
  cloud::CleanOptions clean;
  std::optional<Scenario> scenario;
  /// The scenario differs from its file's text (POIs from a file, the scan's EPSG code).
  bool scenario_changed = false;
};
/// Reads the scenario `path` and completes it (planner/scenario_inputs.hpp): the scan's CRS
/// (a.scan, when given), the POIs from --pois or the scenario's POI file, 2-D POIs' heights from
/// the scan cleaned by in.clean. Warnings go to stderr. The error is reported and its exit code
/// returned; else kExitOk.
int complete_scenario_arg(const GlobalOptions& g, const std::string& path, const ScanArgs& a,
                          ScanInputs& in);
/// Fills `in` from `a`: bad cleaning options, and filters with an OctoMap file, are usage
/// errors of `command` (exit 2); an unreadable scenario is an error (exit 1). The error is
/// reported and its exit code returned; else kExitOk.
int read_scan_inputs(const GlobalOptions& g, const ScanArgs& a, const std::string& command,
                     ScanInputs& in);

/// -o,--output DIR and --overwrite, as every command that writes a folder registers them.
void add_output_args(CLI::App& app, std::string& out_dir, bool& overwrite,
                     const std::string& output_help, bool required = true);

/// The output rule of --overwrite.
inline io::Overwrite overwrite_rule(bool overwrite) {
  return overwrite ? io::Overwrite::kYes : io::Overwrite::kNo;
}

/// After map or plan failed with `failure` once the grid was built (`job` with a grid): writes
/// the maps all the same, so that map.png shows where the vehicle can drive, says so on stderr
/// (unless --quiet or --json), and reports `failure` (with the write's own error, if any).
/// Returns `code`. Without a grid it only reports `failure`.
int fail_after_maps(const GlobalOptions& g, const planner::MapJob* job, const ScanArgs& a,
                    const Status& failure, int code);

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
Runner add_tile(CLI::App& app, const GlobalOptions& g);
Runner add_campaign(CLI::App& app, const GlobalOptions& g);

}  // namespace scantour::cli
