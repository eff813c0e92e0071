// Arc planning on the synthetic scenes and the FR-079 office floor: for all ordered pairs of
// viewpoints (and the start), time and expansions per arc, and the ratio of the hybrid A*
// length to the obstacle-free Reeds-Shepp length; an OMPL sampling planner over the same
// Reeds-Shepp space and collision check as a baseline. Prints a table, writes JSON:
//   build/bin/bench_path [--out benchmarks/results/path-cpp-2core.json] [--ompl-time 0.2]

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include "bench_common.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/motion/curves.hpp"
#include "scantour/motion/hybrid_astar.hpp"
#include "scantour/motion/ompl_baseline.hpp"
#include "scantour/planner/map_job.hpp"

using namespace scantour;

namespace {

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double idx = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(idx));
  const auto hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (v[hi] - v[lo]) * (idx - static_cast<double>(lo));
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_path;
  double ompl_time = 0.2;
  int ompl_pairs = 30;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc)
      out_path = argv[++i];
    else if (a == "--ompl-time" && i + 1 < argc)
      ompl_time = std::stod(argv[++i]);
    else if (a == "--ompl-pairs" && i + 1 < argc)
      ompl_pairs = std::stoi(argv[++i]);
    else {
      std::cerr << "usage: bench_path [--out FILE] [--ompl-time S] [--ompl-pairs N]\n";
      return 2;
    }
  }
  const std::string src = SCANTOUR_SOURCE_DIR;
  struct Case {
    std::string name, scan, scenario;
    std::optional<double> resolution;
  };
  std::vector<Case> cases = {{"cross-room",
                              src + "/datasets/cross-room.ply",
                              src + "/datasets/cross-room.scenario.yaml",
                              {}},
                             {"nine-rooms",
                              src + "/datasets/nine-rooms.ply",
                              src + "/datasets/nine-rooms.scenario.yaml",
                              {}}};
  const std::string fr = src + "/datasets/fr079-corridor/geb079.bt";
  if (std::filesystem::exists(fr))
    cases.push_back({"fr079 (.bt)", fr, src + "/datasets/fr079.scenario.yaml", {}});
  // The same floor from the PCD of its voxel centres in ../shared, at 0.1 m cells.
  const std::string frp = src + "/../shared/data/real/fr079-corridor/geb079_occupied_voxels.pcd";
  if (std::filesystem::exists(frp))
    cases.push_back({"fr079 (pcd)", frp, src + "/datasets/fr079.scenario.yaml", 0.1});
  nlohmann::json result = {
      {"benchmark", "path"}, {"machine", bench::machine()}, {"ompl_time_limit_s", ompl_time}};
  std::printf("%-16s %6s %5s %9s %9s %9s %10s %9s %9s | %9s %9s %9s\n", "scene", "cell m", "arcs",
              "found", "median ms", "p95 ms", "expansions", "len/RS", "p95 len/RS", "ompl ok",
              "ompl ms", "ompl/ours");
  for (const Case& c : cases) {
    auto sc = io::read_scenario(c.scenario);
    if (!sc.ok()) {
      std::cerr << sc.status().message() << "\n";
      return 1;
    }
    planner::MapJobOptions mo;
    mo.resolution = c.resolution;
    auto job = planner::run_map_job(c.scan, *sc, mo);
    if (!job.ok()) {
      std::cerr << job.status().message() << "\n";
      return 1;
    }
    const auto& grid = *job->grid;
    std::vector<Pose2> poses = {
        {sc->start.x - job->origin.x(), sc->start.y - job->origin.y(), sc->start.yaw}};
    for (const auto& v : job->viewpoints->viewpoints)
      poses.push_back({v.sensor.x(), v.sensor.y(), 0.0});
    motion::HybridAStar hybrid(grid, sc->vehicle);
    motion::CurveArcPlanner rs(sc->vehicle.min_turning_radius, sc->vehicle.can_reverse);
    std::vector<double> ms, ratio, exps;
    std::size_t arcs = 0, found = 0;
    std::vector<std::pair<std::size_t, std::size_t>> done_pairs;
    for (std::size_t a = 0; a < poses.size(); ++a)
      for (std::size_t b = 0; b < poses.size(); ++b) {
        if (a == b || b == 0) continue;
        // From a viewpoint the vehicle leaves in the heading it arrived with; use +x and -x
        // alternately (along the FR-079 corridor; either way round in the rooms).
        Pose2 from = poses[a];
        if (a > 0) from.yaw = (b % 2) ? 0.0 : 3.14159265;
        const ArcQuery q{from, Vec2d(poses[b].x, poses[b].y), std::nullopt};
        const auto r = hybrid.plan(q, StopCondition::after_seconds(5));
        ++arcs;
        if (!r.found()) continue;
        ++found;
        ms.push_back(r.seconds * 1e3);
        exps.push_back(static_cast<double>(r.expansions));
        const auto lb = rs.plan(q, StopCondition::after_seconds(1));
        ratio.push_back(r.length / std::max(1e-9, lb.length));
        done_pairs.emplace_back(a, b);
      }
    // OMPL baseline on a subset of the same arcs.
    std::vector<double> oms, oratio;
    std::size_t ook = 0, otried = 0;
    for (std::size_t k = 0; k < done_pairs.size() && static_cast<int>(otried) < ompl_pairs;
         k += std::max<std::size_t>(1, done_pairs.size() / static_cast<std::size_t>(ompl_pairs))) {
      const auto [a, b] = done_pairs[k];
      Pose2 from = poses[a];
      if (a > 0) from.yaw = (b % 2) ? 0.0 : 3.14159265;
      const ArcQuery q{from, Vec2d(poses[b].x, poses[b].y), std::nullopt};
      ++otried;
      const auto o = motion::plan_with_ompl(grid, sc->vehicle, q, ompl_time, 42 + k);
      if (!o.found()) continue;
      ++ook;
      oms.push_back(o.seconds * 1e3);
      const auto ours = hybrid.plan(q, StopCondition::after_seconds(5));
      oratio.push_back(o.length / ours.length);
    }
    const double med = percentile(ms, 0.5), p95 = percentile(ms, 0.95);
    std::printf("%-16s %6.2f %5zu %9zu %9.2f %9.2f %10.0f %9.3f %9.3f | %4zu/%-4zu %9.1f %9.3f\n",
                c.name.c_str(), grid.geometry().resolution, arcs, found, med, p95,
                percentile(exps, 0.5), percentile(ratio, 0.5), percentile(ratio, 0.95), ook, otried,
                percentile(oms, 0.5), percentile(oratio, 0.5));
    result["scenes"].push_back({{"scene", c.name},
                                {"cell_m", grid.geometry().resolution},
                                {"arcs", arcs},
                                {"found", found},
                                {"median_ms", med},
                                {"p95_ms", p95},
                                {"max_ms", percentile(ms, 1.0)},
                                {"median_expansions", percentile(exps, 0.5)},
                                {"p95_expansions", percentile(exps, 0.95)},
                                {"median_length_over_rs", percentile(ratio, 0.5)},
                                {"p95_length_over_rs", percentile(ratio, 0.95)},
                                {"ompl",
                                 {{"planner", "RRT* + simplify"},
                                  {"tried", otried},
                                  {"found", ook},
                                  {"median_ms", percentile(oms, 0.5)},
                                  {"median_length_over_ours", percentile(oratio, 0.5)}}}});
  }
  if (!out_path.empty()) {
    std::ofstream(out_path) << result.dump(2) << "\n";
    std::printf("wrote %s\n", out_path.c_str());
  }
  return 0;
}
