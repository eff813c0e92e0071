#pragma once
// Shared by the fuzz harnesses (docs/fuzzing.md). Each harness defines LLVMFuzzerTestOneInput;
// libFuzzer drives it in the fuzz build (SCANTOUR_FUZZ=ON), replay_main.cpp in the others.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "scantour/core/status.hpp"

namespace scantour::fuzz {

/// The input as a file, for readers that take a path (the cloud readers hand PCD and PLY to
/// PCL by path; the .bt reader opens the file). One file per process and extension, in
/// $TMPDIR (default /tmp), rewritten for every input.
inline std::string write_temp(const std::uint8_t* data, std::size_t size, const char* ext) {
  static const std::string dir = [] {
    const char* t = std::getenv("TMPDIR");
    return std::string(t && *t ? t : "/tmp");
  }();
  const std::string path =
      dir + "/scantour-fuzz-" + std::to_string(static_cast<long>(getpid())) + ext;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) {
    std::perror(path.c_str());
    std::abort();
  }
  if (size > 0 && std::fwrite(data, 1, size, f) != size) {
    std::perror(path.c_str());
    std::abort();
  }
  std::fclose(f);
  return path;
}

/// A failed read must say so in a message that names the input (docs/design.md: errors name the
/// input and the problem). Anything else is a defect of the reader, reported as a crash.
inline void check_error(const Status& s, const std::string& name) {
  if (s.ok()) return;
  if (s.message().empty() || s.message().find(name) == std::string::npos) {
    std::fprintf(stderr, "fuzz: error message does not name '%s': '%s'\n", name.c_str(),
                 s.message().c_str());
    std::abort();
  }
}

/// FUZZ_VERBOSE set: print each input's outcome (how the seeds were checked to be valid).
inline bool verbose() {
  static const bool v = std::getenv("FUZZ_VERBOSE") != nullptr;
  return v;
}

inline void report(const Status& s) {
  if (verbose()) std::fprintf(stderr, "  %s\n", s.ok() ? "ok" : s.message().c_str());
}

}  // namespace scantour::fuzz
