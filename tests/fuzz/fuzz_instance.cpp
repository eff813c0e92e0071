// Tour instances, in memory: built once per format with FUZZ_TSPLIB (parse_tsplib: TSPLIB and
// GTSP-LIB) or FUZZ_COVERAGE (parse_coverage_json). An instance that is read must be
// consistent: a square cost matrix of n + 1 rows, one visibility row per candidate.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "fuzz_common.hpp"
#include "scantour/io/instance_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace scantour;
  const std::string text(reinterpret_cast<const char*>(data), size);
#if defined(FUZZ_TSPLIB)
  const std::string name = "fuzz.tsp";
  auto inst = io::parse_tsplib(text, name);
#elif defined(FUZZ_COVERAGE)
  const std::string name = "fuzz.json";
  auto inst = io::parse_coverage_json(text, name);
#else
#error "define FUZZ_TSPLIB or FUZZ_COVERAGE"
#endif
  fuzz::check_error(inst.status(), name);
  fuzz::report(inst.status());
  if (!inst.ok()) return 0;
  const std::size_t n1 = inst->cost.size();
  if (n1 < 1) std::abort();
  for (const auto& row : inst->cost)
    if (row.size() != n1) {
      std::fprintf(stderr, "fuzz: cost matrix is not square\n");
      std::abort();
    }
  if (inst->visibility.num_viewpoints() != n1 - 1) {
    std::fprintf(stderr, "fuzz: %zu visibility rows for %zu candidates\n",
                 inst->visibility.num_viewpoints(), n1 - 1);
    std::abort();
  }
  for (std::size_t v = 0; v < inst->visibility.num_viewpoints(); ++v)
    for (const auto p : inst->visibility.row(ViewpointId(v)))
      if (p.index() >= inst->visibility.num_pois()) std::abort();
  return 0;
}
