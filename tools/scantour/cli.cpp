// The options that several subcommands share (cli.hpp).

#include "cli.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cstdint>
#include <ctime>
#include <fstream>
#include <iterator>
#include <sstream>

#include "scantour/io/scenario_io.hpp"
#include "scantour/planner/scenario_inputs.hpp"

namespace scantour::cli {
namespace {

std::string bound_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void print_error_line(const Status& s) {
  std::cerr << "scantour: error: " << safe_text(s.message()) << "\n";
}

}  // namespace

double seconds_since_process_start() {
  static const auto first_call = std::chrono::steady_clock::now();
  const double since_first =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - first_call).count();
  // /proc/self/stat's 22nd field: the start time in clock ticks after boot (CLOCK_BOOTTIME).
  std::ifstream in("/proc/self/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close = text.rfind(')');  // the command name (field 2) may hold spaces
  timespec now{};
  const long ticks = sysconf(_SC_CLK_TCK);
  if (close == std::string::npos || ticks <= 0 || clock_gettime(CLOCK_BOOTTIME, &now) != 0)
    return since_first;
  std::istringstream fields(text.substr(close + 2));
  std::string field;
  for (int k = 3; k < 22 && (fields >> field); ++k) {
  }
  unsigned long long start = 0;
  if (!(fields >> start)) return since_first;
  const double up = static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
  const double since = up - static_cast<double>(start) / static_cast<double>(ticks);
  return since >= 0.0 && since < 1e7 ? std::max(since, since_first) : since_first;
}

nlohmann::json error_json(const Status& s) {
  return {{"kind", to_string(s.code())}, {"message", safe_text(s.message())}};
}

void report_error(const GlobalOptions& g, const Status& s, const std::vector<Status>& also) {
  if (g.json) {
    nlohmann::json e = error_json(s);
    if (!also.empty()) {
      e["also"] = nlohmann::json::array();
      for (const Status& a : also) e["also"].push_back(error_json(a));
    }
    std::cout << json_text(nlohmann::json{{"error", e}}, 2) << "\n";
  }
  for (const Status& a : also) print_error_line(a);
  print_error_line(s);
}

void error_line(const Status& s) {
  print_error_line(s);
}

int usage_error(const GlobalOptions& g, const Status& s, const std::string& command) {
  report_error(g, s);
  std::cerr << "hint: 'scantour" << (command.empty() ? "" : " ") << command
            << " --help' lists the options and their forms\n";
  return kExitUsage;
}

CLI::Validator finite_range(double lo, double hi) {
  const std::string range = bound_text(lo) + " to " + bound_text(hi);
  return CLI::Validator(
      [lo, hi, range](std::string& input) -> std::string {
        double v = 0.0;
        if (!CLI::detail::lexical_cast(input, v)) return "'" + input + "' is not a number";
        if (!std::isfinite(v)) return "'" + input + "' is not a finite number";
        if (v < lo || v > hi) return "'" + input + "' is outside " + range;
        return {};
      },
      "FINITE in [" + range + "]");
}

void refuse_non_finite_numbers(CLI::App& app) {
  const CLI::Validator finite(
      [](std::string& input) -> std::string {
        double v = 0.0;
        if (CLI::detail::lexical_cast(input, v) && !std::isfinite(v))
          return "'" + input + "' is not a finite number";
        return {};  // anything else is the parser's to refuse
      },
      "");
  for (CLI::Option* o : app.get_options())
    if (o->get_type_name().rfind("FLOAT", 0) == 0) o->check(finite);
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
    refuse_non_finite_numbers(*sub);
}

namespace {

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

/// A decimal integer: an optional sign (`negative` allowed or not), digits; leading zeros and a
/// plus sign are dropped (so that CLI11 does not read 010 as octal), and the value must fit 64
/// bits. Empty when it is one; else what is wrong.
std::string decimal_integer(std::string& input, bool negative) {
  std::string digits = input;
  const bool minus = !digits.empty() && digits[0] == '-';
  if (!digits.empty() && (digits[0] == '+' || minus)) digits.erase(0, 1);
  if (!all_digits(digits)) return "'" + input + "' is not a whole number in decimal digits";
  if (minus && !negative) return "'" + input + "' is negative; it must be 0 or more";
  digits.erase(0, std::min(digits.find_first_not_of('0'), digits.size() - 1));
  const std::string kept = (minus ? "-" : "") + digits;
  bool fits = false;
  if (negative) {
    std::int64_t v = 0;
    const auto r = std::from_chars(kept.data(), kept.data() + kept.size(), v);
    fits = r.ec == std::errc() && r.ptr == kept.data() + kept.size();
  } else {
    std::uint64_t v = 0;
    const auto r = std::from_chars(kept.data(), kept.data() + kept.size(), v);
    fits = r.ec == std::errc() && r.ptr == kept.data() + kept.size();
  }
  if (!fits)
    return "'" + input + "' is out of range (at most " +
           (negative ? std::string("9223372036854775807") : std::string("18446744073709551615")) +
           ")";
  input = kept;
  return {};
}

/// A decimal number: digits with an optional point and exponent (no 0x, no inf or nan: those the
/// finiteness check names).
std::string decimal_number(const std::string& input) {
  std::size_t i = 0;
  const std::size_t n = input.size();
  if (i < n && (input[i] == '+' || input[i] == '-')) ++i;
  std::size_t digits = 0;
  while (i < n && std::isdigit(static_cast<unsigned char>(input[i]))) ++i, ++digits;
  if (i < n && input[i] == '.') {
    ++i;
    while (i < n && std::isdigit(static_cast<unsigned char>(input[i]))) ++i, ++digits;
  }
  bool ok = digits > 0;
  if (ok && i < n && (input[i] == 'e' || input[i] == 'E')) {
    ++i;
    if (i < n && (input[i] == '+' || input[i] == '-')) ++i;
    ok = i < n && std::isdigit(static_cast<unsigned char>(input[i]));
    while (i < n && std::isdigit(static_cast<unsigned char>(input[i]))) ++i;
  }
  if (ok && i == n) return {};
  double v = 0.0;
  if (CLI::detail::lexical_cast(input, v) && !std::isfinite(v)) return {};  // named elsewhere
  return "'" + input + "' is not a decimal number";
}

}  // namespace

void refuse_odd_forms(CLI::App& app) {
  const CLI::Validator number([](std::string& in) { return decimal_number(in); }, "");
  const CLI::Validator whole([](std::string& in) { return decimal_integer(in, true); }, "");
  const CLI::Validator count([](std::string& in) { return decimal_integer(in, false); }, "");
  const CLI::Validator text(
      [](std::string& in) -> std::string {
        return in.empty() ? "an empty value (a path or a name is needed)" : "";
      },
      "");
  for (CLI::Option* o : app.get_options()) {
    const std::string type = o->get_type_name();
    if (type.rfind("FLOAT", 0) == 0) o->check(number);
    // A transform (it may drop a plus sign and leading zeros), run before the option's checks.
    if (type.rfind("INT", 0) == 0) o->transform(whole);
    if (type.rfind("UINT", 0) == 0) o->transform(count);
    if (type.rfind("TEXT", 0) == 0) o->check(text);
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) refuse_odd_forms(*sub);
}

void add_clean_flags(CLI::App& app, CleanFlags& f) {
  app.add_option("--crop", f.crop, "Keep points inside xmin,ymin,zmin,xmax,ymax,zmax (scan frame)")
      ->delimiter(',')
      ->expected(6);
  app.add_option("--range-origin", f.range_origin,
                 "Sensor position x,y,z for --min-range and --max-range (default 0,0,0)")
      ->delimiter(',')
      ->expected(3);
  app.add_option("--min-range", f.min_range,
                 "Drop points nearer than this to the range origin (m, 0 to 1e7)")
      ->check(finite_range(0.0, 1e7));
  app.add_option("--max-range", f.max_range,
                 "Drop points further than this from the range origin (m, 0 to 1e7)")
      ->check(finite_range(0.0, 1e7));
  app.add_option("--voxel", f.voxel,
                 "Downsample to one centroid per voxel of this edge (m, 0 to 100; 0: off)")
      ->check(finite_range(0.0, 100.0));
}

cloud::CleanOptions clean_options(const CleanFlags& f) {
  cloud::CleanOptions opt;
  if (f.crop.size() == 6) {
    Box3d b;
    b.min = Vec3d(f.crop[0], f.crop[1], f.crop[2]);
    b.max = Vec3d(f.crop[3], f.crop[4], f.crop[5]);
    opt.crop = b;
  }
  if (f.range_origin.size() == 3)
    opt.range_origin = Vec3d(f.range_origin[0], f.range_origin[1], f.range_origin[2]);
  if (f.range_origin.empty() && (f.min_range > 0.0 || std::isfinite(f.max_range)))
    opt.range_origin = Vec3d::Zero();  // a single sweep: the sensor sits at the file's origin
  opt.min_range = f.min_range;
  opt.max_range = f.max_range;
  opt.voxel_size = f.voxel;
  return opt;
}

Status filters_apply(const ScanArgs& a) {
  const CleanFlags& f = a.clean;
  const bool any = !f.crop.empty() || !f.range_origin.empty() || f.min_range > 0.0 ||
                   std::isfinite(f.max_range) || f.voxel > 0.0;
  if (any && cloud::is_octomap_file(a.scan))
    return Status::Invalid(
        a.scan +
        ": --crop, --range-origin, --min-range, --max-range and --voxel filter "
        "point clouds; this is an OctoMap file (its voxels are used as they are)");
  return Status::Ok();
}

void add_scan_args(CLI::App& app, ScanArgs& a, bool scenario_required,
                   const std::string& scenario_help, const std::string& output_help,
                   bool scan_required) {
  auto* scan = app.add_option("scan", a.scan, "Point cloud or OctoMap .bt file");
  if (scan_required) scan->required();
  auto* sc = app.add_option("--scenario", a.scenario, scenario_help);
  if (scenario_required) sc->required();
  add_output_args(app, a.out_dir, a.overwrite, output_help);
  app.add_option("--resolution", a.resolution,
                 "Octree and grid resolution in m, 0.01 to 5 (default: the scenario's)")
      ->check(finite_range(0.01, 5.0));
  app.add_option("--pois", a.pois,
                 "POIs from this file instead of the scenario's (GeoPackage, GeoJSON, Shapefile, "
                 "CSV, YAML; docs/formats.md, \"POI layers\")");
  add_clean_flags(app, a.clean);
  app.add_flag("--whole-map", a.whole_map,
               "Draw the whole map in the pictures (default: the work area, i.e. the POIs, the "
               "start and the drive, with a margin)");
}

void add_output_args(CLI::App& app, std::string& out_dir, bool& overwrite,
                     const std::string& output_help, bool required) {
  auto* o = app.add_option("-o,--output", out_dir, output_help);
  if (required) o->required();
  app.add_flag("--overwrite", overwrite, "Replace files of the same name in the folder");
}

int read_scenario_arg(const GlobalOptions& g, const std::string& path,
                      std::optional<Scenario>& scenario) {
  scenario.reset();
  if (path.empty()) return kExitOk;
  auto sc = io::read_scenario(path);
  if (!sc.ok()) return fail(g, sc.status());
  scenario = std::move(sc).value();
  return kExitOk;
}

int read_scan_inputs(const GlobalOptions& g, const ScanArgs& a, const std::string& command,
                     ScanInputs& in) {
  in.clean = clean_options(a.clean);
  if (auto s = in.clean.validate(); !s.ok())
    return usage_error(g, s.with_context("options"), command);
  if (auto s = filters_apply(a); !s.ok()) return usage_error(g, s, command);
  if (a.scenario.empty()) {
    if (!a.pois.empty() && command != "plan")  // plan reads --from DIR's stored scenario
      return usage_error(g, Status::Invalid("--pois replaces a scenario's POIs: give --scenario"),
                         command);
    return kExitOk;
  }
  return complete_scenario_arg(g, a.scenario, a, in);
}

int complete_scenario_arg(const GlobalOptions& g, const std::string& path, const ScanArgs& a,
                          ScanInputs& in) {
  auto src = io::read_scenario_source(path);
  if (!src.ok()) return fail(g, src.status());
  planner::ScenarioInputs si;
  si.scenario_file = path;
  si.pois_file = a.pois.empty() ? src->pois_file : a.pois;
  si.scan = a.scan;
  si.clean = in.clean;
  auto done = planner::complete_scenario(std::move(src->scenario), si);
  if (!done.ok()) return fail(g, done.status());
  if (!g.quiet && !g.json)
    for (const std::string& w : done->warnings)
      std::cerr << "scantour: warning: " << safe_text(w) << "\n";
  in.scenario = std::move(done->scenario);
  in.scenario_changed = done->changed;
  return kExitOk;
}

int fail_after_maps(const GlobalOptions& g, const planner::MapJob* job, const ScanArgs& a,
                    const Status& failure, int code) {
  std::vector<Status> also;
  if (job && job->grid) {
    io::PictureOptions pictures;
    pictures.whole_map = a.whole_map;
    if (auto s = io::write_map_outputs(*job, a.out_dir, overwrite_rule(a.overwrite), pictures);
        !s.ok())
      also.push_back(s);
    else if (!g.quiet && !g.json)
      std::cerr << "scantour: wrote the maps to " << a.out_dir
                << "/{occupancy.bt, navigability.pgm, navigability.yaml, map.png}\n";
  }
  report_error(g, failure, also);
  return code;
}

}  // namespace scantour::cli
