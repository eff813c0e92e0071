// OctoMap .bt files: scantour's own check (check_bt_bytes) on the bytes, then the whole read
// (OccupancyMap::read_bt: check, OctoMap's parser, the expansion into occupied voxels) on the
// file. A tree that is read must write back (to_bt) into bytes that pass the check again.

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.hpp"
#include "scantour/density/occupancy_map.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace scantour;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  const Status checked = density::check_bt_bytes(bytes, "fuzz.bt");
  fuzz::check_error(checked, "fuzz.bt");
  if (!checked.ok()) {
    fuzz::report(checked);
    return 0;
  }
  const std::string path = fuzz::write_temp(data, size, ".bt");
  auto map = density::OccupancyMap::read_bt(path);
  fuzz::check_error(map.status(), path);
  fuzz::report(map.status());
  if (!map.ok()) return 0;
  const Box3d box = map->occupied_bounds();
  if (map->occupied().empty() || box.empty()) std::abort();
  (void)map->query(0.5 * (box.min + box.max));
  const Status again = density::check_bt_bytes(map->to_bt(), "rewritten");
  if (!again.ok()) {
    std::fprintf(stderr, "fuzz: the tree read does not write back: %s\n", again.message().c_str());
    std::abort();
  }
  return 0;
}
