#include <cmath>
#include <cstdlib>
#include <optional>
#include <unordered_set>

#include "scantour/visibility/occlusion.hpp"
#include "voxel_dda.hpp"

namespace scantour::visibility {
namespace {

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
    return detail::first_blocking(
               s, res_,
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
  return detail::first_blocking(
      segment, map.resolution(), [&map](std::int64_t x, std::int64_t y, std::int64_t z) {
        return map.is_occupied({static_cast<std::int32_t>(x), static_cast<std::int32_t>(y),
                                static_cast<std::int32_t>(z)});
      });
}

}  // namespace scantour::visibility
