#pragma once
// The two synthetic benchmark scenes of Gehrung et al. (cross room, nine rooms), known
// analytically: every solid is an axis-aligned box standing on the floor plane z = 0. The
// generator samples their surfaces into a point cloud; tests ask the analytic boxes what is
// visible from where.

#include <cstdint>
#include <string>
#include <vector>

#include "scantour/core/geometry.hpp"
#include "scantour/core/scenario.hpp"
#include "scantour/core/status.hpp"

namespace scantour::synthetic {

enum class SolidKind { kOuterWall, kInnerWall, kObstacle };
const char* to_string(SolidKind k);

struct Solid {
  SolidKind kind;
  std::string name;
  Box3d box;
};

struct SamplingParams {
  double wall_spacing = 0.05;  ///< m, one point per stratum of this edge on walls/obstacles
  double floor_spacing = 0.1;  ///< m, on the floor
  double noise_sigma = 0.005;  ///< m, Gaussian noise along the surface normal (clipped at 3 sigma)
};

struct Scene {
  std::string name;
  std::string description;
  Box3d interior;  ///< the drivable room inside the outer walls; z from 0 to the wall height
  std::vector<Solid> solids;
  Scenario scenario;
  SamplingParams sampling;
  std::uint64_t seed = 1;
};

/// Scene A: a closed room holding a "+" of two crossing walls, a POI in each inner corner of
/// the cross, and the start behind a screen that hides every POI.
Scene cross_room();
/// Scene B: a room cut into 3 x 3 sections by walls that stop 3 m short of the outer walls;
/// a POI in every outer section; a screen in the northern section so that no position along
/// the northern wall sees two POIs.
Scene nine_rooms();

std::vector<std::string> scene_names();
Result<Scene> scene_by_name(const std::string& name);

/// True if the segment from a to b passes through a solid: marched in steps of `step` metres
/// (the reference check of the tests; the end points themselves are not tested).
bool segment_blocked_marched(const Scene& scene, const Vec3d& a, const Vec3d& b,
                             double step = 0.005);
/// The same question answered exactly by slab intersection with every box.
bool segment_blocked(const Scene& scene, const Vec3d& a, const Vec3d& b);
/// True if p lies inside a solid (or outside the interior).
bool inside_solid(const Scene& scene, const Vec3d& p);

/// Samples the visible surfaces (floor, walls, obstacles; no ceiling) of the scene.
/// Deterministic: the same scene gives the same points, bit for bit.
std::vector<Vec3f> sample_surfaces(const Scene& scene);

}  // namespace scantour::synthetic
