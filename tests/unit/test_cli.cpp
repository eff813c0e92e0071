// The scantour command as a user runs it: exit codes, messages, JSON, files it writes.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "../../tools/scantour/last_handler.hpp"
#include "../../tools/scantour/progress.hpp"
#include "scantour/core/text.hpp"
#include "test_helpers.hpp"

namespace scantour {
namespace {

using test::Run;
Run run(const std::string& args, const test::TempDir& tmp) {
  return test::run_cli(args, tmp);
}

TEST(SafeJson, EveryStringAndKeyBecomesValidUtf8AndDumpsWithoutThrowing) {
  const std::string latin1 = "caf\xE9";
  const nlohmann::json raw = {{"name", latin1},
                              {"ok", "caf\xC3\xA9"},
                              {"list", {latin1, 1, 2.5, nullptr, true}},
                              {latin1, {{"nested", latin1}}}};
  EXPECT_THROW((void)raw.dump(), nlohmann::json::type_error);  // what --json used to hit
  const std::string text = json_text(raw, 2);
  const auto back = nlohmann::json::parse(text);
  EXPECT_EQ(back["name"], "caf\\xE9");
  EXPECT_EQ(back["ok"], "caf\xC3\xA9");
  EXPECT_EQ(back["list"][0], "caf\\xE9");
  EXPECT_EQ(back["list"][1], 1);
  EXPECT_EQ(back["list"][2], 2.5);
  EXPECT_TRUE(back["list"][3].is_null());
  EXPECT_EQ(back["caf\\xE9"]["nested"], "caf\\xE9");
  // Safe values pass unchanged, to the byte.
  const nlohmann::json clean = {{"a", "b"}, {"n", 3}};
  EXPECT_EQ(json_text(clean, 1), clean.dump(1));
}

// The last handler of main (tools/scantour/last_handler.hpp): commands report bad input as a
// Status, so it is reached only by a bug; the malformed suites check that no input reaches it
// (no "internal:" in any of their runs). Here it is driven directly.
TEST(LastHandler, ReportsAnEscapedExceptionAsInternalWithExit1) {
  struct Case {
    std::function<int()> command;
    std::string what;
  };
  const std::vector<Case> cases = {
      {[]() -> int { throw std::runtime_error("boom \xE9"); }, "boom \\xE9"},
      {[]() -> int { throw std::bad_alloc(); }, "out of memory"},
      {[]() -> int { throw 42; }, "an exception of unknown type"},
  };
  for (const auto& c : cases)
    for (bool json : {false, true}) {
      SCOPED_TRACE(c.what + (json ? " with --json" : ""));
      std::ostringstream out, err;
      EXPECT_EQ(cli::run_guarded(c.command, json, out, err), 1);
      const std::string e = err.str();
      EXPECT_EQ(e.rfind("scantour: error: internal: ", 0), 0u) << e;
      EXPECT_NE(e.find(c.what), std::string::npos) << e;
      EXPECT_NE(e.find("please report this as a bug"), std::string::npos) << e;
      EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 1) << e;
      if (json) {
        const auto j = nlohmann::json::parse(out.str());
        EXPECT_EQ(j["error"]["kind"], "internal");
        EXPECT_EQ("scantour: error: " + j["error"]["message"].get<std::string>() + "\n", e);
      } else {
        EXPECT_EQ(out.str(), "");
      }
    }
  // A command that returns is passed through, its code and output untouched.
  std::ostringstream out, err;
  EXPECT_EQ(cli::run_guarded([] { return 3; }, true, out, err), 3);
  EXPECT_EQ(out.str() + err.str(), "");
}

TEST(Cli, HelpVersionAndUsageErrors) {
  test::TempDir tmp;
  auto h = run("--help", tmp);
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("info"), std::string::npos);
  EXPECT_NE(h.out.find("dataset"), std::string::npos);
  auto v = run("--version", tmp);
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.out.find("scantour 0."), std::string::npos) << v.out;
  EXPECT_EQ(run("", tmp).code, 2);
  EXPECT_EQ(run("info --no-such-flag x.pcd", tmp).code, 2);
  EXPECT_EQ(run("dataset no-such-scene -o " + tmp.file("d"), tmp).code, 2);
}

TEST(Cli, InfoMissingFileIsExit1WithTheName) {
  test::TempDir tmp;
  auto r = run("info " + tmp.file("missing.pcd"), tmp);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("missing.pcd"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cannot open"), std::string::npos) << r.err;
}

TEST(Cli, DatasetIsByteIdenticalAndInfoJsonDescribesIt) {
  test::TempDir tmp;
  ASSERT_EQ(run("dataset cross-room -o " + tmp.file("a"), tmp).code, 0);
  ASSERT_EQ(run("dataset cross-room -o " + tmp.file("b"), tmp).code, 0);
  for (const char* f : {"cross-room.ply", "cross-room.pcd", "cross-room.scenario.yaml"}) {
    const std::string a = test::read_bytes(tmp.file("a/") + f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == test::read_bytes(tmp.file("b/") + f)) << f << " differs between runs";
  }
  auto r = run("--json info " + tmp.file("a/cross-room.ply") + " --scenario " +
                   tmp.file("a/cross-room.scenario.yaml"),
               tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["files"].size(), 1u);
  EXPECT_EQ(j["files"][0]["format"], "PLY");
  EXPECT_GT(j["files"][0]["points_kept"].get<int>(), 100000);
  EXPECT_TRUE(j["files"][0]["scenario"]["fits"].get<bool>());
}

TEST(Cli, DatasetDoesNotOverwriteAUsersFile) {
  test::TempDir tmp;
  std::filesystem::create_directories(tmp.file("d"));
  test::write_bytes(tmp.file("d/nine-rooms.pcd"), "my precious scan");
  auto r = run("dataset nine-rooms -o " + tmp.file("d"), tmp);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("nine-rooms.pcd"), std::string::npos) << r.err;
  EXPECT_EQ(test::read_bytes(tmp.file("d/nine-rooms.pcd")), "my precious scan");
  EXPECT_FALSE(std::filesystem::exists(tmp.file("d/nine-rooms.ply")))
      << "a refused run must write nothing";
  EXPECT_EQ(run("dataset nine-rooms --overwrite -o " + tmp.file("d"), tmp).code, 0);
  EXPECT_NE(test::read_bytes(tmp.file("d/nine-rooms.pcd")), "my precious scan");
}

TEST(Cli, InfoRejectsAScenarioThatDoesNotFitTheScan) {
  test::TempDir tmp;
  ASSERT_EQ(run("dataset cross-room -o " + tmp.path(), tmp).code, 0);
  std::string sc = test::read_bytes(tmp.file("cross-room.scenario.yaml"));
  const auto pos = sc.find("x: 1.0, y: 1.0");
  ASSERT_NE(pos, std::string::npos);
  sc.replace(pos, 14, "x: 900.0, y: 1.0");
  test::write_bytes(tmp.file("far.yaml"), sc);
  auto r = run("info " + tmp.file("cross-room.ply") + " --scenario " + tmp.file("far.yaml"), tmp);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("POI 'A1'"), std::string::npos) << r.err;
}

TEST(Cli, InfoFiltersFromTheCommandLine) {
  test::TempDir tmp;
  test::write_bytes(tmp.file("p.xyz"), "0 0 0\n1 0 0\n2 0 0\n30 0 0\nnan 1 1\n");
  auto r = run("--json info " + tmp.file("p.xyz") + " --max-range 10 --voxel 5", tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto f = nlohmann::json::parse(r.out)["files"][0];
  EXPECT_EQ(f["points_read"], 5);
  EXPECT_EQ(f["dropped"]["nonfinite"], 1);
  EXPECT_EQ(f["dropped"]["zero"], 1);
  EXPECT_EQ(f["dropped"]["range"], 1);
  EXPECT_EQ(f["points_kept"], 1);  // (1,0,0) and (2,0,0) share a 5 m voxel
}

}  // namespace
}  // namespace scantour

namespace scantour {
namespace {

TEST(Cli, PathWritesTheDriveAndFailsClearly) {
  test::TempDir tmp;
  const std::string ds = std::string(SCANTOUR_SOURCE_DIR) + "/datasets/";
  auto r = run("--json path " + ds + "cross-room.ply --scenario " + ds +
                   "cross-room.scenario.yaml --from 0,-8.5,0 --to 5,-8.5 -o " + tmp.file("p"),
               tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "found");
  EXPECT_NEAR(j["length"].get<double>(), 5.0, 0.05);
  const auto file = nlohmann::json::parse(test::read_bytes(tmp.file("p/path.json")));
  EXPECT_GT(file["poses"].size(), 10u);
  EXPECT_FALSE(test::read_bytes(tmp.file("p/path.png")).empty());
  // Into the screen: the goal is an obstacle. Under --json the result holds the error.
  auto bad = run("--json path " + ds + "cross-room.ply --scenario " + ds +
                     "cross-room.scenario.yaml --from 0,-8.5,0 --to 0,-7 -o " + tmp.file("q"),
                 tmp);
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("scantour: error: no drive from (0, -8.5) to (0, -7): goal_in_collision"),
            std::string::npos)
      << bad.err;
  const auto b = nlohmann::json::parse(bad.out);
  EXPECT_EQ(b["status"], "goal_in_collision");
  EXPECT_EQ(b["error"]["kind"], "invalid input");
  EXPECT_NE(bad.err.find(b["error"]["message"].get<std::string>()), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(tmp.file("q/path.json")));  // written all the same
  EXPECT_EQ(run("path x.ply --scenario y.yaml --from 1,2 --to 3,4 -o " + tmp.file("z"), tmp).code,
            2);
}

}  // namespace
}  // namespace scantour

namespace scantour {
namespace {

const std::string kDs = std::string(SCANTOUR_SOURCE_DIR) + "/datasets/";

TEST(Cli, UsageErrorsCarryThePrefixAndAHint) {
  test::TempDir tmp;
  for (const std::string& args :
       {std::string("plan"), "map " + kDs + "cross-room.ply -o " + tmp.file("m") + " --voxel -1",
        "plan " + kDs + "cross-room.ply --scenario " + kDs + "cross-room.scenario.yaml -o " +
            tmp.file("p") + " --crop 1,2,3",
        "map " + kDs + "fr079-corridor/geb079.bt -o " + tmp.file("m") + " --voxel 0.2",
        std::string("info --no-such-flag x.pcd")}) {
    auto r = run(args, tmp);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_EQ(r.err.rfind("scantour: error: ", 0), 0u) << args << ": " << r.err;
    EXPECT_NE(r.err.find("hint: 'scantour "), std::string::npos) << args << ": " << r.err;
    EXPECT_NE(r.err.find(" --help'"), std::string::npos) << args << ": " << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(tmp.file("m")));  // refused before any work
}

/// The first "(x, y)" after `after` in `text`.
std::optional<std::pair<double, double>> position_after(const std::string& text,
                                                        const std::string& after) {
  const auto at = text.find(after);
  if (at == std::string::npos) return std::nullopt;
  double x = 0, y = 0;
  if (std::sscanf(text.c_str() + at + after.size(), " (%lf, %lf)", &x, &y) != 2)
    return std::nullopt;
  return std::pair{x, y};
}

TEST(Cli, AStartOffNavigableGroundStillWritesTheMapsAndNamesWhereToStart) {
  test::TempDir tmp;
  // The cross room with its start moved into the crossing of the two walls.
  std::string yaml = test::read_bytes(kDs + "cross-room.scenario.yaml");
  const auto at = yaml.find("start: {x: 0.0, y: -8.5");
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, std::string("start: {x: 0.0, y: -8.5").size(), "start: {x: 0.0, y: 0.0");
  test::write_bytes(tmp.file("wall.yaml"), yaml);
  const std::string scan = kDs + "cross-room.ply";
  for (const std::string& cmd : {std::string("map"), std::string("plan")}) {
    const std::string out = tmp.file(cmd);
    auto r = run(cmd + " " + scan + " --scenario " + tmp.file("wall.yaml") + " -o " + out, tmp);
    EXPECT_EQ(r.code, 1) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("scantour: error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("not on navigable ground"), std::string::npos) << r.err;
    for (const char* f : {"map.png", "navigability.pgm", "navigability.yaml", "occupancy.bt"})
      EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << cmd << ": " << f;
    EXPECT_FALSE(std::filesystem::exists(out + "/plan.json"));
    // The suggested start is one: a scenario starting there gets its viewpoints.
    const auto p = position_after(r.err, "nearest navigable cells (scan frame):");
    ASSERT_TRUE(p) << r.err;
    EXPECT_GT(std::hypot(p->first, p->second), 0.1);
    std::string moved = test::read_bytes(kDs + "cross-room.scenario.yaml");
    moved.replace(at, std::string("start: {x: 0.0, y: -8.5").size(),
                  "start: {x: " + std::to_string(p->first) + ", y: " + std::to_string(p->second));
    test::write_bytes(tmp.file("moved.yaml"), moved);
    auto ok = run(
        "map " + scan + " --scenario " + tmp.file("moved.yaml") + " -o " + tmp.file(cmd + "-moved"),
        tmp);
    EXPECT_TRUE(ok.code == 0 || ok.code == 3) << ok.err;
  }
}

TEST(Cli, MapTakesCropRangeAndVoxelLikeInfo) {
  test::TempDir tmp;
  const std::string scan = kDs + "cross-room.ply";
  auto json_of = [&](const std::string& name, const std::string& flags) {
    auto r = run("--json map " + scan + " -o " + tmp.file(name) + " " + flags, tmp);
    EXPECT_EQ(r.code, 0) << flags << ": " << r.err;
    return r.code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json();
  };
  const auto all = json_of("all", "");
  const auto crop = json_of("crop", "--crop -20,-20,-1,20,-4,5");
  const auto range = json_of("range", "--max-range 4 --range-origin 0,-8.5,1");
  const auto voxel = json_of("voxel", "--voxel 0.3");
  ASSERT_FALSE(all.is_null() || crop.is_null() || range.is_null() || voxel.is_null());
  EXPECT_LT(crop["grid"]["height"].get<int>(), all["grid"]["height"].get<int>());
  EXPECT_EQ(crop["grid"]["width"], all["grid"]["width"]);
  EXPECT_LT(range["grid"]["width"].get<int>(), all["grid"]["width"].get<int>());
  EXPECT_LT(range["grid"]["height"].get<int>(), all["grid"]["height"].get<int>());
  EXPECT_LT(voxel["occupied_voxels"].get<int>(), all["occupied_voxels"].get<int>());
}

TEST(Cli, PlanTakesTheFiltersAndReportsProgressAndTheProofStage) {
  test::TempDir tmp;
  const std::string base = "plan " + kDs + "cross-room.ply --scenario " + kDs +
                           "cross-room.scenario.yaml --time-limit 30 -o ";
  // A crop that leaves the POIs out of the scan is refused, naming them.
  auto out = run(base + tmp.file("crop") + " --crop -20,-20,-1,20,-4,5", tmp);
  EXPECT_EQ(out.code, 1) << out.err;
  EXPECT_NE(out.err.find("A1"), std::string::npos) << out.err;
  auto r = run(base + tmp.file("p") + " --voxel 0.05", tmp);
  ASSERT_EQ(r.code, 0) << r.err;
  // stderr is a file here, not a terminal: a line per stage, no frames (`\r`).
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("% tour\n"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("progress: 100% done\n"), std::string::npos) << r.err;
  std::size_t lines = 0;
  for (std::size_t at = 0; (at = r.err.find("progress: ", at)) != std::string::npos; ++at) ++lines;
  EXPECT_GE(lines, 4u) << r.err;
  EXPECT_LE(lines, 10u) << r.err;
  const auto t = nlohmann::json::parse(test::read_bytes(tmp.file("p/timings.json")));
  for (const char* k : {"load", "octree", "navigability", "visibility", "tour", "proof", "drive"})
    EXPECT_TRUE(t.contains(k)) << k;
  const auto plan = nlohmann::json::parse(test::read_bytes(tmp.file("p/plan.json")));
  if (plan["proof"]["ran"].get<bool>()) {
    EXPECT_GT(t["proof"].get<double>(), 0.0);
  }
  EXPECT_LE(t["tour"].get<double>() + t["proof"].get<double>(), t["total"].get<double>() + 1e-9);
  EXPECT_TRUE(std::filesystem::exists(tmp.file("p/plan.png")));
}

}  // namespace
}  // namespace scantour

namespace scantour {
namespace {

/// Under --json a failing command prints one JSON document on stdout with an "error" object
/// whose message stderr holds too; returns the document.
nlohmann::json json_error(const test::Run& r) {
  EXPECT_NE(r.err.find("scantour: error: "), std::string::npos) << r.err;
  nlohmann::json j;
  EXPECT_NO_THROW(j = nlohmann::json::parse(r.out)) << r.out;
  EXPECT_TRUE(j.contains("error")) << r.out;
  if (!j.contains("error")) return j;
  EXPECT_TRUE(j["error"]["kind"].is_string()) << r.out;
  const std::string message = j["error"].value("message", "");
  EXPECT_FALSE(message.empty()) << r.out;
  EXPECT_NE(r.err.find(message), std::string::npos) << message << "\n" << r.err;
  return j;
}

/// One failing invocation of a command (errors found before any work; those after it: the
/// next test and PathWritesTheDriveAndFailsClearly), with {TMP} for the test's folder.
struct JsonErrorCase {
  const char* name;
  const char* args;
  int code;
};

class CliJsonError : public ::testing::TestWithParam<JsonErrorCase> {};

TEST_P(CliJsonError, IsOneJsonDocumentOnStdoutWithTheExitCodeOfTheTextRun) {
  test::TempDir tmp;
  std::filesystem::create_directories(tmp.file("bench"));
  test::write_bytes(tmp.file("bench/paper_bench.json"), "mine\n");
  test::write_bytes(tmp.file("bad.tsp"), "NAME: x\nTYPE: TSP\nDIMENSION: -3\nEOF\n");
  std::string args = GetParam().args;
  for (auto at = args.find("{TMP}"); at != std::string::npos; at = args.find("{TMP}"))
    args.replace(at, 5, tmp.path());
  for (auto at = args.find("{DS}"); at != std::string::npos; at = args.find("{DS}"))
    args.replace(at, 4, kDs);
  const auto text = run(args, tmp);
  EXPECT_EQ(text.code, GetParam().code) << text.err;
  EXPECT_NE(text.err.find("scantour: error: "), std::string::npos) << text.err;
  EXPECT_EQ(text.out.find("\"error\""), std::string::npos) << text.out;
  const auto json = run("--json " + args, tmp);
  EXPECT_EQ(json.code, GetParam().code) << json.err;
  json_error(json);
}

INSTANTIATE_TEST_SUITE_P(
    EveryCommand, CliJsonError,
    ::testing::Values(JsonErrorCase{"parser", "--no-such-flag", 2},
                      JsonErrorCase{"info", "info {TMP}/missing.pcd", 1},
                      JsonErrorCase{"dataset", "dataset no-such-scene -o {TMP}/d", 2},
                      JsonErrorCase{"map", "map {TMP}/missing.ply -o {TMP}/m", 1},
                      JsonErrorCase{"path",
                                    "path {DS}cross-room.ply --scenario {TMP}/missing.yaml "
                                    "--from 0,-8.5,0 --to 5,-8.5 -o {TMP}/p",
                                    1},
                      JsonErrorCase{"solve", "solve {TMP}/bad.tsp", 1},
                      JsonErrorCase{
                          "plan",
                          "plan {TMP}/missing.ply --scenario {DS}cross-room.scenario.yaml "
                          "-o {TMP}/q",
                          1},
                      JsonErrorCase{"bench", "bench paper --no-histogram -o {TMP}/bench", 1},
                      JsonErrorCase{"revisit", "revisit --states 0 -o {TMP}/r", 2}),
    [](const ::testing::TestParamInfo<JsonErrorCase>& p) { return std::string(p.param.name); });

TEST(Cli, UnderJsonAFailedPlanAndTheFailedWriteOfItsMapsAreOneJsonError) {
  test::TempDir tmp;
  // The cross room with its start in the crossing of the walls: the plan fails once the maps
  // are built; they go to a folder that holds a user's map.png. (A folder that cannot be made,
  // its name a file's, is refused before the work: below.)
  std::string yaml = test::read_bytes(kDs + "cross-room.scenario.yaml");
  const std::string start = "start: {x: 0.0, y: -8.5";
  ASSERT_NE(yaml.find(start), std::string::npos);
  yaml.replace(yaml.find(start), start.size(), "start: {x: 0.0, y: 0.0");
  test::write_bytes(tmp.file("wall.yaml"), yaml);
  std::filesystem::create_directories(tmp.file("out"));
  test::write_bytes(tmp.file("out/map.png"), "x");
  const auto r = run("--json plan " + kDs + "cross-room.ply --scenario " + tmp.file("wall.yaml") +
                         " -o " + tmp.file("out"),
                     tmp);
  EXPECT_EQ(r.code, 1) << r.err;
  const auto j = json_error(r);
  EXPECT_NE(j["error"].value("message", "").find("not on navigable ground"), std::string::npos);
  ASSERT_TRUE(j["error"].contains("also")) << r.out;
  ASSERT_EQ(j["error"]["also"].size(), 1u) << r.out;
  const std::string also = j["error"]["also"][0].value("message", "");
  EXPECT_NE(also.find("map.png"), std::string::npos) << also;
  EXPECT_NE(r.err.find(also), std::string::npos) << r.err;
  EXPECT_EQ(test::read_bytes(tmp.file("out/map.png")), "x");
  test::write_bytes(tmp.file("a-file"), "x");
  const auto f = run("--json plan " + kDs + "cross-room.ply --scenario " + tmp.file("wall.yaml") +
                         " -o " + tmp.file("a-file"),
                     tmp);
  EXPECT_EQ(f.code, 1) << f.err;
  const auto fj = json_error(f);
  EXPECT_NE(fj["error"].value("message", "").find("a-file: exists and is not a folder"),
            std::string::npos)
      << f.out;
  EXPECT_EQ(test::read_bytes(tmp.file("a-file")), "x");
}

TEST(Cli, BenchPaperTakesOverwriteAndKeepsAUsersFileWithoutIt) {
  test::TempDir tmp;
  std::filesystem::create_directories(tmp.file("out"));
  test::write_bytes(tmp.file("out/paper_bench.json"), "mine\n");
  // Refused before any work: the user's file stays as it was.
  auto r = test::run_cli("bench paper -o " + tmp.file("out") + " --no-histogram", tmp);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("--overwrite"), std::string::npos) << r.err;
  EXPECT_EQ(test::read_bytes(tmp.file("out/paper_bench.json")), "mine\n");
  EXPECT_FALSE(std::filesystem::exists(tmp.file("out/cross-room-ours.png")));
  auto h = test::run_cli("bench --help", tmp);
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("--overwrite"), std::string::npos) << h.out;
}

// The revisit command (the revisit layer itself is tested in test_revisit.cpp).
TEST(Cli, RevisitRefusesBadSimulatorOptions) {
  const std::string cli = SCANTOUR_CLI;
  if (!std::filesystem::exists(cli)) GTEST_SKIP() << "the scantour CLI is not built: " << cli;
  const test::TempDir tmp;
  const std::filesystem::path dir = tmp.file("out");
  for (const char* bad : {"--dt -0.1", "--dt nan", "--sigma-bearing 0", "--update-iterations 0",
                          "--min-range 9", "--filter-noise-scale -2", "--gate 30"}) {
    const std::string cmd = cli + " --quiet revisit --states 1 --runs 1 " + bad + " -o " +
                            dir.string() + " > /dev/null 2>&1";
    EXPECT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 2) << bad;
  }
  EXPECT_FALSE(std::filesystem::exists(dir)) << "nothing is written on bad options";
}

TEST(Cli, RevisitOneStateOneRun) {
  const std::string cli = SCANTOUR_CLI;
  if (!std::filesystem::exists(cli)) GTEST_SKIP() << "the scantour CLI is not built: " << cli;
  const test::TempDir tmp;
  const std::filesystem::path dir = tmp.file("out");
  const std::string cmd = cli + " --quiet revisit --states 1 --runs 1 --no-controls --seed 3 -o " +
                          dir.string() + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  for (const char* f : {"table1_reduction.csv", "table3_ratio.csv", "series.csv", "executions.csv",
                        "summary.json", "figure10.png", "figure8_state1.png"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  // The same run again writes the same bytes (allowed); another seed would change the files, so
  // it is refused without --overwrite (exit 1) and accepted with it.
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  const std::string other = cli +
                            " --quiet revisit --states 1 --runs 1 --no-controls --seed 4 -o " +
                            dir.string() + " 2> /dev/null";
  EXPECT_EQ(WEXITSTATUS(std::system(other.c_str())), 1);
  EXPECT_EQ(std::system((other + " --overwrite").c_str()), 0);
}

}  // namespace
}  // namespace scantour

namespace scantour {
namespace {

// The output folder is checked before the work in both modes: a folder holding a plan is
// refused at once (no stage starts), and the user's file is kept.
TEST(Cli, PlanRefusesAFolderHoldingAPlanBeforeTheWorkInBothModes) {
  test::TempDir tmp;
  for (const char* mode : {"stops", "drive"}) {
    const std::string out = tmp.file(std::string("out-") + mode);
    std::filesystem::create_directories(out);
    test::write_bytes(out + "/plan.json", "mine");
    auto r = run("plan " + kDs + "nine-rooms.ply --scenario " + kDs +
                     "nine-rooms.scenario.yaml --observe " + mode + " -o " + out,
                 tmp);
    EXPECT_EQ(r.code, 1) << mode << ": " << r.err;
    EXPECT_NE(r.err.find(out + "/plan.json: exists already"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("progress:"), std::string::npos) << mode << ": the work began\n" << r.err;
    EXPECT_EQ(test::read_bytes(out + "/plan.json"), "mine");
  }
}

// Messages: plurals, no doubled prefixes, a file that is not YAML named without an empty key.
TEST(Cli, MessagesSayOneStopAndNameWhatTheyAreAbout) {
  test::TempDir tmp;
  // One POI: one stop.
  std::string yaml = test::read_bytes(kDs + "cross-room.scenario.yaml");
  yaml = yaml.substr(0, yaml.find("  - {id: A2"));
  test::write_bytes(tmp.file("one.yaml"), yaml);
  auto one = run("plan " + kDs + "cross-room.ply --scenario " + tmp.file("one.yaml") + " -o " +
                     tmp.file("one"),
                 tmp);
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_NE(one.out.find("): 1 stop, "), std::string::npos) << one.out;
  EXPECT_EQ(one.out.find("1 stops"), std::string::npos) << one.out;
  EXPECT_EQ(one.out.find("1 arcs"), std::string::npos) << one.out;
  // Seconds as a person writes them: no run of zeros after the point.
  EXPECT_EQ(one.out.find("000 s"), std::string::npos) << one.out;
  // A drive to the closed central block of the nine rooms: the status and the reason once.
  auto path =
      run("path " + kDs + "nine-rooms.ply --scenario " + kDs +
              "nine-rooms.scenario.yaml --from 22.5,3,0 --to 22.5,22.5 -o " + tmp.file("path"),
          tmp);
  EXPECT_EQ(path.code, 1) << path.err;
  EXPECT_NE(path.err.find("no drive from (22.5, 3) to (22.5, 22.5): no_path: the goal"),
            std::string::npos)
      << path.err;
  EXPECT_EQ(path.err.find("no path: no path"), std::string::npos) << path.err;
  EXPECT_EQ(path.err.find("no_path: no path"), std::string::npos) << path.err;
  // A CSV given as the scenario: the file named, no empty key (": : must be").
  test::write_bytes(tmp.file("pois.csv"), "id,x,y,z\nA,1,2,3\n");
  auto csv = run("info " + kDs + "cross-room.ply --scenario " + tmp.file("pois.csv"), tmp);
  EXPECT_EQ(csv.code, 1);
  EXPECT_NE(csv.err.find(tmp.file("pois.csv") + ":1: the file must be YAML"), std::string::npos)
      << csv.err;
  EXPECT_EQ(csv.err.find(": : "), std::string::npos) << csv.err;
}

// Ground scanned in rows 0.6 m apart: on a 0.25 m grid no cell is navigable, and the message
// says which parameter to change and to what; the value it names works.
TEST(Cli, AGridWithNoNavigableCellNamesTheFillRadiusThatWorks) {
  test::TempDir tmp;
  std::ostringstream xyz;
  for (int i = 0; i <= 50; ++i)
    for (int j = 0; j <= 50; ++j) xyz << 0.6 * i << " " << 0.6 * j << " 0\n";
  for (int k = 0; k < 20; ++k) xyz << "15 15 " << 0.1 * k << "\n";  // a post to look at
  test::write_bytes(tmp.file("gaps.xyz"), xyz.str());
  test::write_bytes(tmp.file("gaps.yaml"),
                    "format: scantour-scenario/1\nname: gaps\nstart: {x: 15.0, y: 5.0, yaw: 0.0}\n"
                    "sensor: {height: 1.2, max_range: 8.0}\nmap: {resolution: 0.5}\n"
                    "pois:\n  - {id: P, x: 15.0, y: 14.0, z: 1.0}\n");
  const std::string base =
      "map " + tmp.file("gaps.xyz") + " --scenario " + tmp.file("gaps.yaml") + " --resolution 0.25";
  auto r = run(base + " -o " + tmp.file("a"), tmp);
  EXPECT_EQ(r.code, 1) << r.err;
  const std::string key = "give `map --fill-radius ";
  const auto at = r.err.find(key);
  ASSERT_NE(at, std::string::npos) << r.err;
  const std::string value =
      r.err.substr(at + key.size(), r.err.find('`', at + key.size()) - at - key.size());
  EXPECT_NE(r.err.find("map: {fill_radius: " + value + "}"), std::string::npos) << r.err;
  auto ok = run(base + " --fill-radius " + value + " -o " + tmp.file("b"), tmp);
  EXPECT_TRUE(ok.code == 0 || ok.code == 3) << value << ": " << ok.err;
  EXPECT_EQ(ok.err.find("navigable"), std::string::npos) << ok.err;
}

}  // namespace
}  // namespace scantour

namespace scantour {
namespace {

planner::ProgressReport report(const std::string& stage, double f, double sf,
                               std::optional<double> left, const std::string& detail) {
  planner::ProgressReport r;
  r.stage = stage;
  r.fraction = f;
  r.stage_fraction = sf;
  r.seconds_left = left;
  r.detail = detail;
  return r;
}

// On a terminal: frames redrawn with `\r`, never cut (a text too wide for the bar loses the bar,
// one too wide for the line is a line of its own), a shorter frame blanks the longer one's
// rest; no estimate unless the planner gives one. Elsewhere: a line per stage.
TEST(Progress, FramesOnATerminalAreWholeAndLogsGetALinePerStage) {
  const std::string detail = "round 120/500, best 151.7";
  std::ostringstream tty;
  cli::ProgressPrinter on_tty(tty, true, 60);
  on_tty(report("tour", 0.4, 0.3, 12.4, detail));
  on_tty(report("tour", 0.5, 0.4, std::nullopt, "x"));
  on_tty(report("proof", 0.8, 0.1, 3.0, std::string(70, 'd')));
  on_tty(report("done", 1.0, 0.0, std::nullopt, ""));
  const std::string t = tty.str();
  // 59 columns: the first text fits without its bar only; the second, shorter, has its bar
  // and blanks the rest of the first; the third fits in no frame: a line, whole.
  const std::string first = "tour       30%, about 12 s left (" + detail + ")";
  const std::string second = "[##########          ] tour       40% (x)";
  EXPECT_EQ(t.find("\r" + first + "\r" + second + std::string(first.size() - second.size(), ' ')),
            0u)
      << t;
  EXPECT_NE(t.find("proof      10%, about 3 s left (" + std::string(70, 'd') + ")\n"),
            std::string::npos)
      << t;
  EXPECT_NE(t.find("\r[####################] done\n"), std::string::npos) << t;
  EXPECT_EQ(cli::progress_text(report("tour", 0.1, 0.05, std::nullopt, "first tour")).find("left"),
            std::string::npos);
  std::ostringstream log;
  cli::ProgressPrinter in_log(log, false, 0);
  for (int k = 0; k < 50; ++k) in_log(report("tour", 0.3 + 0.001 * k, 0.02 * k, 5.0, detail));
  in_log(report("proof", 0.8, 0.1, 3.0, ""));
  in_log(report("done", 1.0, 0.0, std::nullopt, ""));
  EXPECT_EQ(log.str(), "progress:  30% tour\nprogress:  80% proof\nprogress: 100% done\n");
}

TEST(Text, PluralsAndSecondsAsAPersonWritesThem) {
  EXPECT_EQ(count_text(1, "stop"), "1 stop");
  EXPECT_EQ(count_text(0, "stop"), "0 stops");
  EXPECT_EQ(count_text(2, "arc planned", "arcs planned"), "2 arcs planned");
  EXPECT_EQ(count_text(1, "arc planned", "arcs planned"), "1 arc planned");
  EXPECT_EQ(seconds_text(60.0), "60 s");
  EXPECT_EQ(seconds_text(0.25), "0.25 s");
  EXPECT_EQ(seconds_text(1.5), "1.5 s");
  EXPECT_EQ(seconds_text(3600.0), "3600 s");
  EXPECT_EQ(number_text(0.5), "0.5");
  EXPECT_EQ(number_text(-0.0001), "0");
}

}  // namespace
}  // namespace scantour
