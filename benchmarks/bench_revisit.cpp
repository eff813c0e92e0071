// The revisit study (Ryu 2019) reproduced: the full study (6 states x 10 GA runs x 2 variants,
// backtracking and the two controls), the one-state-one-run study, and the Monte Carlo NEES check
// (default filter, and the association gate of 4 for comparison). Prints a table and
// writes JSON:
//   build/bin/bench_revisit [--out benchmarks/results/revisit-cpp-2core.json] [--states 6]
//                           [--runs 10] [--mc 50] [--no-gate-comparison] [--threads 2]

#include <array>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "bench_common.hpp"
#include "scantour/planner/revisit_study.hpp"
#include "scantour/revisit/study.hpp"

using namespace scantour;
using namespace scantour::revisit;

namespace {

nlohmann::json nees_json(const NeesSummary& s) {
  return {{"mean", s.mean},
          {"lower95", s.lower},
          {"upper95", s.upper},
          {"mean_dof", s.mean_dof},
          {"inside", s.inside()}};
}

nlohmann::json consistency_json(const ConsistencyResult& c) {
  return {{"runs", c.runs},
          {"robot_at_planning", nees_json(c.robot_plan)},
          {"robot_at_end", nees_json(c.robot_end)},
          {"landmarks_at_planning", nees_json(c.landmarks_plan)},
          {"landmarks_at_end", nees_json(c.landmarks_end)},
          {"min_eigenvalue", c.min_eigenvalue},
          {"max_asymmetry", c.max_asymmetry},
          {"seconds", c.seconds}};
}

void print_consistency(const char* name, const ConsistencyResult& c) {
  auto row = [](const char* what, const NeesSummary& s) {
    std::printf("  %-22s %8.2f   [%7.2f, %7.2f]  dof %6.1f  %s\n", what, s.mean, s.lower, s.upper,
                s.mean_dof, s.inside() ? "inside" : "OUTSIDE");
  };
  std::printf("\nNEES, %s (%d Monte Carlo runs, %.1f s): average   95%% bounds\n", name, c.runs,
              c.seconds);
  row("robot at planning", c.robot_plan);
  row("robot at end", c.robot_end);
  row("landmarks at planning", c.landmarks_plan);
  row("landmarks at end", c.landmarks_end);
  std::printf("  smallest covariance eigenvalue %.3e, largest asymmetry %.1e\n", c.min_eigenvalue,
              c.max_asymmetry);
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_path = "benchmarks/results/revisit-cpp-2core.json";
  StudyOptions o;
  int mc = 50;
  bool gate_comparison = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc)
      out_path = argv[++i];
    else if (a == "--states" && i + 1 < argc)
      o.states = std::stoi(argv[++i]);
    else if (a == "--runs" && i + 1 < argc)
      o.runs = std::stoi(argv[++i]);
    else if (a == "--mc" && i + 1 < argc)
      mc = std::stoi(argv[++i]);
    else if (a == "--threads" && i + 1 < argc)
      o.threads = std::stoi(argv[++i]);
    else if (a == "--no-gate-comparison")
      gate_comparison = false;
    else {
      std::cerr << "usage: bench_revisit [--out FILE] [--states N] [--runs N] [--mc N] "
                   "[--threads N] [--no-gate-comparison]\n";
      return 2;
    }
  }
  nlohmann::json result = {{"benchmark", "revisit"}, {"machine", bench::machine()}};

  // One state, one run (the README / CI size).
  StudyOptions small = o;
  small.states = 1;
  small.runs = 1;
  const double t_small = bench::now();
  auto s1 = run_study(small);
  if (!s1.ok()) {
    std::cerr << s1.status().message() << "\n";
    return 1;
  }
  const double small_seconds = bench::now() - t_small;

  // The full study.
  const double t_full = bench::now();
  auto full = run_study(o);
  if (!full.ok()) {
    std::cerr << full.status().message() << "\n";
    return 1;
  }
  const double full_seconds = bench::now() - t_full;
  std::printf(
      "Revisit study: %d states x %d runs, %zu executions, %.1f s (one state, one run: "
      "%.1f s)\n",
      o.states, o.runs, full->executions.size(), full_seconds, small_seconds);
  std::cout << planner::revisit_tables_markdown(*full);

  // Aggregates over every state and run.
  std::printf(
      "\nOver all states and runs: trace-sum ratio end/start  min / avg / max   (at the "
      "step backtracking ends)\n");
  for (Method m : {Method::kCovTspFixed, Method::kCovTsp, Method::kBacktrack, Method::kEuclidFixed,
                   Method::kRandomFixed}) {
    std::vector<double> a, b;
    for (const Execution& e : full->executions)
      if (e.method == m) a.push_back(e.ratio), b.push_back(e.ratio_at_backtrack_end);
    if (a.empty()) continue;
    auto mm = [](const std::vector<double>& v) {
      double lo = v[0], hi = v[0], s = 0;
      for (double x : v) lo = std::min(lo, x), hi = std::max(hi, x), s += x;
      return std::array<double, 3>{lo, s / static_cast<double>(v.size()), hi};
    };
    const auto A = mm(a), B = mm(b);
    std::printf("  %-22s %.3f / %.3f / %.3f   (%.3f / %.3f / %.3f)  n=%zu\n", to_string(m), A[0],
                A[1], A[2], B[0], B[1], B[2], a.size());
  }
  result["study"] = nlohmann::json::parse(planner::revisit_summary_json(*full, nullptr));
  result["study_timings"] = nlohmann::json::parse(planner::revisit_timings_json(*full, nullptr));
  result["study_seconds"] = full_seconds;
  result["one_state_one_run_seconds"] = small_seconds;

  // Consistency.
  if (mc >= 2) {
    ConsistencyOptions co;
    co.runs = mc;
    co.study = o;
    auto c = run_consistency(co);
    if (!c.ok()) {
      std::cerr << c.status().message() << "\n";
      return 1;
    }
    print_consistency("default filter", *c);
    result["consistency"] = consistency_json(*c);
    result["consistency"]["gate_associate"] = o.slam.gate_associate;
    if (gate_comparison) {
      ConsistencyOptions c4 = co;
      c4.study.slam.gate_associate = 4.0;
      auto g4 = run_consistency(c4);
      if (!g4.ok()) {
        std::cerr << g4.status().message() << "\n";
        return 1;
      }
      print_consistency("association gate NIS < 4 (the issue's value)", *g4);
      result["consistency_gate4"] = consistency_json(*g4);
    }
  }
  result["peak_rss_mib"] = bench::peak_rss_mib();
  if (!out_path.empty()) {
    std::ofstream(out_path) << result.dump(2) << "\n";
    std::printf("\nwrote %s\n", out_path.c_str());
  }
  return 0;
}
