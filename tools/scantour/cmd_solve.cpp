// scantour solve FILE [--method paper|ours|exact]: the tour layer on an instance file.

#include <chrono>
#include <iomanip>

#include "cli.hpp"
#include "scantour/io/instance_io.hpp"
#include "scantour/tour/solvers.hpp"

namespace scantour::cli {
namespace {

struct SolveOptions {
  std::string file;
  std::string method = "ours";
  std::uint64_t seed = 1;
  double time_limit = 10.0;
};

int run(const SolveOptions& o, const GlobalOptions& g) {
  auto inst = io::read_instance(o.file);
  if (!inst.ok()) {
    report_error(g, inst.status());
    return kExitError;
  }
  tour::MatrixOracle oracle(inst->cost, inst->positions);
  tour::CoverageProblem p{inst->visibility, &oracle};
  const auto t0 = std::chrono::steady_clock::now();
  const auto stop = StopCondition::after_seconds(o.time_limit);
  tour::Tour t;
  if (o.method == "paper") {
    t = tour::solve_paper(p);
  } else if (o.method == "ours") {
    t = tour::improve(p, tour::solve_paper(p), {o.seed, 64}, stop);
  } else if (p.num_nodes() <= 18) {
    t = tour::exact_dp(p);
  } else {
    // Exhaustive search with branch and bound, from our tour as the first bound.
    t = tour::exhaustive(p, {}, stop);
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<int> ids = {inst->file_ids[0]};
  for (int v : t.nodes) ids.push_back(inst->file_ids[static_cast<std::size_t>(v)]);
  if (g.json) {
    std::cout << nlohmann::json{{"file", o.file},
                                {"name", inst->name},
                                {"kind", inst->kind},
                                {"method", o.method},
                                {"status", tour::to_string(t.status)},
                                {"cost", t.feasible() ? nlohmann::json(t.cost) : nlohmann::json()},
                                {"tour", ids},
                                {"stops", t.nodes.size()},
                                {"seconds", secs},
                                {"seed", o.seed},
                                {"unobserved", t.unobserved.size()},
                                {"message", t.message}}
                     .dump(2)
              << "\n";
  } else if (!g.quiet) {
    std::cout << inst->name << " (" << inst->kind << ", " << p.num_nodes() + 1 << " nodes, "
              << p.visibility.num_pois() << " POIs), " << o.method << ": "
              << tour::to_string(t.status);
    if (t.feasible()) std::cout << ", cost " << std::setprecision(10) << t.cost;
    std::cout << ", " << t.nodes.size() << " stops, " << std::fixed << std::setprecision(3) << secs
              << " s\ntour:";
    for (int id : ids) std::cout << " " << id;
    std::cout << " " << ids.front() << "\n";
    if (!t.message.empty()) std::cout << "note: " << t.message << "\n";
  }
  if (!t.feasible()) {
    std::cerr << "scantour: error: " << o.file << ": no tour: " << t.message << "\n";
    return kExitError;
  }
  return t.unobserved.empty() ? kExitOk : kExitPartial;
}

}  // namespace

Runner add_solve(CLI::App& app, const GlobalOptions& g) {
  auto o = std::make_shared<SolveOptions>();
  app.add_option("file", o->file, "Coverage JSON, TSPLIB (.tsp/.atsp) or GTSP-LIB (.gtsp) file")
      ->required();
  app.add_option("--method", o->method, "paper (Gehrung et al.), ours (default), exact")
      ->check(CLI::IsMember({"paper", "ours", "exact"}));
  app.add_option("--seed", o->seed, "Seed of our local search");
  app.add_option("--time-limit", o->time_limit, "Seconds the search may take")
      ->check(CLI::Range(0.001, 86400.0));
  return [o, &g] { return run(*o, g); };
}

}  // namespace scantour::cli
