#pragma once
// The voxel walk both occlusion queries share (internal to visibility/): the 3-D DDA over the
// voxels a segment meets, and the surface tolerance's rule of which occupied voxels a segment
// may meet near its end (OcclusionQuery's contract, Segment::tolerance).

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <optional>

#include "scantour/density/occupancy_map.hpp"
#include "scantour/visibility/occlusion.hpp"

namespace scantour::visibility::detail {

/// 3-D DDA (Amanatides and Woo) over the voxels a finite segment meets, from the voxel of
/// `from` on; stops at the first voxel for which `hit` is true and returns it. The voxels are
/// visited in the order the segment meets them.
template <class Hit>
std::optional<density::VoxelIndex> march(const Vec3f& from, const Vec3f& to, double res,
                                         Hit&& hit) {
  const Vec3d a = from.cast<double>() / res, b = to.cast<double>() / res;
  std::int64_t v[3], last[3], step[3];
  double tmax[3], tdelta[3];
  const Vec3d d = b - a;
  for (int k = 0; k < 3; ++k) {
    v[k] = static_cast<std::int64_t>(std::floor(a[k]));
    last[k] = static_cast<std::int64_t>(std::floor(b[k]));
    if (d[k] > 0) {
      step[k] = 1;
      tdelta[k] = 1.0 / d[k];
      tmax[k] = (static_cast<double>(v[k]) + 1.0 - a[k]) / d[k];
    } else if (d[k] < 0) {
      step[k] = -1;
      tdelta[k] = -1.0 / d[k];
      tmax[k] = (a[k] - static_cast<double>(v[k])) / -d[k];
    } else {
      step[k] = 0;
      tdelta[k] = INFINITY;
      tmax[k] = INFINITY;
    }
  }
  // At most |dx| + |dy| + |dz| + 1 voxels lie on the segment.
  const std::int64_t max_steps =
      std::llabs(last[0] - v[0]) + std::llabs(last[1] - v[1]) + std::llabs(last[2] - v[2]) + 1;
  for (std::int64_t n = 0; n < max_steps; ++n) {
    if (hit(v[0], v[1], v[2]))
      return density::VoxelIndex{static_cast<std::int32_t>(v[0]), static_cast<std::int32_t>(v[1]),
                                 static_cast<std::int32_t>(v[2])};
    int k = tmax[0] < tmax[1] ? (tmax[0] < tmax[2] ? 0 : 2) : (tmax[1] < tmax[2] ? 1 : 2);
    if (tmax[k] > 1.0) break;
    v[k] += step[k];
    tmax[k] += tdelta[k];
  }
  return std::nullopt;
}

/// The voxel (x, y, z) of edge `res` (a closed cube) lies closer than `tol` to point `p`: an
/// occupied voxel there does not block the segment ending at p (tol 0: none is tolerated).
inline bool tolerated(std::int64_t x, std::int64_t y, std::int64_t z, double res, const Vec3f& p,
                      float tol) {
  if (!(tol > 0.0f)) return false;
  const std::int64_t v[3] = {x, y, z};
  double d2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double lo = static_cast<double>(v[k]) * res, hi = lo + res, q = p[k];
    const double e = q < lo ? lo - q : (q > hi ? q - hi : 0.0);
    d2 += e * e;
  }
  return d2 < static_cast<double>(tol) * static_cast<double>(tol);
}

/// The first occupied voxel (`occupied(x, y, z)`) the segment meets that the tolerance of its
/// end does not excuse, walking from `from` to `to` (its own voxel first).
template <class Occupied>
std::optional<density::VoxelIndex> first_blocking(const Segment& s, double res,
                                                  Occupied&& occupied) {
  return march(s.from, s.to, res, [&](std::int64_t x, std::int64_t y, std::int64_t z) {
    return occupied(x, y, z) && !tolerated(x, y, z, res, s.to, s.tolerance);
  });
}

/// Where a segment with a tolerance may be handed to a faster query without it: the points of
/// the segment farther than tolerance + a voxel's diagonal (and a 64th of a voxel for the
/// rounding) from `to` lie in no voxel the tolerance excuses. The fraction of the segment (from
/// `from`) up to there; 0 when the whole segment is that close.
inline float untolerated_fraction(const Segment& s, double res) {
  if (!(s.tolerance > 0.0f)) return 1.0f;
  const double len = (s.to - s.from).cast<double>().norm();
  const double near = static_cast<double>(s.tolerance) + res * (std::sqrt(3.0) + 1.0 / 64.0);
  if (!(len > near)) return 0.0f;
  return static_cast<float>((len - near) / len);
}

}  // namespace scantour::visibility::detail
