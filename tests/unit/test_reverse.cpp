// vehicle.max_reverse end to end: the street junction of KITTI 00 with 20 POIs, planned in stops
// and in drive mode with a limit of 10 m, every reverse stretch of every leg measured on the
// plan's drive (the smoothed poses the plan writes), apart from the planner's own code.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "scantour/io/scenario_io.hpp"
#include "scantour/planner/planner.hpp"

namespace scantour {
namespace {

struct Stretches {
  double reversed = 0.0;  ///< m driven in reverse over the whole drive
  double longest = 0.0;   ///< m, the longest stretch within a leg
  /// m, the longest run of reverse poses over the whole drive, across leg ends (a pass-by in
  /// drive mode, where the car does not stop, or a stop).
  double longest_across_legs = 0.0;
  std::size_t legs = 0, stretches = 0;
};

/// Every reverse stretch of every leg: the summed chords between consecutive poses marked
/// reverse (a pose's mark is the gear of the step ending at it), restarted at each leg's start.
Stretches measure(const Plan& p) {
  Stretches s;
  s.legs = p.legs.size();
  double across = 0.0;
  for (std::size_t i = 1; i < p.drive.size(); ++i) {
    if (!p.drive[i].reverse) {
      across = 0.0;
      continue;
    }
    across += std::hypot(p.drive[i].x - p.drive[i - 1].x, p.drive[i].y - p.drive[i - 1].y);
    s.longest_across_legs = std::max(s.longest_across_legs, across);
  }
  for (const PlanLeg& leg : p.legs) {
    double run = 0.0;
    for (std::size_t i = std::max<std::size_t>(leg.first_pose, 1); i <= leg.last_pose; ++i) {
      if (!p.drive[i].reverse) {
        run = 0.0;
        continue;
      }
      if (run == 0.0) ++s.stretches;
      const double d = std::hypot(p.drive[i].x - p.drive[i - 1].x, p.drive[i].y - p.drive[i - 1].y);
      run += d;
      s.reversed += d;
      s.longest = std::max(s.longest, run);
    }
  }
  return s;
}

struct Mode {
  const char* name;
  ObserveMode observe;
};

class KittiReverse : public ::testing::TestWithParam<Mode> {};

TEST_P(KittiReverse, MaxReverseTenLeavesNoStretchOverTenMetres) {
  const std::string scan =
      std::string(SCANTOUR_SHARED_DIR) + "/data/real/kitti00/frames0-5_merged_voxel10cm.pcd";
  if (!std::filesystem::exists(scan)) GTEST_SKIP() << scan << " is absent (../shared)";
  auto sc = io::read_scenario(std::string(SCANTOUR_SOURCE_DIR) +
                              "/tests/data/kitti00-20pois.scenario.yaml");
  ASSERT_TRUE(sc.ok()) << sc.status().message();
  ASSERT_EQ(sc->pois.size(), 20u);
  PlannerOptions po;
  po.observe = GetParam().observe;
  po.prove_seconds = 2.0;  // the proof is not what is tested
  po.tour_seconds = 120.0;  // room for a loaded machine: a tour must come out
  auto run = [&](std::optional<double> limit) {
    Scenario s = *sc;
    s.vehicle.max_reverse = limit;
    Planner planner(s, po);
    auto plan = planner.plan(scan);
    EXPECT_TRUE(plan.ok()) << plan.status().message();
    return plan.ok() ? std::optional<Plan>(std::move(plan).value()) : std::nullopt;
  };
  const auto before = run(std::nullopt);
  const auto after = run(10.0);
  ASSERT_TRUE(before && after);
  ASSERT_GE(after->stops.size() + after->pass_by.size(), 2u);
  const Stretches b = measure(*before), a = measure(*after);
  std::printf(
      "%s: %.1f of %.1f m in reverse, longest stretch %.1f m (%.1f across legs); "
      "max_reverse 10: %.1f of %.1f m, longest %.1f m (%.1f across legs), %zu legs\n",
      GetParam().name, b.reversed, before->length, b.longest, b.longest_across_legs, a.reversed,
      after->length, a.longest, a.longest_across_legs, a.legs);
  EXPECT_LE(a.longest, 10.0 + 1e-6);
  EXPECT_EQ(after->unobserved.size(), before->unobserved.size())
      << "the limit should cost drive, not POIs, on this street";
  // A limit the unlimited plan breaks, so that the check can fail: half its longest stretch.
  ASSERT_GT(b.longest, 0.5) << "the unlimited plan should reverse somewhere";
  const double tight = std::min(10.0, 0.5 * b.longest);
  const auto limited = run(tight);
  ASSERT_TRUE(limited);
  const Stretches t = measure(*limited);
  std::printf(
      "%s: max_reverse %.2f: %.1f of %.1f m in reverse, longest %.2f m (%.2f across legs)\n",
      GetParam().name, tight, t.reversed, limited->length, t.longest, t.longest_across_legs);
  EXPECT_LE(t.longest, tight + 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Shared, KittiReverse,
                         ::testing::Values(Mode{"stops", ObserveMode::kStops},
                                           Mode{"drive", ObserveMode::kDrive}),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

}  // namespace
}  // namespace scantour
