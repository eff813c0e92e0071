// One harness for every point-cloud reader; the build compiles it once per format with
// FUZZ_EXT set to the extension the input is written under (.pcd .ply .las .xyz .bin). The
// reader is picked as scantour picks it (signature first, then extension), so a mutant that
// turns into another format is still read. A cloud that is read is also cleaned (the filters
// and the voxel grid).

#include <cstddef>
#include <cstdint>

#include "fuzz_common.hpp"
#include "scantour/cloud/cloud.hpp"

#ifndef FUZZ_EXT
#error "FUZZ_EXT must name the extension, e.g. \".pcd\""
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace scantour;
  const std::string path = fuzz::write_temp(data, size, FUZZ_EXT);
  auto raw = cloud::read_raw(path);
  fuzz::check_error(raw.status(), path);
  fuzz::report(raw.status());
  if (!raw.ok()) return 0;
  if (raw->xyz.size() % 3 != 0) std::abort();
  cloud::CleanOptions opt;
  opt.voxel_size = 0.1;
  auto cleaned = cloud::clean(std::move(raw).value(), opt);
  fuzz::check_error(cleaned.status(), path);
  if (cleaned.ok() && cleaned->points.size() != cleaned->stats.kept) std::abort();
  return 0;
}
