#pragma once
// OccupancyMap: the scan as an OctoMap occupancy octree (the paper's occupancy density). OctoMap
// stays behind this header; what the other layers see is a sorted set of occupied voxels.
//
// Voxel (i, j, k) is the cube [i r, (i+1) r) x [j r, (j+1) r) x [k r, (k+1) r) of the local
// frame (r = resolution), which is exactly OctoMap's key grid at full depth. OctoMap's 16-bit
// keys span +-32768 voxels (+-3276.8 m at 0.1 m) around the local origin.

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "scantour/core/geometry.hpp"
#include "scantour/core/status.hpp"

namespace scantour::density {

struct VoxelIndex {
  std::int32_t x = 0, y = 0, z = 0;
  friend bool operator==(const VoxelIndex&, const VoxelIndex&) = default;
};

/// Packs a voxel index into 64 bits (21 bits per axis, offset), so that sorted keys group
/// voxels by column (x, then y) and, inside a column, from the bottom up.
std::uint64_t pack(const VoxelIndex& v);
VoxelIndex unpack(std::uint64_t key);

/// Limits for reading an OctoMap .bt file. A pruned occupied leaf at depth d stands for
/// 8^(16-d) voxels, so a few bytes can describe a tree of 2^48 voxels; the voxels are counted
/// before any is made, and a tree above the limit is refused.
struct BtReadOptions {
  /// The most occupied voxels the tree may expand to. Unset: bt_voxel_budget(file size).
  /// The scenario key map.max_voxels (docs/formats.md).
  std::optional<std::uint64_t> max_voxels;
};

/// The default voxel budget of a .bt file of `file_bytes` bytes: max(kBtMinVoxels,
/// kBtVoxelsPerByte x file_bytes), at most kBtMaxVoxels. An unpruned tree holds at most 4 voxels
/// per byte (2 bytes per node of the last inner level, 8 children); OctoMap's own maps of real
/// scans hold about 1 (fr079: 185,673 voxels in 208,986 bytes).
inline constexpr std::uint64_t kBtMinVoxels = std::uint64_t{1} << 22;  // 4,194,304: 32 MB
inline constexpr std::uint64_t kBtVoxelsPerByte = 64;
/// The most voxels any .bt tree may expand to, whatever the file's size or map.max_voxels
/// says (MapParams::kMaxVoxelsCap): 2^26, whose keys take 512 MiB; the map stages after it
/// stay under 4 GB. bt_voxel_budget is at most this.
inline constexpr std::uint64_t kBtMaxVoxels = std::uint64_t{1} << 26;
std::uint64_t bt_voxel_budget(std::uint64_t file_bytes);

class OccupancyMap {
 public:
  enum class Cell : std::uint8_t { kUnknown, kFree, kOccupied };

  /// Marks the voxel of every point occupied (no free space is known). Fast: for merged maps.
  static Result<OccupancyMap> from_points(std::span<const Vec3f> points, double resolution);
  /// Full ray insertion from one sensor origin (OctoMap's insertPointCloud, discretised):
  /// voxels along each ray become free, end points occupied. Slow; for single scans.
  /// max_range < 0: unlimited.
  static Result<OccupancyMap> from_rays(std::span<const Vec3f> points, const Vec3f& sensor_origin,
                                        double resolution, double max_range = -1.0);
  /// Reads an OctoMap binary file (.bt) after checking its header and walking its node stream
  /// (OctoMap's own reader trusts its input: no depth limit, late stream checks). The occupied
  /// voxels the tree expands to are counted first and refused beyond the voxel limit (see
  /// BtReadOptions). Memory: the OctoMap tree (about 50 bytes a node, at most 4 nodes per byte
  /// of the file) plus 8 bytes per occupied voxel.
  static Result<OccupancyMap> read_bt(const std::string& path, const BtReadOptions& opt = {});

  OccupancyMap(OccupancyMap&&) noexcept;
  OccupancyMap& operator=(OccupancyMap&&) noexcept;
  ~OccupancyMap();

  /// The octree as an OctoMap .bt file.
  std::string to_bt() const;

  double resolution() const;
  /// Occupied voxels at full resolution (pruned nodes expanded), as packed keys, sorted.
  const std::vector<std::uint64_t>& occupied() const;
  bool is_occupied(const VoxelIndex& v) const;
  /// State of the voxel holding a local point (unknown outside the octree's range).
  Cell query(const Vec3d& local) const;
  /// True when the map knows free space (rays or a .bt file), not only occupied cells.
  bool knows_free_space() const;
  /// Bounds of the occupied voxels (local frame, voxel faces).
  Box3d occupied_bounds() const;
  VoxelIndex voxel_of(const Vec3d& local) const;
  Vec3d center_of(const VoxelIndex& v) const;
  /// Bytes the octree holds (OctoMap's memoryUsage()).
  std::size_t octree_bytes() const;
  std::size_t num_octree_nodes() const;

 private:
  struct Impl;
  explicit OccupancyMap(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Checks an OctoMap .bt file without OctoMap: header lines (id, size and res exactly once
/// each, every value a whole number or decimal, nothing else but comments), then a walk over
/// the node stream (depth at most 16, every byte present, node count as the header says).
/// Exposed for tests.
Status check_bt_bytes(const std::string& bytes, const std::string& name);

}  // namespace scantour::density
