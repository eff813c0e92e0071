// Colocated and near-duplicate POIs merged into one node (planner/poi_merge.hpp, issue 28 item
// 4): the rule (tolerance, normals, no chains, order), the plan of a merged scenario listing
// every id with its representative's status, and a plan with a merged set equal to the plan with
// one POI there.

#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "scantour/io/plan_files.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/planner/planner.hpp"
#include "scantour/planner/poi_merge.hpp"
#include "test_helpers.hpp"

namespace scantour {
namespace {

using planner::merge_pois;
using planner::PoiMerge;

Scenario with_pois(std::vector<Poi> pois) {
  Scenario s;
  s.map.resolution = 0.5;  // tolerance 5 mm
  s.pois = std::move(pois);
  return s;
}

Poi poi(const std::string& id, double x, double y, double z,
        std::optional<Vec3d> normal = std::nullopt) {
  return {id, Vec3d(x, y, z), normal};
}

TEST(PoiMerge, ColocatedAndNearDuplicatePoisBecomeOneAndKeepTheirIds) {
  const Scenario s =
      with_pois({poi("a", 1, 2, 3), poi("b", 5, 5, 1), poi("a2", 1, 2, 3), poi("a3", 1.004, 2, 3),
                 poi("b2", 5, 5.003, 1.003), poi("c", 1.006, 2, 3)});
  const PoiMerge m = merge_pois(s, 0.5);
  EXPECT_DOUBLE_EQ(m.tolerance, 0.005);
  ASSERT_TRUE(m.any());
  ASSERT_EQ(m.merged.pois.size(), 3u);
  // The representatives in the scenario's order, each the first of its set.
  EXPECT_EQ(m.merged.pois[0].id, "a");
  EXPECT_EQ(m.merged.pois[1].id, "b");
  EXPECT_EQ(m.merged.pois[2].id, "c");  // 6 mm from a: over the tolerance
  EXPECT_EQ(m.members[0], (std::vector<std::size_t>{0, 2, 3}));
  EXPECT_EQ(m.members[1], (std::vector<std::size_t>{1, 4}));
  EXPECT_EQ(m.members[2], (std::vector<std::size_t>{5}));
  EXPECT_EQ(m.merged.pois[1].position, Vec3d(5, 5, 1));  // the representative's own place
}

TEST(PoiMerge, NoChainsAndNormalsMustAgree) {
  // Each 4 mm from the last: only those within 5 mm of the set's first join it.
  const Scenario chain = with_pois(
      {poi("p0", 0, 0, 0), poi("p1", 0.004, 0, 0), poi("p2", 0.008, 0, 0), poi("p3", 0.012, 0, 0)});
  const PoiMerge m = merge_pois(chain, 0.5);
  ASSERT_EQ(m.merged.pois.size(), 2u);
  EXPECT_EQ(m.members[0], (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(m.members[1], (std::vector<std::size_t>{2, 3}));
  // Normals: both unset, or both set within 0.01 rad (any length); else apart.
  const Scenario normals =
      with_pois({poi("n", 0, 0, 0, Vec3d(1, 0, 0)), poi("n2", 0, 0, 0, Vec3d(7, 0.0007, 0)),
                 poi("m", 0, 0, 0, Vec3d(1, 0.02, 0)), poi("u", 0, 0, 0), poi("u2", 0, 0, 0)});
  const PoiMerge n = merge_pois(normals, 0.5);
  ASSERT_EQ(n.merged.pois.size(), 3u);
  EXPECT_EQ(n.members[0], (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(n.members[1], (std::vector<std::size_t>{2}));
  EXPECT_EQ(n.members[2], (std::vector<std::size_t>{3, 4}));
}

TEST(PoiMerge, NothingMergedLeavesTheScenarioAsItIsAndManyAtOnePointAreOne) {
  const Scenario apart = with_pois(
      {poi("a", 0, 0, 0), poi("b", 0.01, 0, 0), poi("c", 1e7, 0, 0), poi("d", -3e300, 0, 0)});
  const PoiMerge m = merge_pois(apart, 0.5);
  EXPECT_FALSE(m.any());
  ASSERT_EQ(m.merged.pois.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(m.merged.pois[k].id, apart.pois[k].id);
  // 100,000 at one point (a hash, not n^2 comparisons: the cell holds one representative).
  std::vector<Poi> many;
  for (int k = 0; k < 100000; ++k) many.push_back(poi("q" + std::to_string(k), 3, 4, 5));
  const PoiMerge one = merge_pois(with_pois(many), 0.5);
  ASSERT_EQ(one.merged.pois.size(), 1u);
  EXPECT_EQ(one.members[0].size(), 100000u);
}

TEST(PoiMerge, ThePlanListsEveryIdWithItsRepresentativesStatus) {
  const Scenario s =
      with_pois({poi("a", 0, 0, 0), poi("b", 9, 0, 0), poi("a2", 0, 0, 0), poi("b2", 9, 0, 0)});
  const PoiMerge m = merge_pois(s, 0.5);
  ASSERT_EQ(m.merged.pois.size(), 2u);
  planner::Plan p;
  p.stops.push_back({});
  p.stops[0].observes = {"a"};
  p.stops[0].sees = {"a"};
  p.observations.push_back({});
  p.observations[0].poi = "a";
  p.observations[0].stop = 0;
  p.unobserved.push_back({"b", planner::UnobservedReason::kOccluded, "blocked"});
  planner::expand_plan(m, s, p);
  EXPECT_EQ(p.pois, 4u);
  EXPECT_EQ(p.stops[0].observes, (std::vector<std::string>{"a", "a2"}));
  EXPECT_EQ(p.stops[0].sees, (std::vector<std::string>{"a", "a2"}));
  ASSERT_EQ(p.observations.size(), 2u);
  EXPECT_EQ(p.observations[1].poi, "a2");
  EXPECT_EQ(p.observations[1].stop, 0);
  ASSERT_EQ(p.unobserved.size(), 2u);
  EXPECT_EQ(p.unobserved[1].id, "b2");
  EXPECT_EQ(p.unobserved[1].reason, planner::UnobservedReason::kOccluded);
  EXPECT_EQ(p.unobserved[1].message, "blocked");
  EXPECT_EQ(p.merged_pois, (std::vector<std::vector<std::string>>{{"a", "a2"}, {"b", "b2"}}));
}

// The cross room with a set of 40 POIs at A1, near-duplicates of A3 (0.4 mm off) and three
// colocated POIs behind the east wall: the same tour as the room with one POI at each place, one
// visibility column per place, and every id in plan.json with its place's status.
TEST(PoiMerge, AMergedSetPlansAsOnePoiThereAndEachIdKeepsItsStatus) {
  auto base = io::read_scenario(test::dataset("cross-room.scenario.yaml"));
  ASSERT_TRUE(base.ok()) << base.status().message();
  base->pois.push_back(poi("outside", 8.6, 0.0, 1.0));  // behind the east wall: occluded
  Scenario merged = *base;
  std::map<std::string, std::string> rep;  // id -> the POI of the base scenario at its place
  for (const Poi& p : base->pois) rep[p.id] = p.id;
  for (int k = 0; k < 40; ++k) {
    merged.pois.push_back(poi("A1_" + std::to_string(k), 1.0, 1.0, 0.8));
    rep["A1_" + std::to_string(k)] = "A1";
  }
  for (int k = 0; k < 3; ++k) {
    merged.pois.push_back(poi("A3_" + std::to_string(k), -1.0 + 0.0004 * k, -1.0, 0.8));
    merged.pois.push_back(poi("out_" + std::to_string(k), 8.6, 0.0, 1.0));
    rep["A3_" + std::to_string(k)] = "A3";
    rep["out_" + std::to_string(k)] = "outside";
  }
  const std::string scan = test::dataset("cross-room.ply");
  Planner one(*base, {});
  const auto p1 = one.plan(scan);
  ASSERT_TRUE(p1.ok()) << p1.status().message();
  Planner many(merged, {});
  const auto pm = many.plan(scan);
  ASSERT_TRUE(pm.ok()) << pm.status().message();
  // One visibility column per place.
  EXPECT_EQ(many.job()->viewpoints->matrix.num_pois(), base->pois.size());
  EXPECT_EQ(many.job()->viewpoints->viewpoints.size(), one.job()->viewpoints->viewpoints.size());
  // The same tour.
  ASSERT_EQ(pm->stops.size(), p1->stops.size());
  for (std::size_t k = 0; k < p1->stops.size(); ++k)
    EXPECT_EQ(pm->stops[k].sensor, p1->stops[k].sensor) << "stop " << k;
  EXPECT_DOUBLE_EQ(pm->length, p1->length);
  EXPECT_DOUBLE_EQ(pm->cost, p1->cost);
  EXPECT_EQ(pm->pois, merged.pois.size());
  // plan.json: every id, where (or why not) its place's POI is.
  const auto j1 = nlohmann::json::parse(io::plan_json(*p1, *one.job()));
  const auto jm = nlohmann::json::parse(io::plan_json(*pm, *many.job()));
  std::map<std::string, int> stop_of1, stop_of;
  for (std::size_t k = 0; k < j1["stops"].size(); ++k)
    for (const auto& id : j1["stops"][k]["observes"]) stop_of1[id] = static_cast<int>(k);
  for (std::size_t k = 0; k < jm["stops"].size(); ++k)
    for (const auto& id : jm["stops"][k]["observes"]) stop_of[id] = static_cast<int>(k);
  std::map<std::string, std::string> reason1, reason;
  for (const auto& u : j1["unobserved"]) reason1[u["id"]] = u["reason"].get<std::string>();
  for (const auto& u : jm["unobserved"]) reason[u["id"]] = u["reason"].get<std::string>();
  ASSERT_EQ(reason1.size(), 1u);
  EXPECT_EQ(reason1["outside"], "occluded");
  for (const Poi& p : merged.pois) {
    const std::string& r = rep.at(p.id);
    if (stop_of1.count(r)) {
      ASSERT_TRUE(stop_of.count(p.id)) << p.id << " is observed at no stop";
      EXPECT_EQ(stop_of[p.id], stop_of1[r]) << p.id;
    } else {
      ASSERT_TRUE(reason.count(p.id)) << p.id << " is neither observed nor unobserved";
      EXPECT_EQ(reason[p.id], reason1[r]) << p.id;
    }
  }
  EXPECT_EQ(stop_of.size() + reason.size(), merged.pois.size());
  ASSERT_TRUE(jm.contains("merged_pois"));
  EXPECT_EQ(jm["merged_pois"]["sets"].size(), 3u);
  EXPECT_DOUBLE_EQ(jm["merged_pois"]["tolerance_m"].get<double>(), 0.001);  // 1% of 0.1 m
  EXPECT_FALSE(j1.contains("merged_pois"));
}

}  // namespace
}  // namespace scantour
