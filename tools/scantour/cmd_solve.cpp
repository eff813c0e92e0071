// scantour solve FILE [--method paper|ours|exact]: the tour layer on an instance file.

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iomanip>
#include <memory>
#include <sstream>

#include "cli.hpp"
#include "scantour/io/instance_io.hpp"
#include "scantour/tour/coordinate_oracle.hpp"
#include "scantour/tour/search.hpp"
#include "scantour/tour/solvers.hpp"

namespace scantour::cli {
namespace {

struct SolveOptions {
  std::string file;
  std::string method = "ours";
  std::uint64_t seed = 1;
  double time_limit = 10.0;
  std::size_t iterations = 0;
  bool no_bound = false;
};

/// Seconds since this process started (loading its shared libraries included), from
/// /proc/self/stat; 0 where that cannot be read.
double process_age() {
  std::ifstream stat("/proc/self/stat"), up("/proc/uptime");
  std::string s;
  std::getline(stat, s);
  double uptime = 0.0;
  up >> uptime;
  const auto close = s.rfind(')');
  if (close == std::string::npos || !(uptime > 0.0)) return 0.0;
  std::istringstream rest(s.substr(close + 2));
  std::string field;
  // Field 22 (starttime, in clock ticks since boot); the fields after ')' start at 3.
  for (int k = 3; k <= 22 && rest >> field; ++k) {
    if (k == 22) {
      const double started = std::stod(field) / static_cast<double>(sysconf(_SC_CLK_TCK));
      return std::clamp(uptime - started, 0.0, 60.0);
    }
  }
  return 0.0;
}

/// The instance with nodes 0 and s swapped (a GTSP's start moved to another node of its
/// cluster): costs, positions and file ids; the visibility rows are unchanged, since neither
/// observes anything.
void swap_start(io::MatrixInstance& in, int s) {
  const auto S = static_cast<std::size_t>(s);
  std::swap(in.cost[0], in.cost[S]);
  for (auto& row : in.cost) std::swap(row[0], row[S]);
  if (!in.positions.empty()) std::swap(in.positions[0], in.positions[S]);
  std::swap(in.file_ids[0], in.file_ids[S]);
  for (int& c : in.start_choices) c = c == 0 ? s : c == s ? 0 : c;
}

/// GTSP: the tour keeps node 0 for the start's cluster, but another node of that cluster may
/// serve better. The best other node at its cheapest place in the tour, if that is cheaper:
/// returns it and the tour (in the present numbering, node 0 taken out), or -1.
int better_start(const io::MatrixInstance& in, const std::vector<int>& tour,
                 std::vector<int>& rotated) {
  if (tour.empty()) return -1;
  const auto& c = in.cost;
  std::vector<int> cyc = tour;  // the cycle without node 0
  const double gap =
      c[static_cast<std::size_t>(tour.back())][static_cast<std::size_t>(tour.front())] -
      c[static_cast<std::size_t>(tour.back())][0] - c[0][static_cast<std::size_t>(tour.front())];
  double best = -1e-9;
  int pick = -1;
  std::size_t place = 0;
  for (int alt : in.start_choices) {
    if (alt == 0) continue;
    const auto a = static_cast<std::size_t>(alt);
    for (std::size_t i = 0; i < cyc.size(); ++i) {
      const auto u = static_cast<std::size_t>(cyc[i]),
                 v = static_cast<std::size_t>(cyc[(i + 1) % cyc.size()]);
      const double d = gap + c[u][a] + c[a][v] - (cyc.size() > 1 ? c[u][v] : 0.0);
      if (d < best) {
        best = d;
        pick = alt;
        place = i;
      }
    }
  }
  if (pick < 0) return -1;
  // The cycle from the node after the new start: alt, cyc[place + 1], ..., cyc[place].
  rotated.clear();
  for (std::size_t k = 1; k <= cyc.size(); ++k) rotated.push_back(cyc[(place + k) % cyc.size()]);
  return pick;
}

int run(const SolveOptions& o, const GlobalOptions& g) {
  // The limit covers the whole command, starting the process and reading the file included;
  // a little is kept back for writing the answer.
  const auto t0 = std::chrono::steady_clock::now();
  const double margin = 0.02 + 0.005 * o.time_limit;
  const auto stop = StopCondition::after_seconds(
      std::max(0.2 * o.time_limit, o.time_limit - process_age() - margin));
  // A TSP with coordinates is read without its matrix for our search: its costs are computed
  // from the points (O(n) memory; 13,509 cities as a dense matrix would be 1.46 GB). The exact
  // and the paper's methods, which ask for the lower bounds of many node pairs (rows of the
  // metric closure, O(n^2) each), keep the matrix, whose rows are the cheapest to build.
  io::InstanceReadOptions ro;
  ro.coordinate_matrix = o.method != "ours";
  auto inst = io::read_instance(o.file, ro);
  if (!inst.ok()) return fail(g, inst.status());
  std::unique_ptr<tour::ArcOracle> oracle;
  if (inst->cost.empty())
    oracle =
        std::make_unique<tour::CoordinateOracle>(inst->coordinates, *inst->metric, inst->positions);
  else
    oracle = std::make_unique<tour::MatrixOracle>(inst->cost, inst->positions);
  tour::CoverageProblem p{inst->visibility, oracle.get()};
  if (inst->kind == "gtsp") p.start_alternatives = inst->start_choices;
  tour::Tour t;
  if (o.method == "paper") {
    t = tour::solve_paper(p);
    if (!o.no_bound && t.feasible()) {
      tour::CoverageProblem seen = tour::observed_only(p, t.nodes);
      const auto lb = tour::lower_bound(seen, t.cost, stop);
      t.bound = lb.value;
      t.bound_method = lb.method;
    }
  } else if (o.method == "ours") {
    tour::SearchOptions so;
    so.seed = o.seed;
    so.iterations = o.iterations;
    so.bound = !o.no_bound;
    so.lin_kernighan = true;  // plain symmetric TSPs: chained Lin-Kernighan
    // 2,000 rounds a node unless the limit comes first (100 kicks a node for the chained
    // Lin-Kernighan, whose rounds cost more); small instances are proved by the exact DP below
    // (well under a second) after a short search.
    const bool small = p.num_nodes() <= 16;
    const std::size_t per_node = tour::uses_lin_kernighan(p, so) ? 100 : 2000;
    if (!so.iterations) so.iterations = small ? 200 : per_node * (p.num_nodes() + 1);
    if (inst->kind == "gtsp" && inst->start_choices.size() > 1) {
      // Another node of the start's cluster may start a cheaper tour: search, move the start
      // where that pays, search on from there (most of the time goes to the first search).
      t = tour::search(p, so, stop.sub(0.8 * stop.remaining_seconds().value_or(0.0)));
      for (int round = 0; round < 8 && t.feasible() && !stop.expired(); ++round) {
        std::vector<int> rotated;
        const int s = better_start(*inst, t.nodes, rotated);
        if (s < 0) break;
        swap_start(*inst, s);
        for (int& v : rotated) v = v == s ? 0 : v;
        oracle = std::make_unique<tour::MatrixOracle>(inst->cost, inst->positions);
        p = tour::CoverageProblem{inst->visibility, oracle.get(), inst->start_choices};
        tour::Tour from;
        from.nodes = rotated;
        const double left = stop.remaining_seconds().value_or(0.0);
        const tour::Tour next = tour::search(p, so, stop.sub(round < 7 ? 0.5 * left : left), &from);
        if (!next.feasible() || next.cost > t.cost - 1e-9) break;
        t = next;
      }
    } else {
      t = tour::search(p, so, stop);
    }
    if (t.feasible() && t.status != tour::TourStatus::kOptimal && small) {
      const tour::Tour dp = tour::exact_dp(p);
      if (dp.status == tour::TourStatus::kOptimal && dp.cost <= t.cost + 1e-9) {
        const double bound = dp.cost;
        t = dp;
        t.bound = bound;
        t.bound_method = "exact";
      }
    }
  } else if (p.num_nodes() <= 18) {
    t = tour::exact_dp(p);
    if (t.feasible()) {
      t.bound = t.cost;
      t.bound_method = "exact";
    }
  } else {
    // Exhaustive search with branch and bound.
    t = tour::exhaustive(p, {}, stop);
    if (t.status == tour::TourStatus::kOptimal) {
      t.bound = t.cost;
      t.bound_method = "exact";
    }
  }
  // A bound above the cost is a bug in it, reported instead of the result.
  if (const Status st = tour::bound_status(t); !st.ok()) return fail(g, st);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<int> ids = {inst->file_ids[0]};
  for (int v : t.nodes) ids.push_back(inst->file_ids[static_cast<std::size_t>(v)]);
  const bool has_bound = t.feasible() && !t.bound_method.empty() && t.bound_method != "none";
  const Status no_tour =
      t.feasible() ? Status::Ok() : Status::Invalid(o.file + ": no tour: " + t.message);
  if (g.json) {
    using nlohmann::json;
    json j{{"file", o.file},
           {"name", inst->name},
           {"kind", inst->kind},
           {"method", o.method},
           {"status", tour::to_string(t.status)},
           {"complete", t.complete()},
           {"cost", t.feasible() ? json(t.cost) : json()},
           {"bound", has_bound ? json(t.bound) : json()},
           {"gap", has_bound ? json(t.gap()) : json()},
           {"bound_method", has_bound ? json(t.bound_method) : json()},
           {"tour", ids},
           {"stops", t.nodes.size()},
           {"iterations", t.iterations},
           {"seconds", secs},
           {"time_limit", o.time_limit},
           {"seed", o.seed},
           {"unobserved", t.unobserved.size()},
           {"message", t.message}};
    if (!no_tour.ok()) j["error"] = error_json(no_tour);
    std::cout << json_text(j, 2) << "\n";
  } else if (!g.quiet) {
    std::cout << inst->name << " (" << inst->kind << ", " << p.num_nodes() + 1 << " nodes, "
              << p.visibility.num_pois() << " POIs), " << o.method << ": "
              << tour::to_string(t.status);
    if (t.feasible()) std::cout << ", cost " << std::setprecision(10) << t.cost;
    if (has_bound)
      std::cout << ", bound " << std::setprecision(10) << t.bound << " (" << t.bound_method
                << ", gap " << std::fixed << std::setprecision(2) << 100.0 * t.gap() << "%)";
    std::cout << ", " << count_text(t.nodes.size(), "stop") << ", " << std::fixed
              << std::setprecision(3) << secs << " s\ntour:";
    for (int id : ids) std::cout << " " << id;
    std::cout << " " << ids.front() << "\n";
    if (!t.message.empty()) std::cout << "note: " << t.message << "\n";
  }
  if (!no_tour.ok()) {
    error_line(no_tour);  // under --json the result above holds it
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
  app.add_option("--seed", o->seed, "Seed of our search");
  app.add_option("--time-limit", o->time_limit,
                 "Seconds the whole command may take (reading the file included); default 10")
      ->check(finite_range(0.001, 86400.0));
  app.add_option("--iterations", o->iterations,
                 "Ours: ruin-and-recreate rounds (0: 2,000 a node); the result depends only on "
                 "the seed and the rounds unless the time limit comes first");
  app.add_flag("--no-bound", o->no_bound, "Skip the lower bound");
  return [o, &g] { return run(*o, g); };
}

}  // namespace scantour::cli
