#pragma once
// Small helpers shared by the unit tests: a fresh temporary folder and file writing.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

namespace scantour::test {

/// A fresh folder under the system temp dir, removed when the test ends.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("scantour-") + (info ? info->test_suite_name() : "x") + "-" +
                       (info ? info->name() : "y") + "-" + std::to_string(::getpid());
    for (auto& c : name)
      if (c == '/') c = '_';
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::string path() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

/// How much slower the sanitizer build runs than the release build that wall-clock limits in
/// tests are set for (about four times).
#if defined(__SANITIZE_ADDRESS__)
inline constexpr double kSlowdown = 4.0;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr double kSlowdown = 4.0;
#else
inline constexpr double kSlowdown = 1.0;
#endif
#else
inline constexpr double kSlowdown = 1.0;
#endif

/// A file of the repo's datasets/ folder.
inline std::string dataset(const std::string& name) {
  return std::string(SCANTOUR_SOURCE_DIR) + "/datasets/" + name;
}
/// A file of ../shared/data/real (real scans made by others; see have_real()).
inline std::string real(const std::string& rel) {
  return std::string(SCANTOUR_SHARED_DIR) + "/data/real/" + rel;
}
/// Whether ../shared/data/real is beside the repo (tests that need it skip without it).
inline bool have_real() {
  return std::filesystem::exists(real("SOURCES.md"));
}

inline void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

template <class T>
void append(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(b, sizeof(T));
}

/// What a run of the scantour command left: its exit code, stdout and stderr.
struct Run {
  int code = -1;
  std::string out, err;
};

/// Runs `scantour ARGS` as a user would (stdin closed, 120 s at most), its output kept in `tmp`.
inline Run run_cli(const std::string& args, const TempDir& tmp) {
  const std::string out = tmp.file("stdout.txt"), err = tmp.file("stderr.txt");
  const std::string cmd = "timeout 120 " + std::string(SCANTOUR_CLI) + " " + args + " >" + out +
                          " 2>" + err + " </dev/null";
  const int st = std::system(cmd.c_str());
  Run r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  r.out = read_bytes(out);
  r.err = read_bytes(err);
  return r;
}

}  // namespace scantour::test
