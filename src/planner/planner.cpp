// Planner: the stages of planner/stages.hpp composed into one plan, with the stored artefacts
// (planner/artefacts.hpp) read back where their manifests match.

#include "scantour/planner/planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "planner_run.hpp"
#include "scantour/core/bytes.hpp"
#include "scantour/core/timing.hpp"
#include "scantour/io/georef.hpp"
#include "scantour/planner/artefacts.hpp"
#include "scantour/planner/stages.hpp"

namespace scantour::planner {

namespace {}  // namespace

Planner::Planner(Scenario scenario, PlannerOptions options)
    : input_(scenario), scenario_(std::move(scenario)), options_(std::move(options)) {}

Planner::~Planner() = default;

bool Planner::report(const std::string& stage, double f) {
  ProgressReport r;
  r.stage = stage;
  r.fraction = f;
  return report(r);
}

bool Planner::report(const ProgressReport& r0) {
  ProgressReport r = r0;
  r.fraction = std::clamp(std::max(r.fraction, reported_), 0.0, 1.0);
  reported_ = r.fraction;
  bool go = true;
  if (progress_) go = progress_(r.stage, r.fraction) && go;
  if (reporter_) go = reporter_(r) && go;
  if (!go) cancel_.store(true);
  return go;
}

Status Planner::begin(Run& r, const StopCondition& stop, bool merge) {
  reported_ = 0.0;
  out_of_time_.clear();
  job_.reset();
  arcs_.reset();
  scenario_ = input_;
  merge_ = PoiMerge();
  if (auto s = options_.validate(); !s.ok()) return s;
  if (auto s = scenario_.validate(); !s.ok()) return s;
  // Colocated POIs: one POI for the visibility stage, the tour and the pictures; the plan
  // lists every id (expand_plan in plan_job).
  if (merge) {
    merge_ = merge_pois(input_, options_.resolution.value_or(input_.map.resolution));
    if (merge_.any()) scenario_ = merge_.merged;
  }
  if (scenario_.end == TourEnd::kAnywhere &&
      options_.observe.value_or(scenario_.observe) == ObserveMode::kDrive)
    return Status::Unsupported(
        "end: anywhere (an open route) is planned in stop-and-go mode only so far; give "
        "observe: stops (or --observe stops), or leave end out");
  if (scenario_.epsg) {  // fail before the work, not when the files are written
    auto g = io::Georeference::from_epsg(*scenario_.epsg);
    if (!g.ok()) return g.status().with_context("the scenario's epsg");
  }
  r.stop = options_.time_limit
               ? StopCondition::any_of({stop, StopCondition::after_seconds(*options_.time_limit)})
               : stop;
  r.stop = r.stop.with_cancel(&cancel_);
  if (!options_.artefacts.empty()) r.store.emplace(options_.artefacts);
  return Status::Ok();
}

MapStage Planner::map_stage() const {
  return MapStage(scenario_, options_.map_job_options());
}

StageControl Planner::control(const Run& r, double lo, double hi) {
  return {r.stop, [this, lo, hi](const ProgressReport& p) {
            ProgressReport q = p;
            q.fraction = lo + (hi - lo) * p.stage_fraction;
            return report(q);
          }};
}

Result<Plan> Planner::plan(const std::string& scan, const StopCondition& stop) {
  Run r;
  if (auto s = begin(r, stop); !s.ok()) return s;
  if (!report("load", 0.0)) return cancelled_in("load");
  // A limit that cannot hold the map stage fails before the scan is read (unless the store
  // holds the stage).
  if (const auto left = r.stop.remaining_seconds(); left && !r.store) {
    std::error_code ec;
    const auto bytes = std::filesystem::file_size(scan, ec);
    const double need = ec ? 0.0 : map_stage_seconds_from_bytes(static_cast<double>(bytes));
    if (!ec && *left < need) {
      char msg[320];
      std::snprintf(msg, sizeof msg,
                    ": the time limit leaves %.2f s, and the map stage (load, octree, "
                    "navigability) needs about %.2f s for a scan of %.1f MB (at %.0f MB a second "
                    "to load and %.0f M points a second a step, a fast machine's rates); nothing "
                    "was planned",
                    *left, need, static_cast<double>(bytes) / 1e6, kMapBytesPerSecond / 1e6,
                    kMapPointsPerSecond / 1e6);
      out_of_time_ = "load";
      return Status::BudgetSpent(scan + msg);
    }
  }
  std::string hash;
  if (r.store) {
    auto h = file_hash(scan);
    if (!h.ok()) return h.status();
    hash = scan_key(*h, scan, options_.clean);
    r.keys = stage_keys(scenario_, options_, hash, drive_mode());
  }
  bool reused = false;
  std::string note;
  auto run = detail::map_stage(
      r.store, r.keys, hash, scenario_, [&] { return map_stage().run(scan, control(r, 0.0, 0.2)); },
      reused, note);
  if (reused && run.job) run.job->times.load = seconds_since(r.t0);  // the read, as its load
  auto result = plan_job(std::move(run), r);
  if (result.ok() && !result->stages.empty()) {
    result->stages.front().reused = reused;
    if (!note.empty()) result->stages.front().detail += "; " + note;
  }
  return result;
}

Result<Plan> Planner::plan(cloud::PointCloud cloud, const StopCondition& stop) {
  Run r;
  if (auto s = begin(r, stop); !s.ok()) return s;
  if (!report("map", 0.0)) return cancelled_in("map");
  std::string hash;
  if (r.store) {
    Hasher h;
    h.add<std::uint64_t>(cloud.points.size());
    h.bytes(std::string_view(reinterpret_cast<const char*>(cloud.points.data()),
                             cloud.points.size() * sizeof(Vec3f)));
    for (int a = 0; a < 3; ++a) h.add<double>(cloud.origin[a]);
    hash = scan_key(h.hex(), cloud.source, {});  // a cloud in memory is taken as it is
    r.keys = stage_keys(scenario_, options_, hash, drive_mode());
  }
  bool reused = false;
  std::string note;
  auto run = detail::map_stage(
      r.store, r.keys, hash, scenario_,
      [&] { return map_stage().run(std::move(cloud), control(r, 0.0, 0.2)); }, reused, note);
  if (reused && run.job) run.job->times.load = seconds_since(r.t0);  // the read, as its load
  auto result = plan_job(std::move(run), r);
  if (result.ok() && !result->stages.empty()) {
    result->stages.front().reused = reused;
    if (!note.empty()) result->stages.front().detail += "; " + note;
  }
  return result;
}

Result<Plan> Planner::plan(density::OccupancyMap map, std::string source,
                           const StopCondition& stop) {
  Run r;
  if (auto s = begin(r, stop); !s.ok()) return s;
  if (!report("map", 0.0)) return cancelled_in("map");
  std::string hash;
  if (r.store) {
    hash = scan_key(Hasher().bytes(map.to_bt()).hex(), source, {});
    r.keys = stage_keys(scenario_, options_, hash, drive_mode());
  }
  bool reused = false;
  std::string note;
  auto run = detail::map_stage(
      r.store, r.keys, hash, scenario_,
      [&] { return map_stage().run(std::move(map), std::move(source), control(r, 0.0, 0.2)); },
      reused, note);
  if (reused && run.job) run.job->times.load = seconds_since(r.t0);  // the read, as its load
  auto result = plan_job(std::move(run), r);
  if (result.ok() && !result->stages.empty()) {
    result->stages.front().reused = reused;
    if (!note.empty()) result->stages.front().detail += "; " + note;
  }
  return result;
}

Result<Plan> Planner::plan_from_artefacts(const std::string& dir, const StopCondition& stop) {
  Run r;
  if (auto s = begin(r, stop); !s.ok()) return s;
  r.store.emplace(dir,
                  ArtefactStore::Access::kReadOnly);  // a plan from a store writes nothing there
  auto input = r.store->map_input();
  if (!input.ok())
    return Status::Invalid(dir + ": no stored map stage to plan from (" + input.status().message() +
                           ")");
  r.keys = stage_keys(scenario_, options_, input->scan_key, drive_mode());
  if (!r.store->matches("map", r.keys->map))
    return Status::Invalid(
        dir + "/map: made with another scenario or other options than these (its key " +
        r.store->stored_key("map").value_or("?") + ", these give " + r.keys->map +
        "): plan from the scan to compute the map again");
  if (!report("map", 0.0)) return cancelled_in("map");
  auto job = r.store->read_map(r.keys->map, scenario_);
  if (!job.ok()) return job.status();
  r.from_artefacts = true;
  MapJobRun run;
  run.job.emplace(std::move(job).value());
  run.job->times.load = seconds_since(r.t0);  // reading the stored map, as its load
  return plan_job(std::move(run), r);
}

Result<Plan> Planner::plan(MapJob job, const StopCondition& stop) {
  Run r;
  if (auto s = begin(r, stop, false); !s.ok()) return s;
  if (!job.map || !job.grid || !job.viewpoints)
    return Status::Invalid("planner: plan(MapJob) needs a job with its map, grid and viewpoints");
  if (job.viewpoints->matrix.num_pois() != scenario_.pois.size())
    return Status::Invalid("planner: the job's visibility covers " +
                           std::to_string(job.viewpoints->matrix.num_pois()) +
                           " POIs, the scenario has " + std::to_string(scenario_.pois.size()));
  job.scenario = scenario_;
  job.has_scenario = true;
  r.from_artefacts = true;
  r.visibility_given = true;
  MapJobRun run;
  run.job.emplace(std::move(job));
  return plan_job(std::move(run), r);
}

Status Planner::tour_ready() const {
  if (!arcs_)
    return Status::Invalid("planner: no tour problem yet (plan() has not reached the tour stage)");
  return Status::Ok();
}

Result<tour::Tour> Planner::exhaustive_tour(const tour::ExhaustiveOptions& options,
                                            const StopCondition& stop) {
  if (auto s = tour_ready(); !s.ok()) return s;
  if (auto s = options.validate(); !s.ok()) return s;
  const std::size_t n = arcs_->problem().num_nodes();
  for (int v : options.incumbent)
    if (v > static_cast<int>(n))
      return Status::Invalid("planner: incumbent node " + std::to_string(v) + " is beyond the " +
                             std::to_string(n) + " candidate nodes");
  return tour::exhaustive(arcs_->problem(), options, stop);
}

Result<tour::Tour> Planner::evaluate_tour(const std::vector<int>& nodes) {
  if (auto s = tour_ready(); !s.ok()) return s;
  const int n = static_cast<int>(arcs_->problem().num_nodes());
  for (int v : nodes)
    if (v < 1 || v > n)
      return Status::Invalid("planner: tour node " + std::to_string(v) + " is not within 1.." +
                             std::to_string(n));
  return tour::evaluate(arcs_->problem(), nodes);
}

Result<std::vector<PathPose>> Planner::tour_drive(const std::vector<int>& nodes) {
  auto t = evaluate_tour(nodes);  // checks the nodes
  if (!t.ok()) return t.status();
  std::vector<PathPose> drive;
  int at = 0;
  double yaw = scenario_.start.yaw;
  std::vector<int> seq = nodes;
  seq.push_back(0);
  for (int to : seq) {
    const auto arc = arcs_->oracle().full_arc(at, yaw, to);
    for (const auto& p : arc->path) drive.push_back(p);
    at = to;
    yaw = arc->arrival.yaw;
  }
  return drive;
}

}  // namespace scantour::planner
