#pragma once
// OcclusionQuery: "is there anything between these two points?", asked of the occupied voxels
// of an OccupancyMap. The interface keeps Embree out of every other layer; a voxel ray-marcher
// implements the same contract and serves as the reference in tests.

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "scantour/core/geometry.hpp"
#include "scantour/core/status.hpp"
#include "scantour/density/occupancy_map.hpp"

namespace scantour::visibility {

/// A straight segment in the map's local frame.
struct Segment {
  Vec3f from = Vec3f::Zero();
  Vec3f to = Vec3f::Zero();
  /// m: occupied voxels closer than this to `to` do not block the segment (a sight line that
  /// reaches the surface a POI stands on: sensor.surface_tolerance). 0: every voxel counts.
  float tolerance = 0.0f;
};

/// Contract, for every implementation:
/// - out[i] = 1 when some occupied voxel (a closed axis-aligned cube of the map's resolution)
///   meets segment i between `from` and `to` (the voxels holding `from` and `to` count); else 0.
///   Segments that touch a voxel only at a face, edge or corner may go either way: two exact
///   implementations can differ on such grazing segments.
/// - With a tolerance t > 0: voxels whose distance (closed cube to point) to `to` is below t
///   are left out, for that segment only; every other voxel it meets counts as above. Every
///   implementation walks the last t + one voxel diagonal of such a segment voxel by voxel
///   with the same code (voxel_dda.hpp), so they apply the rule alike.
/// - A segment with a non-finite end is never traced; it is reported occluded (1), so that a
///   bad input can never make something look visible. A zero-length segment is occluded only
///   when its point lies in an occupied voxel.
/// - What it does not do: no range limit, no field of view, no shortening of the segment: the
///   caller decides where a segment ends (visibility::sight_lines ends it outside the voxel of
///   a POI on a surface).
/// - out.size() must equal segments.size().
/// - Thread safety: occluded() may be called from several threads at once.
class OcclusionQuery {
 public:
  virtual ~OcclusionQuery() = default;
  virtual void occluded(std::span<const Segment> segments, std::span<std::uint8_t> out) const = 0;
  virtual std::string name() const = 0;
};

/// The reference: 3-D DDA voxel traversal (Amanatides and Woo) over a hash set of the occupied
/// voxels. Exact up to grazing segments; several times slower than Embree.
std::unique_ptr<OcclusionQuery> make_voxel_march(const density::OccupancyMap& map);

/// The first occupied voxel the segment meets, walking from `from` (its own voxel first) to
/// `to`, by the same voxel march (leaving out those its tolerance excuses); nullopt when it
/// meets none or an end is not finite. For
/// reports ("blocked by what and where") and tests: O(voxels crossed x log occupied).
std::optional<density::VoxelIndex> first_occupied_voxel(const density::OccupancyMap& map,
                                                        const Segment& segment);

enum class EmbreeGeometry {
  kExposedQuads,  ///< the voxel faces that have no occupied neighbour, as quads
  kUserBoxes,     ///< one user-geometry box per occupied voxel (least memory)
};

struct EmbreeOptions {
  EmbreeGeometry geometry = EmbreeGeometry::kExposedQuads;
  int build_threads = 2;
  /// Exposed quads: merge coplanar exposed faces into rectangles (runs along one in-plane
  /// axis, then equal runs along the other). The rectangles cover exactly the faces' union, so
  /// only grazing segments can be answered differently; a city district's 8 million faces
  /// become about 0.5 million rectangles (much less memory and BVH build time). False: one
  /// quad per face.
  bool merge_faces = true;
};

/// Embree 3 over the occupied voxels. Fails with the message of Embree's error callback.
Result<std::unique_ptr<OcclusionQuery>> make_embree_occlusion(const density::OccupancyMap& map,
                                                              const EmbreeOptions& options = {});

}  // namespace scantour::visibility
