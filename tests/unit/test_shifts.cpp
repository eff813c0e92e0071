// The fleet's shifts (scenario `vehicles:`, planner/shifts.hpp; issue 25 item 3): the scenario
// keys, and a plan's drive cut into shifts, each re-checked from the written plan.json.

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "scantour/io/plan_files.hpp"
#include "scantour/io/poi_layer.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/planner/planner.hpp"
#include "scantour/planner/shifts.hpp"
#include "test_helpers.hpp"

namespace scantour {
namespace {

std::string base() {
  return "start: {x: 0, y: 0}\npois:\n  - {id: A, x: 1, y: 1, z: 0, priority: 2.5}\n";
}

TEST(Shifts, VehiclesKeysAreReadWrittenAndBadOnesNamed) {
  const std::string fleet =
      "vehicles:\n  - {id: car1, depot: {x: 5, y: 6, yaw: 1}, max_shift_seconds: 3600, shifts: "
      "2}\n  - {id: car2, depot: {x: 0, y: 0}, end: {x: 9, y: 9}, max_shift_seconds: 1800, "
      "width: 0.8}\n";
  auto s = io::parse_scenario(base() + fleet, "s.yaml");
  ASSERT_TRUE(s.ok()) << s.status().message();
  ASSERT_EQ(s->vehicles.size(), 2u);
  EXPECT_EQ(s->vehicles[0].id, "car1");
  EXPECT_DOUBLE_EQ(s->vehicles[0].depot.y, 6.0);
  EXPECT_EQ(s->vehicles[0].shifts, 2);
  EXPECT_FALSE(s->vehicles[0].end);
  EXPECT_EQ(s->vehicles[1].shifts, 1);
  EXPECT_DOUBLE_EQ(s->vehicles[1].end->x, 9.0);
  EXPECT_DOUBLE_EQ(s->vehicles[1].max_shift_seconds, 1800.0);
  EXPECT_DOUBLE_EQ(*s->pois[0].priority, 2.5);
  // Written and read back the same.
  auto back = io::parse_scenario(io::format_scenario(*s, ""), "back.yaml");
  ASSERT_TRUE(back.ok()) << back.status().message();
  ASSERT_EQ(back->vehicles.size(), 2u);
  EXPECT_DOUBLE_EQ(back->vehicles[0].depot.yaw, 1.0);
  EXPECT_DOUBLE_EQ(back->vehicles[1].end->y, 9.0);
  EXPECT_EQ(back->vehicles[0].shifts, 2);
  EXPECT_DOUBLE_EQ(*back->pois[0].priority, 2.5);
  // Refused, naming the key.
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"vehicles:\n  - {id: c, depot: {x: 0, y: 0}, max_shift_seconds: 60, width: 2}\n",
       "vehicles[0].width differs from vehicle.width"},
      {"vehicles:\n  - {id: c, depot: {x: 0, y: 0}}\n", "max_shift_seconds"},
      {"vehicles:\n  - {id: c, depot: {x: 0, y: 0}, max_shift_seconds: 0}\n",
       "max_shift_seconds must be a finite number > 0"},
      {"vehicles:\n  - {id: c, depot: {x: 0, y: 0}, max_shift_seconds: 60, shifts: 1.5}\n",
       "shifts"},
      {"vehicles:\n  - {id: c, max_shift_seconds: 60}\n", "depot"},
      {"vehicles:\n  - {id: c, depot: {x: 0, y: 0}, max_shift_seconds: 9}\n  - {id: c, depot: "
       "{x: 0, y: 0}, max_shift_seconds: 9}\n",
       "used twice"},
      {"vehicles: []\n", "non-empty list"},
      {"vehicles:\n  - {id: c, depot: {x: 0, y: 0}, max_shift_seconds: 9, colour: red}\n",
       "colour"},
  };
  for (const auto& [text, want] : bad) {
    auto r = io::parse_scenario(base() + text, "bad.yaml");
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_NE(r.status().message().find(want), std::string::npos) << r.status().message();
  }
  auto neg = io::parse_scenario(
      "start: {x: 0, y: 0}\npois:\n  - {id: A, x: 1, y: 1, z: 0, "
      "priority: -1}\n",
      "neg.yaml");
  ASSERT_FALSE(neg.ok());
  EXPECT_NE(neg.status().message().find("priority"), std::string::npos);
}

TEST(Shifts, APoiLayersPriorityBecomesThePoisPriority) {
  test::TempDir tmp;
  const std::string csv = tmp.file("pois.csv");
  test::write_bytes(csv, "id,x,y,z,priority\nA,1,2,3,4.5\nB,2,3,4,\n");
  auto layer = io::read_poi_layer(csv, std::nullopt);
  ASSERT_TRUE(layer.ok()) << layer.status().message();
  const auto pois = layer->to_pois();
  ASSERT_EQ(pois.size(), 2u);
  ASSERT_TRUE(pois[0].priority);
  EXPECT_DOUBLE_EQ(*pois[0].priority, 4.5);
  EXPECT_FALSE(pois[1].priority);
}

/// Every shift of a written plan re-checked from plan.json alone: its duration from the overhead,
/// its transits (the straight line at transit speed from the depot to its first node's pose, or
/// the tour's own first leg), its stops' scans and its legs' duration_s; within the limit.
void expect_shifts_recompute(const nlohmann::json& p, const Scenario& sc) {
  const auto& legs = p["legs"];
  const auto& drive = p["drive"];
  ASSERT_TRUE(p.contains("shifts"));
  double total = 0.0;
  for (const auto& s : p["shifts"]) {
    const auto it = std::find_if(sc.vehicles.begin(), sc.vehicles.end(),
                                 [&](const FleetVehicle& v) { return v.id == s["vehicle"]; });
    ASSERT_NE(it, sc.vehicles.end());
    const std::size_t a = s["legs"][0], e = s["legs"][1];
    ASSERT_GE(a, 1u);
    // The first node is where leg a - 1 ends, the last where leg e - 1 ends.
    const auto& first = drive[legs[a - 1]["last_pose"].get<std::size_t>()];
    const auto& last = drive[legs[e - 1]["last_pose"].get<std::size_t>()];
    const double v = *sc.time.transit_speed;
    const Pose2 end = it->end.value_or(it->depot);
    const double out = s["transit_out_is_leg"] ? legs[0]["duration_s"].get<double>()
                                               : std::hypot(first[0].get<double>() - it->depot.x,
                                                            first[1].get<double>() - it->depot.y) /
                                                     v;
    const double back =
        s["transit_back_is_leg"]
            ? legs.back()["duration_s"].get<double>()
            : std::hypot(last[0].get<double>() - end.x, last[1].get<double>() - end.y) / v;
    EXPECT_EQ(s["transit_out_is_leg"].get<bool>(),
              a == 1 && it->depot.x == sc.start.x && it->depot.y == sc.start.y);
    double d = sc.time.shift_overhead_seconds + out + back +
               sc.time.stop_seconds * static_cast<double>(s["stops"].size());
    for (std::size_t k = a; k < e; ++k) d += legs[k]["duration_s"].get<double>();
    EXPECT_NEAR(s["duration_s"].get<double>(), d, 1e-6 * d);
    EXPECT_LE(d, it->max_shift_seconds + 1e-6);
    total += d;
  }
  EXPECT_NEAR(p["fleet"]["duration_s"].get<double>(), total, 1e-6 * std::max(1.0, total));
}

struct Fixture {
  Scenario sc;
  std::unique_ptr<planner::Planner> planner;
  planner::Plan plan;
};

/// nine-rooms planned once, stop-and-go, with a fleet of one car at the start and a long shift.
const Fixture& nine_rooms() {
  static const Fixture f = [] {
    Fixture x;
    auto sc = io::read_scenario(test::dataset("nine-rooms.scenario.yaml"));
    EXPECT_TRUE(sc.ok());
    x.sc = *sc;
    x.sc.time.transit_speed = 2.0;
    x.sc.time.stop_seconds = 30.0;
    x.sc.time.shift_overhead_seconds = 120.0;
    x.sc.vehicles.push_back({"car", x.sc.start, std::nullopt, 1e6, 2, x.sc.vehicle});
    planner::PlannerOptions po;
    po.observe = ObserveMode::kStops;
    x.planner = std::make_unique<planner::Planner>(x.sc, po);
    auto plan = x.planner->plan(test::dataset("nine-rooms.ply"));
    EXPECT_TRUE(plan.ok()) << plan.status().message();
    if (plan.ok()) x.plan = *plan;
    return x;
  }();
  return f;
}

TEST(Shifts, OneCarAtTheStartWithALongShiftDrivesThePlanInOneShift) {
  const Fixture& f = nine_rooms();
  ASSERT_TRUE(f.plan.complete());
  ASSERT_TRUE(f.plan.fleet);
  ASSERT_EQ(f.plan.fleet->shifts.size(), 1u);
  const planner::PlanShift& s = f.plan.fleet->shifts[0];
  EXPECT_NEAR(s.duration, f.plan.duration, 1e-6 * f.plan.duration);
  EXPECT_NEAR(s.length, f.plan.length, 1e-6 * f.plan.length);
  EXPECT_TRUE(s.out_is_leg && s.back_is_leg);
  EXPECT_EQ(s.stops.size(), f.plan.stops.size());
  EXPECT_EQ(s.pois.size(), f.sc.pois.size());
  EXPECT_EQ(f.plan.fleet->bound_shifts, 1);
  EXPECT_LE(f.plan.fleet->bound_duration, s.duration + 1e-6);
  const auto p = nlohmann::json::parse(io::plan_json(f.plan, *f.planner->job()));
  expect_shifts_recompute(p, f.sc);
  EXPECT_EQ(p["fleet"]["gap"].is_number(), true);
  // Without a fleet, plan.json has neither key (the golden files stay as they were).
  planner::Plan without = f.plan;
  without.fleet.reset();
  const auto q = nlohmann::json::parse(io::plan_json(without, *f.planner->job()));
  EXPECT_FALSE(q.contains("shifts") || q.contains("fleet"));
}

/// The fixture's plan cut again for `fleet`.
planner::Plan resplit(const Fixture& f, std::vector<FleetVehicle> fleet, Scenario& sc) {
  sc = f.sc;
  sc.vehicles = std::move(fleet);
  planner::Plan plan = f.plan;
  plan.fleet.reset();
  EXPECT_TRUE(planner::split_into_shifts(sc, f.planner->job()->origin, plan).ok());
  return plan;
}

TEST(Shifts, TwoCarsWithShortShiftsStayWithinTheirLimitsByTheWrittenPlan) {
  const Fixture& f = nine_rooms();
  ASSERT_TRUE(f.plan.fleet);
  const double oh = f.sc.time.shift_overhead_seconds;
  const double limit = oh + 0.55 * (f.plan.duration - oh);
  Scenario sc;
  const Pose2 depot{f.sc.start.x + 3.0, f.sc.start.y - 4.0, 0.0};
  const planner::Plan plan = resplit(f,
                                     {{"a", f.sc.start, std::nullopt, limit, 3, f.sc.vehicle},
                                      {"b", depot, f.sc.start, limit, 3, f.sc.vehicle}},
                                     sc);
  ASSERT_TRUE(plan.fleet);
  EXPECT_GE(plan.fleet->shifts.size(), 3u);
  EXPECT_TRUE(plan.fleet->left_out_stops.empty());
  EXPECT_TRUE(plan.complete()) << plan.unobserved.size();
  EXPECT_GE(static_cast<int>(plan.fleet->shifts.size()), plan.fleet->bound_shifts);
  EXPECT_GE(plan.fleet->bound_shifts, 2);
  EXPECT_LE(plan.fleet->bound_duration, plan.fleet->duration + 1e-6);
  std::set<std::string> pois;
  for (const auto& s : plan.fleet->shifts)
    for (const auto& id : s.pois) EXPECT_TRUE(pois.insert(id).second) << id;
  EXPECT_EQ(pois.size(), f.sc.pois.size());
  const auto p = nlohmann::json::parse(io::plan_json(plan, *f.planner->job()));
  expect_shifts_recompute(p, sc);
}

TEST(Shifts, AFleetTooSmallOrShiftsTooShortLeaveOutPoisAsNoCapacity) {
  const Fixture& f = nine_rooms();
  ASSERT_TRUE(f.plan.fleet);
  Scenario sc;
  // Shorter than the overhead: no stop fits, every POI is no_capacity, no bound.
  planner::Plan none = resplit(f, {{"a", f.sc.start, std::nullopt, 100.0, 3, f.sc.vehicle}}, sc);
  ASSERT_TRUE(none.fleet);
  EXPECT_TRUE(none.fleet->shifts.empty());
  EXPECT_EQ(none.fleet->bound_shifts, 0);
  EXPECT_EQ(none.unobserved.size(), f.sc.pois.size());
  for (const auto& u : none.unobserved) {
    EXPECT_EQ(u.reason, planner::UnobservedReason::kNoCapacity);
    EXPECT_NE(u.message.find("max_shift_seconds"), std::string::npos) << u.message;
  }
  // One shift of half the drive: some stops kept, the rest left out, and said so.
  planner::Plan half =
      resplit(f, {{"a", f.sc.start, std::nullopt, 0.5 * f.plan.duration, 1, f.sc.vehicle}}, sc);
  ASSERT_TRUE(half.fleet);
  ASSERT_EQ(half.fleet->shifts.size(), 1u);
  EXPECT_FALSE(half.fleet->left_out_stops.empty());
  EXPECT_FALSE(half.complete());
  std::size_t kept = half.fleet->shifts[0].pois.size();
  EXPECT_GT(kept, 0u);
  EXPECT_EQ(kept + half.unobserved.size(), f.sc.pois.size());
  for (const auto& u : half.unobserved) {
    EXPECT_EQ(u.reason, planner::UnobservedReason::kNoCapacity);
    EXPECT_NE(u.message.find("cannot hold every stop"), std::string::npos) << u.message;
  }
  const auto p = nlohmann::json::parse(io::plan_json(half, *f.planner->job()));
  EXPECT_EQ(p["status"], "partial");
  EXPECT_TRUE(p["fleet"]["gap"].is_null());
  expect_shifts_recompute(p, sc);
}

}  // namespace
}  // namespace scantour

namespace scantour {
namespace {

TEST(Shifts, ADriveByPlanKeepsThePoisOfItsFirstLegWhereTheDepotIsTheStart) {
  // nine-rooms drive-by: every POI is seen while driving, S and SE on the first leg. A shift
  // shorter than the drive must not give them up by starting with a transit past that leg.
  auto sc = io::read_scenario(test::dataset("nine-rooms.scenario.yaml"));
  ASSERT_TRUE(sc.ok());
  sc->time.survey_speed = 1.5;
  sc->time.transit_speed = 2.0;
  sc->time.shift_overhead_seconds = 60.0;
  sc->vehicles.push_back({"car1", sc->start, std::nullopt, 150.0, 2, sc->vehicle});
  sc->vehicles.push_back({"car2", Pose2{0.0, -10.0, 0.0}, std::nullopt, 150.0, 2, sc->vehicle});
  planner::PlannerOptions po;
  po.observe = ObserveMode::kDrive;
  planner::Planner planner(*sc, po);
  auto plan = planner.plan(test::dataset("nine-rooms.ply"));
  ASSERT_TRUE(plan.ok()) << plan.status().message();
  ASSERT_TRUE(plan->fleet);
  ASSERT_GT(plan->duration, 150.0);  // one shift cannot drive it all
  EXPECT_GE(plan->fleet->shifts.size(), 2u);
  EXPECT_TRUE(plan->complete()) << (plan->unobserved.empty() ? "" : plan->unobserved[0].message);
  const auto p = nlohmann::json::parse(io::plan_json(*plan, *planner.job()));
  expect_shifts_recompute(p, *sc);
}

}  // namespace
}  // namespace scantour
