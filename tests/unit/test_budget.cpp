// Time and memory budgets: `solve --time-limit` holds for the exact method on large instances,
// `plan`'s time limit holds for the whole plan, and a grid too large for memory is refused.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "scantour/io/plan_files.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/planner/map_job.hpp"
#include "scantour/planner/planner.hpp"
#include "test_helpers.hpp"

namespace scantour {
namespace {

std::string ds(const std::string& f) {
  return std::string(SCANTOUR_SOURCE_DIR) + "/datasets/" + f;
}

/// Seconds of wall time a run of the command takes, and its exit code.
std::pair<double, int> timed(const std::string& args, const test::TempDir& tmp) {
  const auto t0 = std::chrono::steady_clock::now();
  const test::Run r = test::run_cli(args, tmp);
  return {std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), r.code};
}

TEST(Budget, SolveExactStopsAtItsTimeLimitOnLargeInstances) {
  test::TempDir tmp;
  // 2,000 random cities (a fixed linear congruential sequence), as TSPLIB.
  std::string tsp =
      "NAME: rand2000\nTYPE: TSP\nDIMENSION: 2000\nEDGE_WEIGHT_TYPE: EUC_2D\n"
      "NODE_COORD_SECTION\n";
  std::uint64_t x = 12345;
  auto next = [&] {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(x >> 11) / 9007199254740992.0 * 10000.0;
  };
  char line[96];
  for (int i = 1; i <= 2000; ++i) {
    const double a = next(), b = next();
    std::snprintf(line, sizeof line, "%d %.3f %.3f\n", i, a, b);
    tsp += line;
  }
  test::write_bytes(tmp.file("rand2000.tsp"), tsp + "EOF\n");
  const std::string bench = std::string(SCANTOUR_SOURCE_DIR) + "/benchmarks/instances/tsplib/";
  // Before: 2.3 s (pcb442), 15.9 s (pr1002) and 5.2 s (2,000 cities) for a limit of 1 s.
  for (const std::string& f :
       {bench + "pcb442.tsp", bench + "pr1002.tsp", tmp.file("rand2000.tsp")}) {
    const auto [secs, code] = timed("--json solve " + f + " --method exact --time-limit 1", tmp);
    // The command's own clock (from reading the file on) within 1.3 s; the wall clock with some
    // room for a loaded machine (the tests run two at a time) and for the sanitizers.
    EXPECT_LT(secs, 3.0 * test::kSlowdown) << f << " (exit " << code << ")";
    const std::string out = test::read_bytes(tmp.file("stdout.txt"));
    if (code == 0) {
      const auto j = nlohmann::json::parse(out);
      EXPECT_LT(j["seconds"].get<double>(), 1.3) << f;
    }
  }
}

TEST(Budget, PlanTimeLimitEndsTheMapStageAndSaysWhere) {
  auto sc = io::read_scenario(ds("nine-rooms.scenario.yaml"));
  ASSERT_TRUE(sc.ok());
  PlannerOptions po;
  po.time_limit = 1e-3;  // spent while the scan is read
  Planner planner(*sc, po);
  const auto t0 = std::chrono::steady_clock::now();
  auto plan = planner.plan(ds("nine-rooms.ply"));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
  ASSERT_FALSE(plan.ok());
  // Refused before the scan is read: the limit cannot hold the map stage's estimate.
  EXPECT_EQ(planner.out_of_time(), "load");
  EXPECT_NE(plan.status().message().find("time limit"), std::string::npos);
  EXPECT_NE(plan.status().message().find("nine-rooms.ply"), std::string::npos);
  // A generous limit changes nothing.
  PlannerOptions wide;
  wide.time_limit = 3600;
  Planner a(*sc, wide), b(*sc, PlannerOptions{});
  auto pa = a.plan(ds("nine-rooms.ply"));
  auto pb = b.plan(ds("nine-rooms.ply"));
  ASSERT_TRUE(pa.ok() && pb.ok());
  EXPECT_TRUE(pa->time_limit_hit.empty());
  EXPECT_EQ(io::plan_json(*pa, *a.job()), io::plan_json(*pb, *b.job()));
}

TEST(Budget, PlanCommandOutOfTimeInTheMapStageExitsPartial) {
  test::TempDir tmp;
  // 0.01 s: under the map stage's estimate (0.04 s for the 1.9 MB scan): refused at once.
  const test::Run r = test::run_cli("plan " + ds("nine-rooms.ply") + " --scenario " +
                                        ds("nine-rooms.scenario.yaml") + " -o " + tmp.file("o") +
                                        " --time-limit 0.01",
                                    tmp);
  EXPECT_EQ(r.code, 3) << r.err;
  // The limit is the command's: it may already have passed while the scenario was read.
  EXPECT_TRUE(r.err.find("the map stage (load, octree, navigability) needs about") !=
                  std::string::npos ||
              r.err.find("ran out while the inputs were read") != std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp.file("o/plan.json")));
}

/// The contradictions a plan.json must not hold (issue 28, item 8), for one run: `where` names
/// it. Each (cost, bound, gap) the file writes, at the top level and in `stop_and_go`, has
/// bound <= cost and gap = (cost - bound) / cost; the tour's status optimal has bound == cost
/// and gap 0 (the tour's: stop_and_go's in a drive-by plan, whose own cost has no bound); a
/// time limit that cut the tour stage short leaves the status budget_spent.
void expect_consistent(const nlohmann::json& j, const std::string& where) {
  SCOPED_TRACE(where);
  const std::string status = j["tour_status"];
  const bool has_tour = !j["legs"].empty();
  auto triple = [&](const nlohmann::json& o, const std::string& name) {
    if (!o.is_object() || !o.contains("bound") || !o["bound"].is_number()) return false;
    const double cost = o["cost"].get<double>(), bound = o["bound"].get<double>(),
                 gap = o["gap"].get<double>();
    EXPECT_TRUE(std::isfinite(cost) && std::isfinite(bound) && std::isfinite(gap)) << name;
    EXPECT_LE(bound, cost * (1 + 1e-9)) << name << ": cost " << cost << " below the bound";
    if (cost > 0) {
      EXPECT_NEAR(gap, (cost - bound) / cost, 1e-9) << name << ": cost " << cost;
    }
    if (status == "optimal") {
      EXPECT_EQ(gap, 0.0) << name << ": optimal with a gap";
      EXPECT_NEAR(bound, cost, 1e-9 * cost) << name << ": optimal with bound != cost";
    }
    return true;
  };
  if (has_tour) {
    const bool top = triple(j, "plan");
    const bool sg = j.contains("stop_and_go") && triple(j["stop_and_go"], "stop_and_go");
    EXPECT_TRUE(top || sg) << "no bound written for the tour";
  }
  if (j.contains("time_limit_hit") && j["time_limit_hit"] == "tour") {
    EXPECT_EQ(status, "budget_spent") << "the time limit cut the tour stage short";
  }
}

/// The tour's own cost: the stop-and-go tour's in a drive-by plan.
double tour_cost(const nlohmann::json& j) {
  return j.contains("stop_and_go") && j["stop_and_go"].contains("cost")
             ? j["stop_and_go"]["cost"].get<double>()
             : j["cost"].get<double>();
}

TEST(Budget, ShortLimitsInBothModesGivePlansThatNeverContradictThemselves) {
  test::TempDir tmp;
  int plans = 0, cut = 0;
  for (const std::string scene : {"cross-room", "nine-rooms"})
    for (const std::string mode : {"stops", "drive"}) {
      const std::string base = "plan " + ds(scene + ".pcd") + " --scenario " +
                               ds(scene + ".scenario.yaml") + " --observe " + mode;
      // Without a limit both scenes' tours are proved optimal; a proof under a limit must find
      // that optimum (on the same candidates), never a longer tour.
      const std::string whole = tmp.file(scene + "-" + mode);
      ASSERT_EQ(test::run_cli(base + " -o " + whole, tmp).code, 0);
      const auto w = nlohmann::json::parse(test::read_bytes(whole + "/plan.json"));
      ASSERT_EQ(w["tour_status"], "optimal");
      expect_consistent(w, base);
      for (const char* limit : {"0.1", "0.2", "0.3", "0.45", "0.6", "0.8", "1.1", "1.5"}) {
        const std::string out = whole + "-" + limit;
        const std::string args = base + " --time-limit " + limit + " -o " + out;
        const test::Run r = test::run_cli(args, tmp);
        // 3 without a plan: the limit ran out in the map stage.
        ASSERT_TRUE(r.code == 0 || r.code == 3) << args << "\n" << r.err;
        if (!std::filesystem::exists(out + "/plan.json")) continue;
        ++plans;
        const auto j = nlohmann::json::parse(test::read_bytes(out + "/plan.json"));
        cut += j.contains("time_limit_hit") ? 1 : 0;
        expect_consistent(j, args);
        if (j["tour_status"] == "optimal" &&
            j.value("pass_by_candidates", 0) == w.value("pass_by_candidates", 0)) {
          EXPECT_NEAR(tour_cost(j), tour_cost(w), 1e-9 * tour_cost(w))
              << args << ": a proof under the limit proved another tour optimal";
        }
      }
    }
  // The sweep reaches the tour stage and cuts some plans short (how many depends on the
  // machine's load: the short limits end in the map stage when it is busy, or before it, since
  // the limit counts from the process's start).
  EXPECT_GE(plans, 4);
  EXPECT_GE(cut, 1);
}

TEST(Budget, AGridBeyondTheMemoryBudgetIsRefusedBeforeTheWork) {
  auto sc = io::read_scenario(ds("nine-rooms.scenario.yaml"));
  ASSERT_TRUE(sc.ok());
  planner::MapJobOptions mo;
  mo.max_grid_cells = 10000;  // the 45 m rooms at 0.1 m take 204,000
  const auto t0 = std::chrono::steady_clock::now();
  auto job = planner::run_map_job(ds("nine-rooms.ply"), *sc, mo);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);
  ASSERT_FALSE(job.ok());
  const std::string m = job.status().message();
  EXPECT_NE(m.find("nine-rooms.ply"), std::string::npos) << m;
  EXPECT_NE(m.find("M cells"), std::string::npos) << m;
  EXPECT_NE(m.find("use a resolution of at least"), std::string::npos) << m;
}

TEST(Budget, ALimitTooShortForTheMapStageFailsAtOnceNamingTheTimeItNeeds) {
  auto sc = io::read_scenario(ds("nine-rooms.scenario.yaml"));
  ASSERT_TRUE(sc.ok());
  // A scan file of 2 GB (sparse: nothing in it is read): its map stage needs some 40 s.
  test::TempDir tmp;
  const std::string big = tmp.file("big.ply");
  test::write_bytes(big, "ply\n");
  std::filesystem::resize_file(big, 2'000'000'000);
  PlannerOptions o;
  o.time_limit = 1.0;
  {
    Planner planner(*sc, o);
    const auto t0 = std::chrono::steady_clock::now();
    auto plan = planner.plan(big);
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.5);
    ASSERT_FALSE(plan.ok());
    EXPECT_EQ(plan.status().code(), StatusCode::kBudgetSpent) << plan.status().message();
    const std::string m = plan.status().message();
    EXPECT_NE(m.find("map stage"), std::string::npos) << m;
    EXPECT_NE(m.find("needs about"), std::string::npos) << m;
  }
  // Three million points in memory (the nine rooms' extent): the octree and navigability
  // steps need about 0.6 s, more than a limit of 0.1 s leaves; refused before the octree.
  cloud::PointCloud c;
  c.source = "random cloud";
  std::uint64_t x = 7;
  auto next = [&] {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<float>(static_cast<double>(x >> 11) / 9007199254740992.0);
  };
  for (int k = 0; k < 3'000'000; ++k) c.points.emplace_back(45 * next(), 45 * next(), 3 * next());
  c.bounds.min = Vec3d(0, 0, 0);
  c.bounds.max = Vec3d(45, 45, 3);
  o.time_limit = 0.1;
  Planner planner(*sc, o);
  const auto t0 = std::chrono::steady_clock::now();
  auto plan = planner.plan(std::move(c));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
            0.1 * 1.1 + 0.5);
  ASSERT_FALSE(plan.ok());
  EXPECT_EQ(plan.status().code(), StatusCode::kBudgetSpent) << plan.status().message();
  const std::string m = plan.status().message();
  EXPECT_NE(m.find("octree and navigability steps need about"), std::string::npos) << m;
  EXPECT_EQ(planner.out_of_time(), "octree");
}

TEST(Budget, AProofOverItsEstimatedBudgetIsSkippedWithAReason) {
  auto sc = io::read_scenario(ds("nine-rooms.scenario.yaml"));
  ASSERT_TRUE(sc.ok());
  // One round of the search leaves a tour for the proof to settle.
  PlannerOptions o;
  o.search_iterations = 1;
  Planner with(*sc, o);
  auto a = with.plan(ds("nine-rooms.ply"));
  ASSERT_TRUE(a.ok()) << a.status().message();
  ASSERT_TRUE(a->proof.ran) << "the proof must apply here for the test to mean anything";
  EXPECT_TRUE(a->proof.skipped.empty()) << a->proof.skipped;
  // A budget no arc fits in: the proof is not started, and the plan says why.
  o.prove_seconds = 1e-9;
  Planner without(*sc, o);
  auto b = without.plan(ds("nine-rooms.ply"));
  ASSERT_TRUE(b.ok()) << b.status().message();
  EXPECT_FALSE(b->proof.ran);
  EXPECT_NE(b->proof.skipped.find("estimated"), std::string::npos) << b->proof.skipped;
  EXPECT_NE(b->proof.skipped.find("over its budget"), std::string::npos) << b->proof.skipped;
  EXPECT_EQ(b->seconds.proof, 0.0);
}

TEST(Budget, ATightLimitStillGivesACompleteCoveringTour) {
  // A 3 x 3-block district with 400 POIs: some 60 stops. Before, a limit that cut the planning
  // of the legs short gave 0 stops and every POI "time_limit"; now the first tour is returned
  // with the legs not planned yet estimated.
  test::TempDir tmp;
  ASSERT_EQ(
      test::run_cli("dataset district --blocks 3 --pois 400 --seed 3 -o " + tmp.file("d"), tmp)
          .code,
      0);
  auto sc = io::read_scenario(tmp.file("d/district.scenario.yaml"));
  ASSERT_TRUE(sc.ok()) << sc.status().message();
  PlannerOptions po;
  const std::size_t pois = sc->pois.size();
  std::size_t unplanned = 0;
  // From the tour stage on (the map and visibility stages are done): a tenth of a second to
  // plan the legs of the first tour, and more than a second.
  for (const double limit : {0.1, 1.2}) {
    SCOPED_TRACE("time limit " + std::to_string(limit));
    auto run = planner::run_map_job(tmp.file("d/district.ply"), *sc, po.map_job_options());
    ASSERT_TRUE(run.ok()) << run.status().message();
    planner::MapJob job = std::move(*run);
    ASSERT_TRUE(planner::run_visibility(job, po.map_job_options()).ok());
    po.time_limit = limit;
    Planner planner(*sc, po);
    const auto t0 = std::chrono::steady_clock::now();
    auto plan = planner.plan(std::move(job));  // checks the plan's consistency too
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_TRUE(plan.ok()) << plan.status().message();
    EXPECT_LT(secs, limit * 1.1 + 0.5 * test::kSlowdown);
    ASSERT_FALSE(plan->stops.empty()) << "no tour within the limit";
    // Every POI a viewpoint sees (and the car reaches) is observed by a stop: none is left for
    // the time limit.
    std::size_t observed = 0;
    for (const auto& s : plan->stops) observed += s.observes.size();
    EXPECT_GT(observed, 300u);
    EXPECT_EQ(observed + plan->unobserved.size(), pois);
    for (const auto& u : plan->unobserved)
      EXPECT_NE(u.reason, UnobservedReason::kTimeLimit) << u.id << ": " << u.message;
    // Legs the limit left unplanned are marked, straight lines, and make the plan partial.
    ASSERT_EQ(plan->legs.size(), plan->stops.size() + 1);
    unplanned += plan->unplanned_legs();
    if (plan->unplanned_legs() > 0) {
      EXPECT_FALSE(plan->complete());
      EXPECT_EQ(plan->tour_status, tour::TourStatus::kBudgetSpent);
      for (const auto& l : plan->legs)
        if (!l.planned) {
          EXPECT_GT(l.last_pose, l.first_pose);
          EXPECT_TRUE(std::isfinite(l.cost) && l.cost >= 0.0);
        }
    }
  }
  // The tenth of a second plans some legs, not all: the test means something.
  EXPECT_GT(unplanned, 0u);
}

}  // namespace
}  // namespace scantour
