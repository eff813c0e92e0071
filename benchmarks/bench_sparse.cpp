// The covering search's sparse mode at city scale (issue 24, item 3): covering instances of
// 10^4 and 10^5 viewpoints along a street grid (3 viewpoints per POI,
// tests/unit/covering_city.hpp), searched within a time limit in the automatic mode (sparse above
// 4,096 nodes), on straight- line arcs through the arc cache (heading-dependent: the refinement
// plans real arcs) and on CEIL_2D points (heading-independent). Reports the tour's cost against its
// bound, its stops, the POIs left unobserved and the peak resident memory after each run. Writes
// JSON:
//   build/bin/bench_sparse [--out benchmarks/results/sparse-cpp-2core.json] [--seconds 60]
//                          [--sizes 10000,100000] [--arcs straight,ceil2d]
//                          [--table auto|dense|sparse]

#include <cstdio>
#include <iostream>
#include <sstream>

#include "../tests/unit/covering_city.hpp"
#include "bench_common.hpp"
#include "scantour/tour/coordinate_oracle.hpp"
#include "scantour/tour/search.hpp"

using namespace scantour;
using namespace scantour::tour;

int main(int argc, char** argv) {
  std::string out_path;
  double seconds = 60.0;
  std::vector<int> sizes = {10000, 100000};
  std::vector<std::string> kinds = {"straight", "ceil2d"};
  std::string table = "auto";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--out") {
      out_path = v;
    } else if (a == "--seconds") {
      seconds = std::stod(v);
    } else if (a == "--sizes") {
      sizes.clear();
      std::stringstream ss(v);
      for (std::string s; std::getline(ss, s, ',');) sizes.push_back(std::stoi(s));
    } else if (a == "--arcs") {
      kinds.clear();
      std::stringstream ss(v);
      for (std::string s; std::getline(ss, s, ',');) kinds.push_back(s);
    } else if (a == "--table" && (v == "auto" || v == "dense" || v == "sparse")) {
      table = v;
    } else {
      std::cerr << "bench_sparse: unknown option " << a << "\n";
      return 2;
    }
  }
  nlohmann::json result = {{"benchmark", "sparse"},
                           {"machine", bench::machine()},
                           {"seconds", seconds},
                           {"table", table},
                           {"rows", nlohmann::json::array()}};
  std::printf("%-8s %-10s | %8s %9s %12s %12s %7s %6s %8s %9s\n", "nodes", "arcs", "pois", "stops",
              "cost", "bound", "gap%", "unobs", "seconds", "peak MiB");
  for (int n : sizes) {
    const Stopwatch build;
    const test::CoveringCity c = test::covering_city(2024, n, n, 3);
    const double build_s = build.seconds();
    for (const std::string& kind : kinds) {
      std::shared_ptr<ArcCache> cache;
      std::unique_ptr<ArcOracle> oracle;
      if (kind == "straight") {
        cache = std::make_shared<ArcCache>(std::make_shared<EuclideanArcPlanner>(), c.nodes, 36);
        oracle = std::make_unique<PlannerOracle>(cache, 0.0, 1.0);
      } else {
        std::vector<Point3> pts;
        for (const Vec2d& p : c.nodes) pts.push_back({p.x(), p.y(), 0.0});
        oracle = std::make_unique<CoordinateOracle>(std::move(pts), PointMetric::kCeil2d);
      }
      CoverageProblem p{c.vis, oracle.get()};
      SearchOptions so;
      using T = SearchOptions::CostTable;
      // Phases on stderr, with the time each starts.
      const Stopwatch clock;
      std::string phase;
      so.progress = [&](const SearchProgress& pr) {
        if (phase == pr.phase) return;
        phase = pr.phase;
        std::fprintf(stderr, "  %.1f s: %s (best %.1f, round %zu)\n", clock.seconds(), pr.phase,
                     pr.best_cost, pr.round);
      };
      so.cost_table = table == "dense" ? T::kDense : table == "sparse" ? T::kSparse : T::kAuto;
      const Tour t = search(p, so, StopCondition::after_seconds(seconds));
      const double peak = bench::peak_rss_mib();
      std::printf("%-8d %-10s | %8zu %9zu %12.1f %12.1f %7.2f %6zu %8.1f %9.0f\n", n, kind.c_str(),
                  c.vis.num_pois(), t.nodes.size(), t.cost, t.bound, 100.0 * t.gap(),
                  t.unobserved.size(), t.seconds, peak);
      std::fflush(stdout);
      result["rows"].push_back({{"nodes", n + 1},
                                {"arcs", kind},
                                {"pois", c.vis.num_pois()},
                                {"instance_seconds", build_s},
                                {"stops", t.nodes.size()},
                                {"cost", t.cost},
                                {"bound", t.bound},
                                {"bound_method", t.bound_method},
                                {"gap_pct", 100.0 * t.gap()},
                                {"unobserved", t.unobserved.size()},
                                {"status", to_string(t.status)},
                                {"rounds", t.iterations},
                                {"arcs_planned", t.arcs_planned},
                                {"seconds", t.seconds},
                                {"peak_rss_mib", peak}});
    }
  }
  if (!out_path.empty()) {
    if (auto s = bench::write_json(out_path, result); !s.ok()) {
      std::cerr << "bench_sparse: " << s.message() << "\n";
      return 1;
    }
    std::printf("wrote %s\n", out_path.c_str());
  }
  return 0;
}
