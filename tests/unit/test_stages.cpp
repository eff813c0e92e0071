// The plan's stages and their stored artefacts (planner/stages.hpp, planner/artefacts.hpp): a
// plan read back from stored stages, stage by stage, is the plan of one run byte for byte; a
// rerun with one changed option recomputes only the stages downstream of it (counted through
// Plan::stages); damaged or foreign artefacts are recomputed or refused by name; a plan
// cancelled from another thread returns its best tour.

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "scantour/cloud/cloud.hpp"
#include "scantour/core/bytes.hpp"
#include "scantour/core/random.hpp"
#include "scantour/io/files.hpp"
#include "scantour/io/plan_files.hpp"
#include "scantour/io/scenario_io.hpp"
#include "scantour/planner/artefacts.hpp"
#include "scantour/planner/planner.hpp"
#include "scantour/synthetic/district.hpp"
#include "test_helpers.hpp"

namespace scantour::planner {
namespace {

namespace fs = std::filesystem;

/// Every file write_plan writes but timings.json, by name, as fingerprints (size and hash) so
/// that a difference names the file. plan.svg is left out here: cairo numbers the images of a
/// process's SVG surfaces, so two pictures drawn in one process differ in their ids (the CLI
/// test below compares it across processes).
std::map<std::string, std::string> plan_files(const Plan& plan, const MapJob& job,
                                              const std::string& dir) {
  EXPECT_TRUE(io::write_plan(plan, job, dir, io::Overwrite::kYes).ok());
  std::map<std::string, std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name == "timings.json" || name == "plan.svg") continue;
    const std::string bytes = test::read_bytes(e.path().string());
    out[name] = std::to_string(bytes.size()) + ":" + Hasher().bytes(bytes).hex();
  }
  return out;
}

/// stage -> reused, of a plan.
std::map<std::string, bool> reuse(const Plan& plan) {
  std::map<std::string, bool> out;
  for (const auto& s : plan.stages) out[s.stage] = s.reused;
  return out;
}

struct Case {
  std::string name, scan;
  Scenario scenario;
  ObserveMode observe = ObserveMode::kStops;
};

PlannerOptions options_for(const Case& c, const std::string& store) {
  PlannerOptions o;
  o.observe = c.observe;
  o.artefacts = store;
  // The proof's default budget is a tenth of the tour stage's, on the clock: under the
  // sanitizers it can cut the proof of nine rooms in drive mode at another step in a run from
  // stored stages (which reads its arcs back, and so gets further) than in the run that stored
  // them. Without a clock the proof ends by its counts alone, the same in every run.
  o.prove_seconds = 1e6;
  return o;
}

/// The district of `blocks` x `blocks` blocks as a PLY file in `dir`, with its scenario.
Case district_case(const test::TempDir& dir, int blocks, int pois) {
  synthetic::DistrictParams p;
  p.blocks = blocks;
  p.pois = pois;
  p.seed = 5;
  auto d = synthetic::make_district(p);
  EXPECT_TRUE(d.ok()) << d.status().message();
  Case c{"district", dir.file("district.ply"), d->scenario};
  test::write_bytes(c.scan, io::encode_ply_binary(synthetic::sample_district(*d), "district"));
  return c;
}

std::vector<Case> bundled_cases() {
  std::vector<Case> out;
  for (const char* name : {"cross-room", "nine-rooms"})
    for (ObserveMode m : {ObserveMode::kStops, ObserveMode::kDrive}) {
      auto sc = io::read_scenario(test::dataset(std::string(name) + ".scenario.yaml"));
      EXPECT_TRUE(sc.ok()) << sc.status().message();
      out.push_back({std::string(name) + (m == ObserveMode::kDrive ? "/drive" : "/stops"),
                     test::dataset(std::string(name) + ".ply"), *sc, m});
    }
  return out;
}

/// Plans `c` once with a store, then again from stores holding only the first k stages (k = 0
/// .. all), and from the whole store without the scan: the same files every time, and exactly
/// the stored stages read back.
void expect_stage_by_stage(const Case& c, const test::TempDir& tmp) {
  SCOPED_TRACE(c.name);
  const std::string full = tmp.file("store-" + std::to_string(std::hash<std::string>()(c.name)));
  Planner first(c.scenario, options_for(c, full));
  auto a = first.plan(c.scan);
  ASSERT_TRUE(a.ok()) << a.status().message();
  const auto want = plan_files(*a, *first.job(), tmp.file("a"));
  for (const auto& [stage, reused] : reuse(*a)) EXPECT_FALSE(reused) << stage;
  std::vector<std::string> stored = {"map", "visibility"};
  if (c.observe == ObserveMode::kDrive) stored.push_back("pass_by");
  stored.push_back("arcs");
  for (std::size_t k = 0; k <= stored.size(); ++k) {
    const std::string part = tmp.file("part" + std::to_string(k));
    fs::remove_all(part);
    fs::create_directories(part);
    for (std::size_t s = 0; s < k; ++s) fs::copy(full + "/" + stored[s], part + "/" + stored[s]);
    Planner again(c.scenario, options_for(c, part));
    auto b = again.plan(c.scan);
    ASSERT_TRUE(b.ok()) << b.status().message();
    EXPECT_EQ(plan_files(*b, *again.job(), tmp.file("b")), want) << k << " stages stored";
    const auto r = reuse(*b);
    for (std::size_t s = 0; s < stored.size(); ++s)
      EXPECT_EQ(r.at(stored[s]), s < k) << stored[s] << " with " << k << " stages stored";
    EXPECT_FALSE(r.at("tour"));
  }
  PlannerOptions no_store = options_for(c, "");
  Planner from(c.scenario, no_store);
  auto f = from.plan_from_artefacts(full);
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(plan_files(*f, *from.job(), tmp.file("f")), want);
  for (const auto& s : stored) EXPECT_TRUE(reuse(*f).at(s)) << s;
}

TEST(StoredStages, BundledScenesPlanTheSameFromStoredStagesStageByStage) {
  test::TempDir tmp;
  for (const Case& c : bundled_cases()) expect_stage_by_stage(c, tmp);
}

TEST(StoredStages, ADistrictPlansTheSameFromStoredStagesStageByStage) {
  test::TempDir tmp;
  Case c = district_case(tmp, 2, 30);
  expect_stage_by_stage(c, tmp);
  c.observe = ObserveMode::kDrive;
  c.name = "district/drive";
  expect_stage_by_stage(c, tmp);
}

/// One changed option or scenario field recomputes exactly the stages downstream of it: each
/// variant runs on a copy of the store the first run left.
TEST(StoredStages, AChangedOptionRecomputesOnlyTheStagesDownstreamOfIt) {
  test::TempDir tmp;
  Case c = bundled_cases()[3];  // nine rooms, drive-by
  const std::string base_store = tmp.file("store");
  int variant = 0;
  auto run = [&](const Scenario& sc, PlannerOptions o) {
    o.artefacts = tmp.file("variant" + std::to_string(variant++));
    fs::copy(base_store, o.artefacts, fs::copy_options::recursive);
    Planner p(sc, o);
    auto plan = p.plan(c.scan);
    EXPECT_TRUE(plan.ok()) << plan.status().message();
    return plan.ok() ? reuse(*plan) : std::map<std::string, bool>{};
  };
  const PlannerOptions base = options_for(c, base_store);
  {
    Planner first(c.scenario, base);
    ASSERT_TRUE(first.plan(c.scan).ok());
  }
  using R = std::map<std::string, bool>;
  auto expect = [](const R& got, bool map, bool vis, bool pass, bool arcs, const char* what) {
    ASSERT_EQ(got.count("arcs"), 1u) << what;
    EXPECT_EQ(got.at("map"), map) << what;
    EXPECT_EQ(got.at("visibility"), vis) << what;
    EXPECT_EQ(got.at("pass_by"), pass) << what;
    EXPECT_EQ(got.at("arcs"), arcs) << what;
    EXPECT_FALSE(got.at("tour")) << what;
  };
  expect(run(c.scenario, base), true, true, true, true, "nothing changed");
  PlannerOptions seed = base;
  seed.seed = 9;
  expect(run(c.scenario, seed), true, true, true, true, "the seed (a tour option)");
  PlannerOptions smooth = base;
  smooth.smoothing.enabled = false;
  expect(run(c.scenario, smooth), true, true, true, true, "the smoothing (a drive option)");
  PlannerOptions spacing = base;
  spacing.pass_by_spacing = 3.0;
  expect(run(c.scenario, spacing), true, true, false, false, "the pass-by spacing");
  Scenario range = c.scenario;
  range.sensor.max_range = 11.0;
  expect(run(range, base), true, false, false, false, "the sensor's range");
  Scenario turning = c.scenario;
  turning.vehicle.min_turning_radius = 1.4;
  // The viewpoints depend on it since the map stage drops those the car is shut in at.
  expect(run(turning, base), true, false, false, false, "the turning radius");
  Scenario width = c.scenario;
  width.vehicle.width = 0.7;
  expect(run(width, base), false, false, false, false, "the vehicle's width");
  PlannerOptions resolution = base;
  resolution.resolution = 0.25;
  expect(run(c.scenario, resolution), false, false, false, false, "the resolution");
}

TEST(StoredStages, ADamagedStageIsComputedAgainAndAForeignStoreIsRefusedByName) {
  test::TempDir tmp;
  Case c = bundled_cases()[0];
  const std::string store = tmp.file("store");
  Planner first(c.scenario, options_for(c, store));
  auto a = first.plan(c.scan);
  ASSERT_TRUE(a.ok());
  const auto want = plan_files(*a, *first.job(), tmp.file("a"));
  // One byte of the viewpoints changed: its hash no longer matches the manifest's.
  std::string bytes = test::read_bytes(store + "/visibility/viewpoints.bin");
  bytes[bytes.size() / 2] ^= 0x5a;
  test::write_bytes(store + "/visibility/viewpoints.bin", bytes);
  Planner again(c.scenario, options_for(c, store));
  auto b = again.plan(c.scan);
  ASSERT_TRUE(b.ok()) << b.status().message();
  EXPECT_EQ(plan_files(*b, *again.job(), tmp.file("b")), want);
  for (const auto& s : b->stages)
    if (s.stage == "visibility") {
      EXPECT_FALSE(s.reused);
      EXPECT_NE(s.detail.find("viewpoints.bin"), std::string::npos) << s.detail;
    }
  // Planning from a store made for another vehicle: refused, naming the store's map.
  Scenario wider = c.scenario;
  wider.vehicle.width = 0.9;
  Planner other(wider, options_for(c, ""));
  auto f = other.plan_from_artefacts(store);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().code(), StatusCode::kInvalidInput);
  EXPECT_NE(f.status().message().find(store + "/map"), std::string::npos) << f.status().message();
  // And from a folder without stages.
  auto none = other.plan_from_artefacts(tmp.file("nothing"));
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.status().message().find("no stored map stage"), std::string::npos);
}

TEST(StoredStages, GridAndViewpointsReadBackBitForBit) {
  test::TempDir tmp;
  Case c = bundled_cases()[2];  // nine rooms, stops
  Planner p(c.scenario, options_for(c, tmp.file("store")));
  auto plan = p.plan(c.scan);
  ASSERT_TRUE(plan.ok());
  const MapJob& job = *p.job();
  auto grid = density::NavigabilityGrid::deserialize(job.grid->serialize(), "grid");
  ASSERT_TRUE(grid.ok()) << grid.status().message();
  EXPECT_EQ(grid->serialize(), job.grid->serialize());
  ArtefactStore store(tmp.file("store"));
  auto map = store.read_map(*store.stored_key("map"), c.scenario);
  ASSERT_TRUE(map.ok()) << map.status().message();
  EXPECT_EQ(map->map->occupied(), job.map->occupied());
  EXPECT_EQ(map->grid->serialize(), job.grid->serialize());
  EXPECT_EQ(map->origin, job.origin);
  auto vs = store.read_visibility(*store.stored_key("visibility"), c.scenario.pois.size());
  ASSERT_TRUE(vs.ok()) << vs.status().message();
  ASSERT_EQ(vs->viewpoints.size(), job.viewpoints->viewpoints.size());
  for (std::size_t v = 0; v < vs->viewpoints.size(); ++v) {
    EXPECT_EQ(vs->viewpoints[v].sensor, job.viewpoints->viewpoints[v].sensor);
    EXPECT_EQ(vs->viewpoints[v].sees, job.viewpoints->viewpoints[v].sees);
  }
  EXPECT_EQ(vs->matrix.nonzeros(), job.viewpoints->matrix.nonzeros());
  // The pockets' cells (map.png's "reachable on the grid, not by the car") come back too.
  visibility::ViewpointSet pockets = *vs;
  pockets.pocket_cells = {3, 17, 42};
  ASSERT_TRUE(store.write_visibility("pockets", pockets).ok());
  auto back = store.read_visibility("pockets", c.scenario.pois.size());
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->pocket_cells, pockets.pocket_cells);
  // A cut grid file is an error naming it, never a crash.
  const std::string cut = job.grid->serialize().substr(0, 100);
  auto bad = density::NavigabilityGrid::deserialize(cut, "cut.grid");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("cut.grid"), std::string::npos);
}

/// Cancelled from another thread once the search has a drivable tour (its refinement on real
/// arcs has begun): the best plan so far comes back with status cancelled, a complete drive
/// from the start and back. (Before that the search's tours are on lower bounds only; a cancel
/// then gives StatusCode::kCancelled, tested in test_plan.)
TEST(StagesCancel, APlanCancelledFromAnotherThreadReturnsItsBestTour) {
  test::TempDir tmp;
  Case c = district_case(tmp, 2, 40);
  PlannerOptions o;
  o.tour_seconds = 120.0;
  o.refine_arcs = 1'000'000;  // far more than the cancel lets it plan
  Planner planner(c.scenario, o);
  std::atomic<bool> in_rounds{false};
  planner.set_progress_report([&](const ProgressReport& r) {
    // "real arcs, best C" once the refinement has evaluated its first tour (C > 0, finite).
    if (r.stage == "tour" && r.detail.rfind("real arcs, best ", 0) == 0 &&
        r.detail != "real arcs, best 0.0" && r.detail.find("inf") == std::string::npos)
      in_rounds = true;
    return true;
  });
  std::thread button([&] {
    while (!in_rounds) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    planner.cancel();
  });
  auto plan = planner.plan(c.scan);
  button.join();
  ASSERT_TRUE(plan.ok()) << plan.status().message();
  EXPECT_EQ(plan->tour_status, tour::TourStatus::kCancelled);
  ASSERT_FALSE(plan->stops.empty());
  EXPECT_EQ(plan->legs.size(), plan->stops.size() + 1);
  ASSERT_FALSE(plan->drive.empty());
  EXPECT_NEAR(plan->drive.front().x, plan->drive.back().x, 1e-6);
  EXPECT_NEAR(plan->drive.front().y, plan->drive.back().y, 1e-6);
  EXPECT_GT(plan->cost, 0.0);
  EXPECT_NE(plan->summary().brief_report().find("cancelled"), std::string::npos);
  // Its files are written as any plan's.
  EXPECT_TRUE(io::write_plan(*plan, *planner.job(), tmp.file("out"), io::Overwrite::kNo).ok());
}

}  // namespace
}  // namespace scantour::planner

namespace scantour::planner {
namespace {

/// Rewrites `stage`'s manifest so that it lists `file` with these bytes (as a store damaged
/// in agreement with its manifest would be), and writes them.
void forge(const std::string& store, const std::string& stage, const std::string& file,
           const std::string& bytes) {
  const std::string mpath = store + "/" + stage + "/manifest.json";
  auto m = nlohmann::json::parse(test::read_bytes(mpath));
  m["files"][file] = {{"bytes", bytes.size()}, {"fnv1a64", Hasher().bytes(bytes).hex()}};
  test::write_bytes(mpath, m.dump(1));
  test::write_bytes(store + "/" + stage + "/" + file, bytes);
}

/// Cut and flipped stage files whose manifests agree with them: every read gives a value or
/// an error naming the file, never a crash or a read past the end (ASan checks the latter).
TEST(StoredStages, CutOrFlippedStageFilesAreRefusedByNameNeverACrash) {
  test::TempDir tmp;
  Case c = bundled_cases()[1];  // cross room, drive-by: every stage is stored
  const std::string store = tmp.file("store");
  Planner p(c.scenario, options_for(c, store));
  ASSERT_TRUE(p.plan(c.scan).ok());
  ArtefactStore s(store);
  struct File {
    std::string stage, name;
  };
  const std::vector<File> files = {{"map", "navigability.grid"},
                                   {"visibility", "viewpoints.bin"},
                                   {"pass_by", "pass_by.bin"},
                                   {"arcs", "arcs.bin"}};
  Rng rng(3);
  for (const File& f : files) {
    const std::string good = test::read_bytes(store + "/" + f.stage + "/" + f.name);
    const std::string key = *s.stored_key(f.stage);
    auto read = [&]() -> Status {
      if (f.stage == "map") return s.read_map(key, c.scenario).status();
      if (f.stage == "visibility") return s.read_visibility(key, c.scenario.pois.size()).status();
      if (f.stage == "pass_by") return s.read_pass_by(key).status();
      return s.read_arcs(key).status();
    };
    std::size_t refused = 0, tries = 0;
    for (std::size_t len = 0; len < good.size(); len += 1 + good.size() / 97) {
      forge(store, f.stage, f.name, good.substr(0, len));
      const Status st = read();
      ++tries;
      if (!st.ok()) {
        ++refused;
        EXPECT_NE(st.message().find(f.name), std::string::npos) << st.message();
      }
    }
    EXPECT_EQ(refused, tries) << f.name << ": every cut is refused";
    for (int k = 0; k < 60; ++k) {
      std::string bad = good;
      bad[rng.below(bad.size())] ^= static_cast<char>(1 + rng.below(255));
      forge(store, f.stage, f.name, bad);
      const Status st = read();  // a value or an error: both fine, a crash is not
      if (!st.ok()) {
        EXPECT_FALSE(st.message().empty());
      }
    }
    forge(store, f.stage, f.name, good);
    EXPECT_TRUE(read().ok()) << f.name;
  }
}

}  // namespace
}  // namespace scantour::planner
