// The only translation unit of scantour that includes OctoMap.

#include "scantour/density/occupancy_map.hpp"

#include <fcntl.h>
#include <octomap/OcTree.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <mutex>
#include <sstream>

#include "scantour/core/input_file.hpp"
#include "scantour/core/radix_sort.hpp"
#include "scantour/core/scenario.hpp"

namespace scantour::density {
namespace {

constexpr std::int64_t kOffset = std::int64_t{1} << 20;
constexpr std::uint64_t kMask = (std::uint64_t{1} << 21) - 1;
constexpr int kTreeDepth = 16;
constexpr std::int32_t kKeyOffset = 32768;  // OctoMap's key of coordinate 0

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

/// Debian's OctoMap prints progress on stderr, through std::cerr and through fprintf, while it
/// reads and writes trees. scantour reports for itself, so for the length of such a call
/// standard error goes to /dev/null. (This touches the process's file descriptor 2: a library
/// user's own stderr output from another thread during that call is lost too.)
class QuietCerr {
 public:
  QuietCerr() : old_(std::cerr.rdbuf(&sink_)) {
    std::fflush(stderr);
    saved_fd_ = ::dup(2);
    const int null_fd = ::open("/dev/null", O_WRONLY);
    if (saved_fd_ >= 0 && null_fd >= 0) ::dup2(null_fd, 2);
    if (null_fd >= 0) ::close(null_fd);
  }
  ~QuietCerr() {
    std::fflush(stderr);
    if (saved_fd_ >= 0) {
      ::dup2(saved_fd_, 2);
      ::close(saved_fd_);
    }
    std::cerr.rdbuf(old_);
  }
  QuietCerr(const QuietCerr&) = delete;
  QuietCerr& operator=(const QuietCerr&) = delete;

 private:
  struct Sink : std::streambuf {
    int overflow(int c) override { return c; }
  } sink_;
  std::streambuf* old_;
  int saved_fd_ = -1;
};

/// check_bt_bytes, giving the header's resolution too.
Status check_bt(const std::string& b, const std::string& name, double& res);

}  // namespace

std::uint64_t pack(const VoxelIndex& v) {
  return (static_cast<std::uint64_t>(v.x + kOffset) << 42) |
         (static_cast<std::uint64_t>(v.y + kOffset) << 21) |
         static_cast<std::uint64_t>(v.z + kOffset);
}

VoxelIndex unpack(std::uint64_t k) {
  return {static_cast<std::int32_t>(static_cast<std::int64_t>((k >> 42) & kMask) - kOffset),
          static_cast<std::int32_t>(static_cast<std::int64_t>((k >> 21) & kMask) - kOffset),
          static_cast<std::int32_t>(static_cast<std::int64_t>(k & kMask) - kOffset)};
}

struct OccupancyMap::Impl {
  explicit Impl(double res) : tree(res) {}
  octomap::OcTree tree;
  bool free_known = false;
  std::vector<std::uint64_t> occupied;
  /// A map made from points keeps only `occupied` until something asks for the OctoMap tree
  /// (a .bt file, a query, its size): the map stage of a plan never does.
  bool tree_built = true;
  std::once_flag tree_once;
  /// Made from points: every leaf an occupied voxel at full depth (set once, never changed).
  bool from_points = false;

  /// The tree of a map made from points: every occupied voxel a leaf at full depth, updated
  /// once as a hit (its log-odds the sensor model's hit value), inner nodes the maximum of their
  /// children, nothing pruned: the tree that updateNode(key, true, lazy) for each voxel and
  /// updateInnerOccupancy() build, without the search updateNode makes first.
  void ensure_tree() {
    std::call_once(tree_once, [this] {
      if (tree_built) return;
      const float hit = tree.getProbHitLog();
      for (std::uint64_t k : occupied) {
        const VoxelIndex v = unpack(k);
        const octomap::OcTreeKey key(static_cast<octomap::key_type>(v.x + kKeyOffset),
                                     static_cast<octomap::key_type>(v.y + kKeyOffset),
                                     static_cast<octomap::key_type>(v.z + kKeyOffset));
        tree.setNodeValue(key, hit, /*lazy_eval=*/true);
      }
      tree.updateInnerOccupancy();
      tree_built = true;
    });
  }

  /// The occupied voxels the tree's leaves stand for (a pruned leaf at depth d covers
  /// 8^(16-d)), counted up to `limit` + 1 (more is not needed to refuse the tree), and the depth
  /// of the shallowest occupied leaf. O(leaves), nothing allocated.
  std::uint64_t count_occupied(std::uint64_t limit, int& shallowest) const {
    std::uint64_t total = 0;
    shallowest = kTreeDepth;
    for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
      if (!tree.isNodeOccupied(*it)) continue;
      const int depth = static_cast<int>(it.getDepth());
      shallowest = std::min(shallowest, depth);
      total += std::uint64_t{1} << (3 * (kTreeDepth - depth));  // at most 2^48: no overflow
      if (total > limit) return limit + 1;
    }
    return total;
  }

  /// Expands the occupied leaves into `occupied` (sorted). Only after count_occupied has said
  /// how many there are, which is what is reserved.
  void collect(std::uint64_t count) {
    occupied.clear();
    occupied.reserve(count);
    for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
      if (!tree.isNodeOccupied(*it)) continue;
      const octomap::OcTreeKey k = it.getKey();
      const std::int64_t span = std::int64_t{1} << (kTreeDepth - static_cast<int>(it.getDepth()));
      // A pruned leaf covers span^3 voxels; its key is that of its centre, so the block starts
      // span/2 below it.
      const std::int64_t half = span > 1 ? span / 2 : 0;
      std::int64_t base[3];
      for (int a = 0; a < 3; ++a) base[a] = std::int64_t{k[a]} - half - kKeyOffset;
      for (std::int64_t dx = 0; dx < span; ++dx)
        for (std::int64_t dy = 0; dy < span; ++dy)
          for (std::int64_t dz = 0; dz < span; ++dz)
            occupied.push_back(pack({static_cast<std::int32_t>(base[0] + dx),
                                     static_cast<std::int32_t>(base[1] + dy),
                                     static_cast<std::int32_t>(base[2] + dz)}));
    }
    std::sort(occupied.begin(), occupied.end());
  }
};

OccupancyMap::OccupancyMap(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
OccupancyMap::OccupancyMap(OccupancyMap&&) noexcept = default;
OccupancyMap& OccupancyMap::operator=(OccupancyMap&&) noexcept = default;
OccupancyMap::~OccupancyMap() = default;

namespace {
Status check_resolution(double res) {
  if (!std::isfinite(res) || res < 0.001 || res > 100.0)
    return Status::Invalid("octree resolution must be within [0.001, 100] m (got " + fmt(res) +
                           ")");
  return Status::Ok();
}

/// The .bt file OctoMap's writeBinaryConst writes for the tree of a map made from points (all
/// leaves occupied at full depth, nothing pruned), made from the voxels without the tree: the
/// header, then the nodes depth first, 2 bits per child (01 occupied leaf, 11 inner node, 00
/// none) in OctoMap's child order (index = x bit + 2 y bit + 4 z bit), which is the order of
/// the voxels' Morton codes. O(n) for the radix sort, O(16 n) for the walk.
std::string bt_of_voxels(const std::vector<std::uint64_t>& occupied, double resolution) {
  auto spread = [](std::uint64_t v) {  // the 16 bits of v to every third bit of 48
    std::uint64_t x = v & 0xffff;
    x = (x | (x << 16)) & 0x0000ff0000ffULL;
    x = (x | (x << 8)) & 0x00f00f00f00fULL;
    x = (x | (x << 4)) & 0x0c30c30c30c3ULL;
    x = (x | (x << 2)) & 0x249249249249ULL;
    return x;
  };
  std::vector<std::uint64_t> m;
  m.reserve(occupied.size());
  for (const std::uint64_t k : occupied) {
    const VoxelIndex v = unpack(k);
    m.push_back(spread(static_cast<std::uint64_t>(v.x + kKeyOffset)) |
                spread(static_cast<std::uint64_t>(v.y + kKeyOffset)) << 1 |
                spread(static_cast<std::uint64_t>(v.z + kKeyOffset)) << 2);
  }
  radix_sort(m, 3 * kTreeDepth);
  // Nodes: the root and, at every depth, the distinct prefixes of the codes.
  std::uint64_t nodes = 1;
  for (int d = 1; d <= kTreeDepth; ++d) {
    const int shift = 3 * (kTreeDepth - d);
    for (std::size_t i = 0; i < m.size(); ++i)
      nodes += i == 0 || (m[i] >> shift) != (m[i - 1] >> shift);
  }
  std::ostringstream head;
  head << "# Octomap OcTree binary file\n"
       << "# (feel free to add / change comments, but leave the first line as it is!)\n#\n"
       << "id OcTree\nsize " << nodes << "\nres " << resolution << "\ndata\n";
  std::string out = head.str();
  out.reserve(out.size() + 2 * (nodes - m.size()));
  // A node at depth d holds the codes [a, b); its children are the runs of equal digit d.
  auto write = [&](auto&& self, std::size_t a, std::size_t b, int d) -> void {
    const int shift = 3 * (kTreeDepth - 1 - d);
    const bool leaves = d + 1 == kTreeDepth;
    std::size_t start[9];
    std::fill(start, start + 9, b);
    for (std::size_t k = b; k-- > a;) start[(m[k] >> shift) & 7] = k;
    for (int c = 7; c >= 0; --c) start[c] = std::min(start[c], start[c + 1]);
    unsigned bits[2] = {0, 0};
    for (int c = 0; c < 8; ++c)
      if (start[c] < start[c + 1]) bits[c / 4] |= (leaves ? 2u : 3u) << (2 * (c % 4));
    out.push_back(static_cast<char>(bits[0]));
    out.push_back(static_cast<char>(bits[1]));
    if (leaves) return;
    for (int c = 0; c < 8; ++c)
      if (start[c] < start[c + 1]) self(self, start[c], start[c + 1], d + 1);
  };
  write(write, 0, m.size(), 0);
  return out;
}
}  // namespace

Result<OccupancyMap> OccupancyMap::from_points(std::span<const Vec3f> points, double resolution) {
  if (auto s = check_resolution(resolution); !s.ok()) return s;
  auto impl = std::make_unique<Impl>(resolution);
  std::vector<std::uint64_t> keys;
  keys.reserve(points.size() / 2);
  std::size_t outside = 0;
  for (const Vec3f& p : points) {
    octomap::OcTreeKey k;
    if (!p.allFinite() || !impl->tree.coordToKeyChecked(p.x(), p.y(), p.z(), k)) {
      ++outside;
      continue;
    }
    const std::uint64_t key =
        (static_cast<std::uint64_t>(k[0]) << 32) | (static_cast<std::uint64_t>(k[1]) << 16) | k[2];
    // Scans come in scan order: neighbouring points often share a voxel; dropping repeats
    // here halves the keys to sort (the set is the same).
    if (keys.empty() || keys.back() != key) keys.push_back(key);
  }
  // Sorted by x, then y, then z: the order of the packed keys, so `occupied` comes out sorted.
  if (outside > 0)
    return Status::Invalid(std::to_string(outside) + " points lie outside the octree's reach (+-" +
                           fmt(resolution * kKeyOffset) +
                           " m around the local origin at this resolution): crop or tile the scan");
  if (keys.empty()) return Status::Invalid("no points to build an occupancy map from");
  radix_sort(keys, 48);
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  // A voxel hit once is occupied (the hit log-odds is above the threshold), so the occupied
  // voxels are exactly the keys; the OctoMap tree is built from them when first needed.
  impl->occupied.reserve(keys.size());
  for (const std::uint64_t k : keys)
    impl->occupied.push_back(pack({static_cast<std::int32_t>(k >> 32) - kKeyOffset,
                                   static_cast<std::int32_t>((k >> 16) & 0xffff) - kKeyOffset,
                                   static_cast<std::int32_t>(k & 0xffff) - kKeyOffset}));
  impl->tree_built = false;
  impl->from_points = true;
  return OccupancyMap(std::move(impl));
}

Result<OccupancyMap> OccupancyMap::from_rays(std::span<const Vec3f> points, const Vec3f& origin,
                                             double resolution, double max_range) {
  if (auto s = check_resolution(resolution); !s.ok()) return s;
  if (!origin.allFinite()) return Status::Invalid("the sensor origin is not finite");
  auto impl = std::make_unique<Impl>(resolution);
  octomap::Pointcloud cloud;
  cloud.reserve(points.size());
  for (const Vec3f& p : points)
    if (p.allFinite()) cloud.push_back(p.x(), p.y(), p.z());
  if (cloud.size() == 0) return Status::Invalid("no points to build an occupancy map from");
  impl->tree.insertPointCloud(cloud, octomap::point3d(origin.x(), origin.y(), origin.z()),
                              max_range,
                              /*lazy_eval=*/false, /*discretize=*/true);
  impl->free_known = true;
  // Every occupied voxel holds the end point of a ray: at most as many as there are points.
  int shallowest = 0;
  impl->collect(impl->count_occupied(cloud.size(), shallowest));
  if (impl->occupied.empty()) return Status::Invalid("ray insertion left no occupied voxel");
  return OccupancyMap(std::move(impl));
}

std::uint64_t bt_voxel_budget(std::uint64_t file_bytes) {
  const std::uint64_t cap = std::numeric_limits<std::uint64_t>::max() / kBtVoxelsPerByte;
  return std::min(kBtMaxVoxels,
                  std::max(kBtMinVoxels, std::min(file_bytes, cap) * kBtVoxelsPerByte));
}
static_assert(kBtMaxVoxels == MapParams::kMaxVoxelsCap, "one voxel cap for the scenario and .bt");

Result<OccupancyMap> OccupancyMap::read_bt(const std::string& path, const BtReadOptions& opt) {
  auto read = read_input_file(path, "octree file");
  if (!read.ok()) return read.status();
  const std::string bytes = std::move(read).value();
  double res = 0.0;
  if (auto s = check_bt(bytes, path, res); !s.ok()) return s;
  // A user's map.max_voxels is checked against kBtMaxVoxels by the scenario; the planner's
  // stored stages read back their own map (made under the limits) without one.
  if (opt.max_voxels && *opt.max_voxels == 0)
    return Status::Invalid("map.max_voxels must be at least 1");
  const std::uint64_t limit = opt.max_voxels.value_or(bt_voxel_budget(bytes.size()));
  // The checked stream has at most 4 nodes per byte: OctoMap's tree is bounded by the file.
  auto impl = std::make_unique<Impl>(res);
  {
    std::istringstream data(bytes);
    QuietCerr quiet;
    if (!impl->tree.readBinary(data))
      return Status::Invalid(path + ": OctoMap could not read the tree");
  }
  impl->free_known = true;
  int shallowest = kTreeDepth;
  const std::uint64_t count = impl->count_occupied(limit, shallowest);
  if (count > limit) {
    const std::uint64_t leaf = std::uint64_t{1} << (3 * (kTreeDepth - shallowest));
    const std::string why =
        opt.max_voxels ? "map.max_voxels"
                       : "the budget for a file of " + std::to_string(bytes.size()) +
                             " bytes, max(" + std::to_string(kBtMinVoxels) + ", " +
                             std::to_string(kBtVoxelsPerByte) + " per byte) up to " +
                             std::to_string(kBtMaxVoxels) + "; map.max_voxels sets another";
    return Status::Invalid(path + ": OctoMap .bt tree expands to more than " +
                           std::to_string(limit) + " occupied voxels (its shallowest occupied " +
                           "leaf, at depth " + std::to_string(shallowest) +
                           " of 16, alone covers " + std::to_string(leaf) + "); the limit is " +
                           std::to_string(limit) + " (" + why + ")");
  }
  impl->collect(count);
  if (impl->occupied.empty()) return Status::Invalid(path + ": the octree holds no occupied voxel");
  return OccupancyMap(std::move(impl));
}

std::string OccupancyMap::to_bt() const {
  if (impl_->from_points) return bt_of_voxels(impl_->occupied, resolution());
  std::ostringstream out;
  QuietCerr quiet;
  impl_->tree.writeBinaryConst(out);
  return out.str();
}

double OccupancyMap::resolution() const {
  return impl_->tree.getResolution();
}
const std::vector<std::uint64_t>& OccupancyMap::occupied() const {
  return impl_->occupied;
}
bool OccupancyMap::is_occupied(const VoxelIndex& v) const {
  return std::binary_search(impl_->occupied.begin(), impl_->occupied.end(), pack(v));
}
bool OccupancyMap::knows_free_space() const {
  return impl_->free_known;
}

OccupancyMap::Cell OccupancyMap::query(const Vec3d& p) const {
  if (!p.allFinite()) return Cell::kUnknown;
  impl_->ensure_tree();
  octomap::OcTreeKey k;
  if (!impl_->tree.coordToKeyChecked(p.x(), p.y(), p.z(), k)) return Cell::kUnknown;
  const octomap::OcTreeNode* n = impl_->tree.search(k);
  if (!n) return Cell::kUnknown;
  return impl_->tree.isNodeOccupied(n) ? Cell::kOccupied : Cell::kFree;
}

Box3d OccupancyMap::occupied_bounds() const {
  Box3d b;
  const double r = resolution();
  for (std::uint64_t k : impl_->occupied) {
    const VoxelIndex v = unpack(k);
    b.extend(Vec3d(v.x, v.y, v.z) * r);
    b.extend(Vec3d(v.x + 1, v.y + 1, v.z + 1) * r);
  }
  return b;
}

VoxelIndex OccupancyMap::voxel_of(const Vec3d& p) const {
  const double r = resolution();
  return {static_cast<std::int32_t>(std::floor(p.x() / r)),
          static_cast<std::int32_t>(std::floor(p.y() / r)),
          static_cast<std::int32_t>(std::floor(p.z() / r))};
}

Vec3d OccupancyMap::center_of(const VoxelIndex& v) const {
  return (Vec3d(v.x, v.y, v.z) + Vec3d::Constant(0.5)) * resolution();
}

std::size_t OccupancyMap::octree_bytes() const {
  impl_->ensure_tree();
  return impl_->tree.memoryUsage();
}
std::size_t OccupancyMap::num_octree_nodes() const {
  impl_->ensure_tree();
  return impl_->tree.size();
}

Status check_bt_bytes(const std::string& b, const std::string& name) {
  double res = 0.0;
  return check_bt(b, name, res);
}

namespace {

Status check_bt(const std::string& b, const std::string& name, double& res) {
  auto bad = [&](const std::string& what) {
    return Status::Invalid(name + ": OctoMap .bt " + what);
  };
  std::size_t pos = 0;
  int line_no = 0;
  auto next_line = [&](std::string& line) {
    if (pos >= b.size()) return false;
    const std::size_t eol = b.find('\n', pos);
    if (eol == std::string::npos || eol - pos > 4096) return false;
    line = b.substr(pos, eol - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = eol + 1;
    ++line_no;
    return true;
  };
  auto clip = [](const std::string& l) { return l.size() > 40 ? l.substr(0, 40) + "..." : l; };
  std::string line;
  if (!next_line(line) || line.rfind("# Octomap OcTree binary file", 0) != 0)
    return bad("signature '# Octomap OcTree binary file' is missing");
  std::string id;
  std::uint64_t size = 0;
  // The line of each key seen (0: not yet); every key once, its one value parsed in full.
  int id_line = 0, size_line = 0, res_line = 0;
  bool have_data = false;
  for (int i = 0; i < 100 && !have_data; ++i) {
    if (!next_line(line)) return bad("header is truncated (no 'data' line)");
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> w;
    {
      std::istringstream ls(line);
      for (std::string t; ls >> t;) w.push_back(t);
    }
    if (w.empty()) continue;
    const std::string at = "header line " + std::to_string(line_no) + ": ";
    if (w[0] == "data") {
      if (w.size() != 1) return bad(at + "'" + clip(line) + "' has text after 'data'");
      have_data = true;
      continue;
    }
    int* seen = w[0] == "id"     ? &id_line
                : w[0] == "size" ? &size_line
                : w[0] == "res"  ? &res_line
                                 : nullptr;
    if (!seen) return bad(at + "'" + clip(line) + "' is not id, size, res, data or a comment");
    if (*seen)
      return bad(at + "gives '" + w[0] + "' a second time (first at line " + std::to_string(*seen) +
                 ")");
    if (w.size() != 2) return bad(at + "'" + clip(line) + "': '" + w[0] + "' takes one value");
    *seen = line_no;
    const std::string& v = w[1];
    const char* e = v.data() + v.size();
    if (w[0] == "id") {
      id = v;
    } else if (w[0] == "size") {
      const auto [p, ec] = std::from_chars(v.data(), e, size);
      if (ec != std::errc() || p != e)
        return bad(at + "size '" + clip(v) + "' is not a whole number of nodes");
    } else {
      const auto [p, ec] = std::from_chars(v.data(), e, res);
      if (ec != std::errc() || p != e || !std::isfinite(res))
        return bad(at + "res '" + clip(v) + "' is not a number");
    }
  }
  if (!have_data) return bad("header has no 'data' line");
  if (!id_line) return bad("header has no 'id' line");
  if (id != "OcTree") return bad("holds a '" + id + "' tree; scantour reads OcTree (.bt) files");
  if (!res_line) return bad("header has no 'res' line");
  if (res < 0.001 || res > 100.0)
    return bad("resolution " + fmt(res) + " is outside [0.001, 100] m");
  if (!size_line) return bad("header has no 'size' line");
  const std::uint64_t data = b.size() - pos;
  // Each inner node is written as 2 bytes and has at most 8 children.
  if (size == 0) return bad("size is 0: the tree is empty");
  if (size > 4 * data + 1)
    return bad("size " + std::to_string(size) + " is impossible for " + std::to_string(data) +
               " bytes of tree data");
  // Walk the stream exactly as OctoMap reads it: depth first, 2 bytes per inner node.
  std::vector<int> pending{1};
  std::uint64_t nodes = 1;
  while (!pending.empty()) {
    if (pending.back() == 0) {
      pending.pop_back();
      continue;
    }
    --pending.back();
    const int depth = static_cast<int>(pending.size()) - 1;
    if (pos + 2 > b.size())
      return bad("tree data is truncated: " + std::to_string(nodes) + " of " +
                 std::to_string(size) + " nodes read when the file ended");
    const auto lo = static_cast<unsigned char>(b[pos]), hi = static_cast<unsigned char>(b[pos + 1]);
    pos += 2;
    int inner = 0;
    for (int c = 0; c < 8; ++c) {
      const unsigned bits = ((c < 4 ? lo : hi) >> (2 * (c % 4))) & 3u;
      if (bits != 0) ++nodes;
      if (bits == 3) ++inner;
    }
    if (nodes > size) return bad("holds more nodes than its header's size " + std::to_string(size));
    if (inner > 0) {
      if (depth + 1 >= kTreeDepth) return bad("tree is deeper than OctoMap's 16 levels");
      pending.push_back(inner);
    }
  }
  if (nodes != size)
    return bad("header says " + std::to_string(size) + " nodes, the tree data holds " +
               std::to_string(nodes));
  if (pos != b.size())
    return bad(std::to_string(b.size() - pos) + " bytes follow the end of the tree");
  return Status::Ok();
}

}  // namespace

}  // namespace scantour::density
