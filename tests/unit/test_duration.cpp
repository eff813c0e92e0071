// The duration model (core/duration.hpp), the scenario's `time:` key, the search's time cost
// (tour::TimeCost in tour::PlannerOracle) and plan.json's durations (issue 25, item 1).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <numeric>
#include <string>
#include <vector>

#include "scantour/core/duration.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/tour/arc_cache.hpp"
#include "scantour/tour/problem.hpp"
#include "scantour/tour/search.hpp"
#include "scantour/tour/solvers.hpp"
#include "test_helpers.hpp"

namespace scantour {
namespace {

TEST(Duration, PathMotionCountsChordsByGearAndTheGearChanges) {
  // 3 m forward, 4 m reverse (a 3-4-5 diagonal), 2 m forward: two gear changes.
  const std::vector<PathPose> path = {{0, 0, 0, true},  // the first pose's gear means nothing
                                      {3, 0, 0, false},
                                      {3, 4, 0, true},
                                      {0, 0, 0, true},
                                      {0, 2, 0, false}};
  const PathMotion m = measure_path(path);
  EXPECT_DOUBLE_EQ(m.forward, 5.0);
  EXPECT_DOUBLE_EQ(m.reverse, 9.0);
  EXPECT_EQ(m.gear_changes, 2);
  DurationModel d;
  d.survey_speed = 2.0;
  d.transit_speed = 7.0;
  d.gear_change_seconds = 10.0;
  EXPECT_DOUBLE_EQ(d.drive_seconds(m, true), 14.0 / 2.0 + 20.0);
  EXPECT_DOUBLE_EQ(d.drive_seconds(path, false), 14.0 / 7.0 + 20.0);
  EXPECT_DOUBLE_EQ(d.lower_bound_seconds(14.0), 2.0);
  EXPECT_EQ(measure_path(std::vector<PathPose>{}).gear_changes, 0);
}

TEST(Duration, ModelTakesItsDefaultsFromTheVehicle) {
  Scenario s;
  s.vehicle.speed = 2.5;
  DurationModel d = DurationModel::from(s);
  EXPECT_DOUBLE_EQ(d.survey_speed, 2.5);
  EXPECT_DOUBLE_EQ(d.transit_speed, 2.5);
  s.time.survey_speed = 1.5;
  EXPECT_DOUBLE_EQ(DurationModel::from(s).transit_speed, 1.5);
  s.time.transit_speed = 9.0;
  s.time.stop_seconds = 30.0;
  s.time.shift_overhead_seconds = 600.0;
  d = DurationModel::from(s);
  EXPECT_DOUBLE_EQ(d.survey_speed, 1.5);
  EXPECT_DOUBLE_EQ(d.transit_speed, 9.0);
  EXPECT_DOUBLE_EQ(d.max_speed(), 9.0);
  EXPECT_DOUBLE_EQ(d.stop_seconds, 30.0);
  EXPECT_DOUBLE_EQ(d.shift_overhead_seconds, 600.0);
}

std::string scenario_with(const std::string& time) {
  return "start: {x: 0, y: 0}\npois:\n  - {id: A, x: 1, y: 1, z: 0}\n" + time;
}

TEST(Duration, TimeKeysAreReadAndBadValuesNamed) {
  auto ok = io::parse_scenario(
      scenario_with("time: {survey_speed: 2, transit_speed: 8, stop_seconds: 45, "
                    "gear_change_seconds: 4, shift_overhead_seconds: 900}\n"),
      "s.yaml");
  ASSERT_TRUE(ok.ok()) << ok.status().message();
  EXPECT_DOUBLE_EQ(*ok->time.survey_speed, 2.0);
  EXPECT_DOUBLE_EQ(*ok->time.transit_speed, 8.0);
  EXPECT_DOUBLE_EQ(ok->time.stop_seconds, 45.0);
  EXPECT_DOUBLE_EQ(ok->time.gear_change_seconds, 4.0);
  EXPECT_DOUBLE_EQ(ok->time.shift_overhead_seconds, 900.0);
  // Written and read back the same (plan --artefacts keeps a scenario, tiles write theirs).
  auto back = io::parse_scenario(io::format_scenario(*ok), "back.yaml");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_DOUBLE_EQ(*back->time.transit_speed, 8.0);
  EXPECT_DOUBLE_EQ(back->time.shift_overhead_seconds, 900.0);
  EXPECT_FALSE(io::parse_scenario(scenario_with(""), "d.yaml")->time.survey_speed.has_value());

  const std::vector<std::pair<std::string, std::string>> bad = {
      {"time: {survey_speed: 0}", "time.survey_speed"},
      {"time: {transit_speed: -1}", "time.transit_speed"},
      {"time: {transit_speed: .nan}", "time.transit_speed"},
      {"time: {survey_speed: .inf}", "time.survey_speed"},
      {"time: {survey_speed: 1000}", "time.survey_speed"},
      {"time: {stop_seconds: -5}", "time.stop_seconds"},
      {"time: {gear_change_seconds: .inf}", "time.gear_change_seconds"},
      {"time: {shift_overhead_seconds: -0.1}", "time.shift_overhead_seconds"},
      {"time: {stop_seconds: '5'}", "time.stop_seconds"},
      {"time: {speed: 3}", "time.speed"},
      {"time: 5", "time"},
  };
  for (const auto& [text, key] : bad) {
    const auto r = io::parse_scenario(scenario_with(text + "\n"), "s.yaml");
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_NE(r.status().message().find(key), std::string::npos)
        << text << ": " << r.status().message();
  }
}

/// Straight arcs with a reverse stretch and penalties, so that cost, length and gear changes
/// differ.
class PenalisedPlanner final : public ArcPlanner {
 public:
  ArcResult plan(const ArcQuery& q, const StopCondition&) const override {
    ArcResult r;
    r.status = ArcStatus::kFound;
    const Vec2d a(q.from.x, q.from.y);
    const Vec2d m = 0.5 * (a + q.to);
    r.path = {{a.x(), a.y(), 0, false}, {m.x(), m.y(), 0, false}, {q.to.x(), q.to.y(), 0, true}};
    r.length = (q.to - a).norm();
    r.cost = 1.5 * r.length + 3.0;
    r.gear_changes = 1;
    r.arrival = {q.to.x(), q.to.y(), 0.0};
    return r;
  }
  std::string name() const override { return "penalised"; }
};

TEST(Duration, TimeCostIsTheArcsSecondsAndItsBoundsStayBelowIt) {
  const std::vector<Vec2d> nodes = {{0, 0}, {10, 0}, {10, 7}, {-4, 3}};
  auto cache = std::make_shared<tour::ArcCache>(std::make_shared<PenalisedPlanner>(), nodes);
  tour::PlannerOracle o(cache, 0.0, 10.0);
  const tour::Arc metres = o.arc(0, 0.0, 1);
  EXPECT_DOUBLE_EQ(metres.cost, 18.0);
  EXPECT_TRUE(o.straight_line_bound());

  DurationModel d;
  d.survey_speed = 2.0;
  d.transit_speed = 4.0;
  d.stop_seconds = 30.0;
  d.gear_change_seconds = 5.0;
  o.set_time_cost(tour::TimeCost{d, false});
  EXPECT_FALSE(o.straight_line_bound()) << "4 m/s: a metre takes less than a second";
  // Into a stop: 18 m at 4 m/s, one gear change, the scan; back to the start: no scan.
  EXPECT_DOUBLE_EQ(o.arc(0, 0.0, 1).cost, 18.0 / 4.0 + 5.0 + 30.0);
  EXPECT_DOUBLE_EQ(o.arc(1, 0.0, 0).cost, 18.0 / 4.0 + 5.0);
  EXPECT_DOUBLE_EQ(o.arc(0, 0.0, 1).length, 10.0);
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) {
      if (a == b) continue;
      const double c = o.arc(a, 0.0, b).cost;
      EXPECT_LE(o.lower_bound(a, b), c) << a << " -> " << b;
      EXPECT_LE(o.cheap_lower_bound(a, b), c) << a << " -> " << b;
      EXPECT_GT(o.lower_bound(a, b), 0.0);
    }
  // Speed 1, no stop or gear time: the planner's own cost.
  o.set_time_cost(tour::TimeCost{DurationModel{1.0, 1.0, 0.0, 0.0, 0.0}, true});
  EXPECT_TRUE(o.straight_line_bound());
  for (int b = 1; b < 4; ++b) {
    o.set_time_cost(std::nullopt);
    const double c = o.arc(0, 0.0, b).cost, lb = o.lower_bound(0, b);
    o.set_time_cost(tour::TimeCost{DurationModel{1.0, 1.0, 0.0, 0.0, 0.0}, true});
    EXPECT_DOUBLE_EQ(o.arc(0, 0.0, b).cost, c);
    EXPECT_DOUBLE_EQ(o.lower_bound(0, b), lb);
  }
}

// ---- open routes (end: anywhere)

TEST(OpenEnd, TheSearchesFindTheShortestOpenPathOfSmallInstances) {
  // Every node sees a POI of its own, so every tour visits them all: the optimum is the
  // shortest Hamiltonian path from the start, found here by trying every order.
  const std::vector<std::vector<Vec2d>> layouts = {
      {{0, 0}, {10, 0}, {10, 7}, {-4, 3}, {2, 9}, {6, -5}, {-7, -6}},
      {{0, 0}, {1, 0}, {2, 0}, {3, 0}, {-20, 0}, {5, 5}},
      {{0, 0}, {-3, 4}, {8, 8}, {-9, 1}, {4, -6}, {12, 2}, {0, 14}}};
  for (const auto& nodes : layouts) {
    const std::size_t n = nodes.size() - 1;
    std::vector<std::vector<PoiId>> rows;
    for (std::size_t v = 0; v < n; ++v) rows.push_back({PoiId(v)});
    auto cache = std::make_shared<tour::ArcCache>(std::make_shared<EuclideanArcPlanner>(), nodes);
    tour::PlannerOracle o(cache, 0.0, 10.0);
    o.set_open_end(true);
    tour::CoverageProblem p{VisibilityMatrix(n, rows), &o};
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 1);
    double best = INFINITY, closed = INFINITY;
    do {
      double c = (nodes[static_cast<std::size_t>(order[0])] - nodes[0]).norm();
      for (std::size_t k = 1; k < n; ++k)
        c += (nodes[static_cast<std::size_t>(order[k])] -
              nodes[static_cast<std::size_t>(order[k - 1])])
                 .norm();
      best = std::min(best, c);
      closed =
          std::min(c + (nodes[0] - nodes[static_cast<std::size_t>(order.back())]).norm(), closed);
    } while (std::next_permutation(order.begin(), order.end()));
    const tour::Tour ex = tour::exhaustive(p, {}, StopCondition::never());
    ASSERT_EQ(ex.status, tour::TourStatus::kOptimal);
    EXPECT_NEAR(ex.cost, best, 1e-9);
    EXPECT_LT(ex.cost, closed - 1e-6) << "the closed tour's return leg was counted";
    EXPECT_EQ(ex.legs.size(), n + 1);
    EXPECT_DOUBLE_EQ(ex.legs.back().cost, 0.0);
    tour::SearchOptions so;
    so.iterations = 300;
    const tour::Tour s = tour::search(p, so, StopCondition::never());
    ASSERT_TRUE(s.complete());
    EXPECT_NEAR(s.cost, best, 1e-9);
    const auto lb = tour::lower_bound(p, s.cost, StopCondition::never());
    EXPECT_LE(lb.value, best + 1e-9) << lb.method;
    EXPECT_FALSE(o.straight_line_bound());
    EXPECT_EQ(o.lower_bound(3, 0), 0.0);
    EXPECT_EQ(o.full_arc(2, 0.5, 0)->length, 0.0);
  }
}

TEST(OpenEnd, EndKeyIsReadAndAPoseOrAnotherWordRefused) {
  auto s = io::parse_scenario(scenario_with("end: anywhere\n"), "s.yaml");
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s->end, TourEnd::kAnywhere);
  auto back = io::parse_scenario(io::format_scenario(*s), "b.yaml");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->end, TourEnd::kAnywhere);
  EXPECT_EQ(io::parse_scenario(scenario_with("end: start\n"), "s.yaml")->end, TourEnd::kStart);
  for (const std::string bad : {"end: somewhere\n", "end: {x: 1, y: 2, yaw: 0}\n"}) {
    const auto r = io::parse_scenario(scenario_with(bad), "s.yaml");
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.status().message().find("end"), std::string::npos) << r.status().message();
  }
}

// ---- end to end on the bundled scenes

/// The bundled scene's scenario with a `time:` block, in `dir`.
std::string scenario_file(const test::TempDir& tmp, const std::string& scene,
                          const std::string& time) {
  const std::string path = tmp.file(scene + "-" + std::to_string(time.size()) + ".yaml");
  test::write_bytes(path, test::read_bytes(test::dataset(scene + ".scenario.yaml")) + time);
  return path;
}

nlohmann::json plan_json(const std::string& dir) {
  return nlohmann::json::parse(test::read_bytes(dir + "/plan.json"));
}

/// The nodes a plan drives through: its stops and pass-by viewpoints, by viewpoint.
std::vector<int> tour_of(const nlohmann::json& p) {
  std::vector<int> v;
  for (const auto& s : p["stops"]) v.push_back(s["viewpoint"].get<int>());
  v.push_back(-1);
  if (p.contains("pass_by"))
    for (const auto& s : p["pass_by"]) v.push_back(s["viewpoint"].get<int>());
  return v;
}

TEST(Duration, TimeWithUnitSpeedsAndNoStopTimeGivesTheToursOfLength) {
  test::TempDir tmp;
  for (const std::string scene : {"cross-room", "nine-rooms"}) {
    const std::string unit =
        scenario_file(tmp, scene, "time: {survey_speed: 1, transit_speed: 1, stop_seconds: 0}\n");
    for (const std::string mode : {"stops", "drive"}) {
      const std::string base = "plan " + test::dataset(scene + ".ply") + " --scenario " + unit +
                               " --observe " + mode + " --artefacts " + tmp.file(scene + "-art");
      const std::string a = tmp.file(scene + "-" + mode + "-length"),
                        b = tmp.file(scene + "-" + mode + "-time");
      const auto r1 = test::run_cli(base + " -o " + a, tmp);
      ASSERT_EQ(r1.code, 0) << r1.err;
      const auto r2 = test::run_cli(base + " --cost time -o " + b, tmp);
      ASSERT_EQ(r2.code, 0) << r2.err;
      const auto pl = plan_json(a), pt = plan_json(b);
      EXPECT_FALSE(pl.contains("cost_kind"));
      EXPECT_EQ(pt["cost_kind"], "time");
      EXPECT_EQ(tour_of(pl), tour_of(pt)) << scene << " " << mode;
      EXPECT_TRUE(pl["drive"] == pt["drive"]) << scene << " " << mode;
      EXPECT_DOUBLE_EQ(pl["cost"].get<double>(), pt["cost"].get<double>()) << scene << " " << mode;
      EXPECT_DOUBLE_EQ(pl["duration_s"].get<double>(), pt["duration_s"].get<double>());
      EXPECT_GE(tour_of(pl).size(), 2u);
    }
  }
}

/// plan.json's durations recomputed from its drive, legs and observations alone
/// (docs/formats.md, "Durations"), against the scenario's time numbers.
void expect_durations_recompute(const nlohmann::json& p, double survey, double transit, double stop,
                                double gear, double overhead) {
  const auto& drive = p["drive"];
  const auto& legs = p["legs"];
  std::vector<char> scans(legs.size(), 0);
  if (p.contains("observations"))
    for (const auto& o : p["observations"])
      if (o["how"] == "drive") scans[o["leg"].get<std::size_t>()] = 1;
  double total = 0.0, driving = 0.0;
  for (std::size_t k = 0; k < legs.size(); ++k) {
    const std::size_t first = legs[k]["first_pose"], last = legs[k]["last_pose"];
    const std::size_t s = k == 0 ? first : first - 1;
    double metres = 0.0;
    int changes = 0;
    for (std::size_t j = s + 1; j <= last; ++j) {
      metres += std::hypot(drive[j][0].get<double>() - drive[j - 1][0].get<double>(),
                           drive[j][1].get<double>() - drive[j - 1][1].get<double>());
      if (j >= s + 2 && drive[j][3] != drive[j - 1][3]) ++changes;
    }
    const double v = scans[k] ? survey : transit;
    const double want = metres / v + changes * gear;
    EXPECT_NEAR(legs[k]["duration_s"].get<double>(), want, 1e-6 * std::max(1.0, want)) << k;
    total += want;
    driving += metres / v;
  }
  total += static_cast<double>(p["stops"].size()) * stop + overhead;
  EXPECT_NEAR(p["duration_s"].get<double>(), total, 1e-6 * total);
  EXPECT_NEAR(p["duration"]["driving_s"].get<double>(), driving, 1e-6 * driving);
  EXPECT_DOUBLE_EQ(p["duration"]["overhead_s"].get<double>(), overhead);
  EXPECT_NEAR(p["duration"]["stops_s"].get<double>(), static_cast<double>(p["stops"].size()) * stop,
              1e-9);
}

TEST(Duration, PlanJsonDurationsRecomputeFromTheWrittenDrive) {
  test::TempDir tmp;
  const std::string time =
      "time: {survey_speed: 1.5, transit_speed: 4, stop_seconds: 40, gear_change_seconds: 6, "
      "shift_overhead_seconds: 900}\n";
  struct Case {
    std::string scene, mode, cost;
  };
  // Stops at transit speed with scans; drive-by legs at survey speed (cross-room's drive-by
  // plan has no stop left), by either cost.
  const std::vector<Case> cases = {{"nine-rooms", "stops", "time"},
                                   {"nine-rooms", "drive", "length"},
                                   {"cross-room", "drive", "time"}};
  for (const Case& c : cases) {
    const std::string sc = scenario_file(tmp, c.scene, time);
    const std::string out = tmp.file(c.scene + c.mode + c.cost);
    const bool json = &c != &cases.front();
    const auto r = test::run_cli(std::string(json ? "--json " : "") + "plan " +
                                     test::dataset(c.scene + ".ply") + " --scenario " + sc +
                                     " --observe " + c.mode + " --cost " + c.cost + " -o " + out,
                                 tmp);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto p = plan_json(out);
    expect_durations_recompute(p, 1.5, 4.0, 40.0, 6.0, 900.0);
    EXPECT_GT(p["duration_s"].get<double>(), 900.0);
    if (json) {
      const auto summary = nlohmann::json::parse(r.out);
      EXPECT_DOUBLE_EQ(summary["duration_s"].get<double>(), p["duration_s"].get<double>());
    } else {
      // The text summary gives the duration.
      EXPECT_NE(r.out.find("), duration "), std::string::npos) << r.out;
    }
    if (c.cost == "time" && c.mode == "stops") {
      // The search's cost is seconds: at least the stops' scans, and bounded below.
      EXPECT_GE(p["cost"].get<double>(), 40.0 * static_cast<double>(p["stops"].size()));
      EXPECT_LE(p["bound"].get<double>(), p["cost"].get<double>());
      EXPECT_GT(p["stops"].size(), 0u);
    }
    if (c.mode == "drive") {
      std::size_t driving = 0;
      for (const auto& o : p["observations"]) driving += o["how"] == "drive" ? 1 : 0;
      EXPECT_GT(driving, 0u) << "no leg at survey speed";
    }
  }
}

TEST(OpenEnd, APlanWithEndAnywhereEndsAtItsLastStop) {
  test::TempDir tmp;
  const std::string open = scenario_file(tmp, "nine-rooms", "end: anywhere\n");
  const std::string art = " --artefacts " + tmp.file("art");
  const auto closed_run = test::run_cli("plan " + test::dataset("nine-rooms.ply") + " --scenario " +
                                            test::dataset("nine-rooms.scenario.yaml") + art +
                                            " --observe stops -o " + tmp.file("closed"),
                                        tmp);
  ASSERT_EQ(closed_run.code, 0) << closed_run.err;
  const auto r = test::run_cli("plan " + test::dataset("nine-rooms.ply") + " --scenario " + open +
                                   art + " --observe stops -o " + tmp.file("open"),
                               tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto c = plan_json(tmp.file("closed")), p = plan_json(tmp.file("open"));
  EXPECT_FALSE(c.contains("end"));
  EXPECT_EQ(p["end"], "anywhere");
  ASSERT_GE(p["stops"].size(), 1u);
  EXPECT_EQ(p["legs"].size(), p["stops"].size());
  EXPECT_EQ(c["legs"].size(), c["stops"].size() + 1);
  const auto& last = p["drive"].back();
  const auto& stop = p["stops"].back();
  EXPECT_NEAR(last[0].get<double>(), stop["x"].get<double>(), 1e-6);
  EXPECT_NEAR(last[1].get<double>(), stop["y"].get<double>(), 1e-6);
  EXPECT_EQ(p["legs"].back()["last_pose"].get<std::size_t>() + 1, p["drive"].size());
  // No return leg: never dearer than the closed tour without its way back.
  const double back = c["legs"].back()["cost"].get<double>();
  EXPECT_LE(p["cost"].get<double>(), c["cost"].get<double>() - back + 1e-6);
  EXPECT_LE(p["bound"].get<double>(), p["cost"].get<double>());
  double sum = 0.0;
  for (const auto& l : p["legs"]) sum += l["cost"].get<double>();
  EXPECT_NEAR(sum, p["cost"].get<double>(), 1e-9);
  // Drive-by plans do not take it yet: refused, naming the key.
  const auto d = test::run_cli("plan " + test::dataset("nine-rooms.ply") + " --scenario " + open +
                                   art + " --observe drive -o " + tmp.file("drive"),
                               tmp);
  EXPECT_EQ(d.code, 1);
  EXPECT_NE(d.err.find("end: anywhere"), std::string::npos) << d.err;
}

}  // namespace
}  // namespace scantour
