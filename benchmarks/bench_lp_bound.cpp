// The covering tour's bounds side by side on the GTSP-LIB instances of benchmarks/instances/
// (catalogue.json): the older bound (src/tour/bound.cpp: 1-tree, subsets, assignment) and the LP
// bound (src/tour/lp_bound.cpp, CLP), each with its own time limit, against the best known
// value. GTSP: the clusters other than the start's are the POIs (read_instance).
//
//   build/bin/bench_lp_bound [--time-limit 10] [--filter SUBSTR] [--kind gtsp]
//       [--catalogue benchmarks/instances/catalogue.json]

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "../src/tour/bound.hpp"
#include "../src/tour/lp_bound.hpp"
#include "scantour/io/instance_io.hpp"
#include "scantour/tour/problem.hpp"

using nlohmann::json;
using namespace scantour;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  double limit = 10.0;
  std::string filter,
      kind = "gtsp",
      catalogue = std::string(SCANTOUR_SOURCE_DIR) + "/benchmarks/instances/catalogue.json";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--time-limit")
      limit = std::stod(v);
    else if (a == "--filter")
      filter = v;
    else if (a == "--kind")
      kind = v;
    else if (a == "--catalogue")
      catalogue = v;
    else {
      std::cerr << "bench_lp_bound: unknown option " << a << "\n";
      return 2;
    }
  }
  std::ifstream in(catalogue);
  const json cat = json::parse(in);
  const std::string dir = catalogue.substr(0, catalogue.find_last_of('/') + 1);
  std::printf(
      "| instance | nodes | best known | older bound | gap | s | LP bound | gap | LP s | LP rounds "
      "|\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (const json& e : cat["instances"]) {
    if (e.value("kind", "") != kind) continue;
    const std::string name = e.value("name", "");
    if (!filter.empty() && name.find(filter) == std::string::npos) continue;
    io::InstanceReadOptions ro;
    ro.coordinate_matrix = true;
    auto inst = io::read_instance(dir + e.value("file", ""), ro);
    if (!inst.ok()) {
      std::cerr << name << ": " << inst.status().message() << "\n";
      continue;
    }
    tour::MatrixOracle oracle(inst->cost, inst->positions);
    const std::size_t n = oracle.size();
    const VisibilityMatrix& vis = inst->visibility;
    std::vector<char> eligible(n, 0), need(vis.num_pois(), 0);
    for (std::size_t v = 1; v < n; ++v) eligible[v] = !vis.row(ViewpointId(v - 1)).empty();
    for (std::size_t q = 0; q < need.size(); ++q) need[q] = !vis.column(PoiId(q)).empty();
    auto w = [&](int a, int b) { return oracle.lower_bound(a, b); };
    const double known = e.value("known", NAN);
    auto t0 = std::chrono::steady_clock::now();
    const tour::LowerBound old = tour::detail::covering_bound(
        vis, eligible, need, inst->start_choices, n, w, known, StopCondition::after_seconds(limit));
    const double old_s = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    tour::detail::LpBoundOptions lo;
    lo.seconds = limit;
    lo.max_rounds = -1;
    const tour::LowerBound lp =
        tour::detail::lp_bound(vis, eligible, need, inst->start_choices, n, w, known,
                               StopCondition::after_seconds(limit), lo);
    const double lp_s = seconds_since(t0);
    // Whole-number costs: both round up, as the search does.
    const double ob = std::ceil(old.value - 1e-6), lb = std::ceil(lp.value - 1e-6);
    std::printf("| %s | %zu | %.0f | %.0f | %.2f%% | %.2f | %.0f | %.2f%% | %.2f | %d |%s\n",
                name.c_str(), n, known, ob, 100.0 * (known - ob) / known, old_s, lb,
                100.0 * (known - lb) / known, lp_s, lp.iterations,
                lp.method == "LP" ? "" : (" " + lp.note).c_str());
    std::fflush(stdout);
  }
  return 0;
}
