// The malformed-input suite: every file generate_malformed writes must make the command that
// reads it (`scantour info`, `map` for .bt trees, `solve` for tour instances) exit with code 1
// (not a signal, not a timeout, not a usage error) within 5 s and 500 MB of address space, and
// print "scantour: error: PATH: PROBLEM" on stderr, with no sanitizer report.

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#ifndef SCANTOUR_SOURCE_DIR
#error "SCANTOUR_SOURCE_DIR must name the source folder"
#endif

#ifndef SCANTOUR_MALFORMED_GEN
#error "SCANTOUR_MALFORMED_GEN must name the generate_malformed executable"
#endif

namespace {

namespace fs = std::filesystem;

std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// A fresh folder under the system temp folder, removed by the destructor.
struct TempDir {
  fs::path path;
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "scantour_malformed_XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed for " + tmpl);
    path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

struct Outcome {
  int status = -1;  ///< raw wait status from std::system
  std::string err;
};

Outcome run_shell(const std::string& cmd, const fs::path& err_file) {
  Outcome r;
  r.status = std::system((cmd + " 2>" + quote(err_file.string())).c_str());
  r.err = slurp(err_file);
  return r;
}

/// Runs generate_malformed into `dir`; its stderr goes to a file beside `dir`, then away.
Outcome run_generator(const fs::path& dir) {
  const fs::path err = dir.string() + ".gen-stderr";
  Outcome r =
      run_shell(quote(SCANTOUR_MALFORMED_GEN) + " " + quote(dir.string()) + " >/dev/null", err);
  std::error_code ec;
  fs::remove(err, ec);
  return r;
}

std::string describe(int status) {
  if (status == -1) return "std::system failed";
  if (WIFSIGNALED(status)) return "killed by signal " + std::to_string(WTERMSIG(status));
  if (WIFEXITED(status)) {
    const int code = WEXITSTATUS(status);
    if (code == 124) return "exit 124: timed out after 20 s";
    if (code > 128)
      return "exit " + std::to_string(code) + ": signal " + std::to_string(code - 128);
    return "exit " + std::to_string(code);
  }
  return "wait status " + std::to_string(status);
}

/// The manifest's file names, and for each the subcommand that reads it (after a tab; `info`
/// when none is given).
std::vector<std::string> read_manifest(const fs::path& dir,
                                       std::vector<std::string>* commands = nullptr) {
  std::ifstream in(dir / "manifest.txt");
  std::vector<std::string> names;
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    const auto tab = line.find('\t');
    names.push_back(line.substr(0, tab));
    if (commands) commands->push_back(tab == std::string::npos ? "info" : line.substr(tab + 1));
  }
  return names;
}

/// A shell prefix that caps the command's address space at 500 MB, so that a reader which
/// allocates what a file's header claims fails (with bad_alloc, which the suite refuses) instead
/// of taking the machine's memory. Not under AddressSanitizer, whose shadow memory reserves
/// terabytes of address space.
#if defined(__SANITIZE_ADDRESS__)
#define SCANTOUR_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SCANTOUR_UNDER_ASAN 1
#endif
#endif
#ifdef SCANTOUR_UNDER_ASAN
const char* const kMemoryCap = "";
const double kSlowdown = 4.0;  // the sanitizers' run time; the limit below is for the release
#else
const char* const kMemoryCap = "ulimit -v 500000; ";
const double kSlowdown = 1.0;
#endif

/// The command line that makes `command` (a subcommand, perhaps with options) read `path`
/// (map writes into `out`).
std::string command_line(const std::string& command, const std::string& path, const fs::path& out) {
  if (command == "solve") return "solve --time-limit 2 " + quote(path);
  if (command == "map") return "map " + quote(path) + " -o " + quote(out.string());
  return command + " " + quote(path);
}

class Malformed : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const Outcome r = run_generator(dir_->path);
    gen_status_ = r.status;
    gen_err_ = r.err;
    names_ = read_manifest(dir_->path, &commands_);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
    names_.clear();
    commands_.clear();
  }
  void SetUp() override {
    ASSERT_TRUE(WIFEXITED(gen_status_) && WEXITSTATUS(gen_status_) == 0)
        << "generate_malformed failed (" << describe(gen_status_) << "): " << gen_err_;
  }

  static TempDir* dir_;
  static int gen_status_;
  static std::string gen_err_;
  static std::vector<std::string> names_;
  static std::vector<std::string> commands_;
};

TempDir* Malformed::dir_ = nullptr;
int Malformed::gen_status_ = -1;
std::string Malformed::gen_err_;
std::vector<std::string> Malformed::names_;
std::vector<std::string> Malformed::commands_;

TEST_F(Malformed, ManifestListsAtLeast50ExistingFiles) {
  EXPECT_GE(names_.size(), 50u);
  ASSERT_EQ(commands_.size(), names_.size());
  for (std::size_t i = 0; i < names_.size(); ++i) {
    const auto& n = names_[i];
    SCOPED_TRACE(n);
    EXPECT_TRUE(fs::is_regular_file(dir_->path / n));
    EXPECT_EQ(n.find('/'), std::string::npos);
    const std::string sub = commands_[i].substr(0, commands_[i].find(' '));
    EXPECT_TRUE(sub == "info" || sub == "map" || sub == "solve") << commands_[i];
  }
}

TEST_F(Malformed, EveryFileIsRejectedWithExitCode1AndAMessage) {
  ASSERT_GE(names_.size(), 50u);
  const fs::path err_file = dir_->path / "stderr.out";
  ASSERT_EQ(commands_.size(), names_.size());
  for (std::size_t i = 0; i < names_.size(); ++i) {
    const auto& n = names_[i];
    const std::string path = (dir_->path / n).string();
    const fs::path out = dir_->path / "map-out";
    SCOPED_TRACE("file " + n + " (" + commands_[i] + ")");
    const auto t0 = std::chrono::steady_clock::now();
    const Outcome r = run_shell(std::string(kMemoryCap) + "timeout 20 " + quote(SCANTOUR_CLI) +
                                    " " + command_line(commands_[i], path, out) + " >/dev/null",
                                err_file);
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::error_code ec;
    fs::remove_all(out, ec);
    EXPECT_TRUE(WIFEXITED(r.status) && WEXITSTATUS(r.status) == 1)
        << n << ": " << describe(r.status) << ", stderr:\n"
        << r.err;
    EXPECT_LT(secs, 5.0 * kSlowdown) << n << ": " << commands_[i] << " took " << secs << " s";
    EXPECT_EQ(r.err.find("Sanitizer"), std::string::npos) << n << ": " << r.err;
    EXPECT_EQ(r.err.find("runtime error"), std::string::npos) << n << ": " << r.err;
    // Refused for what the file says, not because memory ran out or an exception escaped.
    EXPECT_EQ(r.err.find("out of memory"), std::string::npos) << n << ": " << r.err;
    EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << n << ": " << r.err;
    EXPECT_EQ(r.err.find("internal"), std::string::npos) << n << ": " << r.err;
    // "scantour: error: PATH: PROBLEM" (or "PATH:LINE: PROBLEM" for the line-based instance
    // formats), the problem being more than a word or two.
    const std::string prefix = "scantour: error: " + path + ":";
    auto at = r.err.find(prefix);
    std::size_t start = at == std::string::npos ? at : at + prefix.size();
    if (start != std::string::npos) {
      std::size_t digits = start;
      while (digits < r.err.size() && std::isdigit(static_cast<unsigned char>(r.err[digits])))
        ++digits;
      if (digits > start && digits < r.err.size() && r.err[digits] == ':') start = digits + 1;
      if (start >= r.err.size() || r.err[start] != ' ') start = std::string::npos;
    }
    if (start == std::string::npos) {
      ADD_FAILURE() << n << ": stderr does not hold '" << prefix << " ...' (or '" << prefix
                    << "LINE: ...'):\n"
                    << r.err;
      continue;
    }
    const auto eol = r.err.find('\n', start);
    const std::string problem =
        r.err.substr(start + 1, eol == std::string::npos ? std::string::npos : eol - start - 1);
    int letters = 0;
    for (char c : problem) letters += std::isalpha(static_cast<unsigned char>(c)) ? 1 : 0;
    EXPECT_GE(letters, 10) << n << ": the explanation is too thin: '" << problem << "'";
  }
}

TEST_F(Malformed, GeneratorIsDeterministic) {
  TempDir again;
  const Outcome r = run_generator(again.path);
  ASSERT_TRUE(WIFEXITED(r.status) && WEXITSTATUS(r.status) == 0)
      << describe(r.status) << ": " << r.err;
  const auto names2 = read_manifest(again.path);
  ASSERT_EQ(names2, names_);
  EXPECT_EQ(slurp(again.path / "manifest.txt"), slurp(dir_->path / "manifest.txt"));
  for (const auto& n : names_) {
    SCOPED_TRACE(n);
    EXPECT_EQ(slurp(again.path / n), slurp(dir_->path / n)) << n << " differs between two runs";
  }
}

// Issue 15, defect 9: a GTSP file whose tour covers every cluster is complete (exit 0,
// nothing unobserved) with every method, the start's own cluster counting as covered.
TEST(GoodInstances, GtspFilesGiveCompleteTours) {
  TempDir dir;
  const fs::path err_file = dir.path / "stderr.out";
  const fs::path data = fs::path(SCANTOUR_SOURCE_DIR) / "tests" / "data" / "tsplib";
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(data)) {
    if (e.path().extension() != ".gtsp") continue;
    ++files;
    for (const char* method : {"ours", "paper", "exact"}) {
      SCOPED_TRACE(e.path().string() + " " + method);
      const fs::path out = dir.path / "solve.json";
      const Outcome r =
          run_shell("timeout 20 " + quote(SCANTOUR_CLI) + " --json solve --method " + method +
                        " --time-limit 2 " + quote(e.path().string()) + " >" + quote(out.string()),
                    err_file);
      EXPECT_TRUE(WIFEXITED(r.status) && WEXITSTATUS(r.status) == 0)
          << describe(r.status) << ", stderr:\n"
          << r.err;
      const std::string json = slurp(out);
      EXPECT_NE(json.find("\"unobserved\": 0"), std::string::npos) << json;
      EXPECT_NE(json.find("\"complete\": true"), std::string::npos) << json;
    }
  }
  EXPECT_GE(files, 3);
}

// Inputs that are not regular files: a folder named like a cloud or an octree, a FIFO (which
// would block a reader forever), a path through a regular file used as a folder, and an
// unreadable file. Each must get exit code 1 and "scantour: error: PATH: ..." from info, map
// and plan (as the scan and as the scenario), within the timeout.
class NotARegularFile : public ::testing::Test {
 protected:
  void expect_rejected(const std::string& args, const std::string& path) {
    SCOPED_TRACE(args);
    const fs::path err_file = dir_.path / "stderr.out";
    const fs::path out = dir_.path / "out";
    std::error_code ec;
    fs::remove_all(out, ec);
    const Outcome r =
        run_shell("timeout 20 " + quote(SCANTOUR_CLI) + " " + args + " >/dev/null", err_file);
    EXPECT_TRUE(WIFEXITED(r.status) && WEXITSTATUS(r.status) == 1)
        << describe(r.status) << ", stderr:\n"
        << r.err;
    const std::string prefix = "scantour: error: " + path + ": ";
    EXPECT_NE(r.err.find(prefix), std::string::npos)
        << "stderr does not hold '" << prefix << "...':\n"
        << r.err;
    EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << r.err;
  }

  /// info, map and plan with `path` as the scan, and map and plan with it as the scenario.
  void expect_rejected_everywhere(const std::string& path) {
    const std::string scenario =
        quote(std::string(SCANTOUR_SOURCE_DIR) + "/datasets/cross-room.scenario.yaml");
    const std::string scan = quote(std::string(SCANTOUR_SOURCE_DIR) + "/datasets/cross-room.pcd");
    const std::string out = quote((dir_.path / "out").string());
    expect_rejected("info " + quote(path), path);
    expect_rejected("map " + quote(path) + " --scenario " + scenario + " -o " + out, path);
    expect_rejected("plan " + quote(path) + " --scenario " + scenario + " -o " + out, path);
    expect_rejected("map " + scan + " --scenario " + quote(path) + " -o " + out, path);
    expect_rejected("plan " + scan + " --scenario " + quote(path) + " -o " + out, path);
  }

  TempDir dir_;
};

TEST_F(NotARegularFile, FolderNamedLikeACloudOrAnOctree) {
  for (const char* name : {"x.pcd", "x.ply", "x.las", "x.bin", "x.bt", "x.yaml"}) {
    const fs::path p = dir_.path / name;
    ASSERT_TRUE(fs::create_directory(p));
    expect_rejected_everywhere(p.string());
  }
}

TEST_F(NotARegularFile, Fifo) {
  for (const char* name : {"f.pcd", "f.bt", "f.xyz"}) {
    const fs::path p = dir_.path / name;
    ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0) << "mkfifo " << p;
    expect_rejected_everywhere(p.string());
  }
}

TEST_F(NotARegularFile, PathThroughARegularFile) {
  // "plain.pcd/x.pcd": opening fails with ENOTDIR for every user, root included.
  const fs::path plain = dir_.path / "plain.pcd";
  std::ofstream(plain) << "not a folder\n";
  expect_rejected_everywhere((plain / "x.pcd").string());
}

TEST_F(NotARegularFile, UnreadableFile) {
  if (::geteuid() == 0)
    GTEST_SKIP() << "running as root: a file without read permission is still readable for root "
                    "(PathThroughARegularFile covers a path that cannot be opened)";
  const fs::path p = dir_.path / "secret.pcd";
  fs::copy_file(std::string(SCANTOUR_SOURCE_DIR) + "/datasets/cross-room.pcd", p);
  ASSERT_EQ(::chmod(p.c_str(), 0), 0);
  expect_rejected_everywhere(p.string());
}

}  // namespace
