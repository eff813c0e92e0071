// Golden outputs: the bundled scenes' plans (stop-and-go and drive-by) and the paper bench,
// byte for byte, against a manifest of sizes and hashes in tests/data/golden/manifest.txt.
//
// A refactoring that changes no behaviour keeps every line of the manifest. A change that is
// meant to alter the plans regenerates it on purpose:
//   SCANTOUR_UPDATE_GOLDEN=1 build/bin/test_golden
// and the diff of manifest.txt shows which outputs moved. Timings are left out: timings.json,
// and the "seconds" fields of paper_bench.json.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "test_helpers.hpp"

namespace scantour {
namespace {

// Relative to the source folder, where the runs start: plan.json and paper_bench.json name their
// inputs as given, so absolute paths would tie the manifest to one checkout's location.
const std::string kDatasets = "datasets/";
const std::string kManifest = std::string(SCANTOUR_SOURCE_DIR) + "/tests/data/golden/manifest.txt";

/// 64-bit FNV-1a: enough to tell two outputs apart, not a security hash.
std::uint64_t fnv1a(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

/// paper_bench.json without its wall times.
std::string without_seconds(const std::string& text) {
  nlohmann::json j = nlohmann::json::parse(text);
  std::vector<nlohmann::json*> todo{&j};
  while (!todo.empty()) {
    nlohmann::json* node = todo.back();
    todo.pop_back();
    if (node->is_object()) {
      node->erase("seconds");
      for (auto& [key, value] : node->items()) todo.push_back(&value);
    } else if (node->is_array()) {
      for (auto& value : *node) todo.push_back(&value);
    }
  }
  return j.dump(2);
}

/// "case/file" -> "bytes hash", for every output of every run (timings left out).
std::map<std::string, std::string> outputs(const test::TempDir& tmp) {
  std::map<std::string, std::string> found;
  for (const auto& dir : std::filesystem::directory_iterator(tmp.path())) {
    if (!dir.is_directory()) continue;
    for (const auto& f : std::filesystem::directory_iterator(dir.path())) {
      const std::string name = f.path().filename().string();
      if (name == "timings.json") continue;
      std::string bytes = test::read_bytes(f.path().string());
      if (name == "paper_bench.json") bytes = without_seconds(bytes);
      char line[64];
      std::snprintf(line, sizeof line, "%zu %016llx", bytes.size(),
                    static_cast<unsigned long long>(fnv1a(bytes)));
      found[dir.path().filename().string() + "/" + name] = line;
    }
  }
  return found;
}

std::map<std::string, std::string> read_manifest() {
  std::map<std::string, std::string> m;
  std::istringstream in(test::read_bytes(kManifest));
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto space = line.find(' ');
    if (space != std::string::npos) m[line.substr(0, space)] = line.substr(space + 1);
  }
  return m;
}

TEST(Golden, BundledPlansAndThePaperBenchAreByteIdenticalToTheManifest) {
  test::TempDir tmp;
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(SCANTOUR_SOURCE_DIR);
  struct Back {
    std::filesystem::path dir;
    ~Back() { std::filesystem::current_path(dir); }
  } back{cwd};
  for (const std::string scene : {"cross-room", "nine-rooms"}) {
    for (const std::string mode : {"stops", "drive"}) {
      const std::string args = "plan " + kDatasets + scene + ".ply --scenario " + kDatasets +
                               scene + ".scenario.yaml --observe " + mode + " -o " +
                               tmp.file(scene + "-" + mode);
      const auto r = test::run_cli(args, tmp);
      ASSERT_EQ(r.code, 0) << args << "\n" << r.err;
    }
  }
  const auto bench = test::run_cli(
      "bench paper --no-histogram --datasets " + kDatasets + " -o " + tmp.file("paper-bench"), tmp);
  ASSERT_EQ(bench.code, 0) << bench.err;
  std::filesystem::remove(tmp.file("stdout.txt"));
  std::filesystem::remove(tmp.file("stderr.txt"));

  const auto found = outputs(tmp);
  ASSERT_GE(found.size(), 20u) << "fewer outputs than the runs write";
  if (std::getenv("SCANTOUR_UPDATE_GOLDEN") != nullptr) {
    std::ostringstream out;
    out << "# Golden outputs (tests/unit/test_golden.cpp): case/file bytes fnv1a-64.\n"
        << "# Regenerate on purpose with SCANTOUR_UPDATE_GOLDEN=1 build/bin/test_golden.\n";
    for (const auto& [name, line] : found) out << name << ' ' << line << '\n';
    test::write_bytes(kManifest, out.str());
    GTEST_SKIP() << "wrote " << kManifest;
  }
  const auto want = read_manifest();
  ASSERT_FALSE(want.empty()) << kManifest << " is missing or empty";
  for (const auto& [name, line] : want) {
    const auto it = found.find(name);
    if (it == found.end()) {
      ADD_FAILURE() << name << " was not written";
      continue;
    }
    EXPECT_EQ(it->second, line) << name << " differs from the golden output";
  }
  for (const auto& [name, line] : found)
    EXPECT_TRUE(want.count(name)) << name << " is written but not in the manifest";
}

}  // namespace
}  // namespace scantour
