// The malformed-input suite: every file generate_malformed writes must make `scantour info`
// exit with code 1 (not a signal, not a timeout, not a usage error) and print
// "scantour: error: PATH: PROBLEM" on stderr, with no sanitizer report.

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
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

std::vector<std::string> read_manifest(const fs::path& dir) {
  std::ifstream in(dir / "manifest.txt");
  std::vector<std::string> names;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) names.push_back(line);
  return names;
}

class Malformed : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const Outcome r = run_generator(dir_->path);
    gen_status_ = r.status;
    gen_err_ = r.err;
    names_ = read_manifest(dir_->path);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
    names_.clear();
  }
  void SetUp() override {
    ASSERT_TRUE(WIFEXITED(gen_status_) && WEXITSTATUS(gen_status_) == 0)
        << "generate_malformed failed (" << describe(gen_status_) << "): " << gen_err_;
  }

  static TempDir* dir_;
  static int gen_status_;
  static std::string gen_err_;
  static std::vector<std::string> names_;
};

TempDir* Malformed::dir_ = nullptr;
int Malformed::gen_status_ = -1;
std::string Malformed::gen_err_;
std::vector<std::string> Malformed::names_;

TEST_F(Malformed, ManifestListsAtLeast50ExistingFiles) {
  EXPECT_GE(names_.size(), 50u);
  for (const auto& n : names_) {
    SCOPED_TRACE(n);
    EXPECT_TRUE(fs::is_regular_file(dir_->path / n));
    EXPECT_EQ(n.find('/'), std::string::npos);
  }
}

TEST_F(Malformed, EveryFileIsRejectedWithExitCode1AndAMessage) {
  ASSERT_GE(names_.size(), 50u);
  const fs::path err_file = dir_->path / "stderr.out";
  for (const auto& n : names_) {
    const std::string path = (dir_->path / n).string();
    SCOPED_TRACE("file " + n);
    const Outcome r = run_shell(
        "timeout 20 " + quote(SCANTOUR_CLI) + " info " + quote(path) + " >/dev/null", err_file);
    EXPECT_TRUE(WIFEXITED(r.status) && WEXITSTATUS(r.status) == 1)
        << n << ": " << describe(r.status) << ", stderr:\n"
        << r.err;
    EXPECT_EQ(r.err.find("Sanitizer"), std::string::npos) << n << ": " << r.err;
    EXPECT_EQ(r.err.find("runtime error"), std::string::npos) << n << ": " << r.err;
    // "scantour: error: PATH: PROBLEM", the problem being more than a word or two.
    const std::string prefix = "scantour: error: " + path + ": ";
    const auto at = r.err.find(prefix);
    if (at == std::string::npos) {
      ADD_FAILURE() << n << ": stderr does not hold '" << prefix << "...':\n" << r.err;
      continue;
    }
    const auto eol = r.err.find('\n', at);
    const std::string problem =
        r.err.substr(at + prefix.size(),
                     eol == std::string::npos ? std::string::npos : eol - at - prefix.size());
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
