#pragma once
// The map job on a bundled synthetic scene, for the tests of the layers it feeds (density,
// visibility): the scene's scan and scenario as datasets/ holds them.

#include <gtest/gtest.h>

#include <string>
#include <utility>

#include "scantour/io/scenario_io.hpp"
#include "scantour/planner/map_job.hpp"
#include "scantour/synthetic/scenes.hpp"
#include "test_helpers.hpp"

namespace scantour::test {

inline planner::MapJob run_scene(const synthetic::Scene& scene) {
  auto sc = io::read_scenario(dataset(scene.name + ".scenario.yaml"));
  EXPECT_TRUE(sc.ok()) << sc.status().message();
  auto job = planner::run_map_job(dataset(scene.name + ".ply"), *sc, {});
  EXPECT_TRUE(job.ok()) << job.status().message();
  return std::move(job).value();
}

}  // namespace scantour::test
