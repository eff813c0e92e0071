// The sight lines a POI is judged by (viewpoints.hpp's sight_lines) and the enclosed-POI test.

#include <cmath>

#include "scantour/visibility/viewpoints.hpp"

namespace scantour::visibility {

int sight_lines(const Vec3d& eye, const Vec3d& poi, double res, bool poi_voxel_occupied,
                double surface_tolerance, Segment out[2]) {
  if (!poi_voxel_occupied || !eye.allFinite() || !poi.allFinite()) {
    out[0] = {eye.cast<float>(), poi.cast<float>(),
              poi_voxel_occupied ? 0.0f : static_cast<float>(surface_tolerance)};
    return 1;
  }
  const Vec3d lo = (poi / res).array().floor().matrix() * res;
  const Vec3d hi = lo + Vec3d::Constant(res);
  const double stop = res / 64.0;
  // (1) The point of the (convex) voxel nearest the eye: the segment to it meets the voxel
  // only there, on a face (edge, corner) facing the eye.
  const Vec3d near = eye.cwiseMax(lo).cwiseMin(hi);
  const Vec3d d = near - eye;
  const double len = d.norm();
  if (len <= stop) {
    out[0] = {eye.cast<float>(), eye.cast<float>()};
    return 1;
  }
  out[0] = {eye.cast<float>(), Vec3d(eye + d * ((len - stop) / len)).cast<float>()};
  // (2) Towards the POI, to where the line enters its voxel (slabs: the last entry).
  const Vec3d e = poi - eye;
  double t_in = 0.0;
  for (int k = 0; k < 3; ++k) {
    if (e[k] == 0.0) continue;
    const double ta = (lo[k] - eye[k]) / e[k], tb = (hi[k] - eye[k]) / e[k];
    t_in = std::max(t_in, std::min(ta, tb));
  }
  const double t_end = std::max(0.0, t_in - stop / e.norm());
  out[1] = {eye.cast<float>(), Vec3d(eye + e * t_end).cast<float>()};
  return 2;
}

Segment sight_line(const Vec3d& eye, const Vec3d& poi, double res, bool poi_voxel_occupied,
                   double surface_tolerance) {
  Segment s[2];
  sight_lines(eye, poi, res, poi_voxel_occupied, surface_tolerance, s);
  return s[0];
}

bool poi_enclosed(const density::OccupancyMap& map, const Vec3d& poi) {
  if (!poi.allFinite()) return false;
  const density::VoxelIndex v = map.voxel_of(poi);
  if (!map.is_occupied(v)) return false;
  constexpr int kFace[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const auto& f : kFace)
    if (!map.is_occupied({v.x + f[0], v.y + f[1], v.z + f[2]})) return false;
  return true;
}

}  // namespace scantour::visibility
