// Scenario YAML (parse_scenario, in memory). A scenario that parses must also survive its own
// round trip: format_scenario's text parses again to the same text.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "fuzz_common.hpp"
#include "scantour/io/scenario_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace scantour;
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto s = io::parse_scenario(text, "fuzz.yaml");
  fuzz::check_error(s.status(), "fuzz.yaml");
  fuzz::report(s.status());
  if (!s.ok()) return 0;
  const std::string once = io::format_scenario(*s);
  auto again = io::parse_scenario(once, "rewritten.yaml");
  if (!again.ok()) {
    std::fprintf(stderr, "fuzz: the scenario's own text does not parse: %s\n--\n%s\n",
                 again.status().message().c_str(), once.c_str());
    std::abort();
  }
  if (io::format_scenario(*again) != once) {
    std::fprintf(stderr, "fuzz: the scenario changes on a round trip:\n%s\n", once.c_str());
    std::abort();
  }
  return 0;
}
