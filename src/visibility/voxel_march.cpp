#include <cmath>
#include <cstdlib>
#include <optional>
#include <unordered_set>

#include "scantour/visibility/occlusion.hpp"

namespace scantour::visibility {
namespace {

/// 3-D DDA (Amanatides and Woo) over the voxels a finite segment meets, from the voxel of
/// `from` on; stops at the first voxel for which `hit` is true and returns it. The voxels are
/// visited in the order the segment meets them.
template <class Hit>
std::optional<density::VoxelIndex> march(const Segment& s, double res, Hit&& hit) {
  const Vec3d a = s.from.cast<double>() / res, b = s.to.cast<double>() / res;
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

class VoxelMarch final : public OcclusionQuery {
 public:
  explicit VoxelMarch(const density::OccupancyMap& map)
      : res_(map.resolution()), occupied_(map.occupied().begin(), map.occupied().end()) {}

  std::string name() const override { return "voxel-march"; }

  void occluded(std::span<const Segment> segs, std::span<std::uint8_t> out) const override {
    for (std::size_t i = 0; i < segs.size(); ++i) out[i] = trace(segs[i]);
  }

 private:
  bool occ(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return occupied_.count(
               density::pack({static_cast<std::int32_t>(x), static_cast<std::int32_t>(y),
                              static_cast<std::int32_t>(z)})) != 0;
  }

  std::uint8_t trace(const Segment& s) const {
    if (!s.from.allFinite() || !s.to.allFinite()) return 1;
    return march(s, res_,
                 [this](std::int64_t x, std::int64_t y, std::int64_t z) { return occ(x, y, z); })
               ? 1
               : 0;
  }

  double res_;
  std::unordered_set<std::uint64_t> occupied_;
};

}  // namespace

std::unique_ptr<OcclusionQuery> make_voxel_march(const density::OccupancyMap& map) {
  return std::make_unique<VoxelMarch>(map);
}

std::optional<density::VoxelIndex> first_occupied_voxel(const density::OccupancyMap& map,
                                                        const Segment& segment) {
  if (!segment.from.allFinite() || !segment.to.allFinite()) return std::nullopt;
  return march(segment, map.resolution(), [&map](std::int64_t x, std::int64_t y, std::int64_t z) {
    return map.is_occupied(
        {static_cast<std::int32_t>(x), static_cast<std::int32_t>(y), static_cast<std::int32_t>(z)});
  });
}

}  // namespace scantour::visibility
