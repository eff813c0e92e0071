// The malformed-input suite for commands, options and scenarios (the second table beside
// test_malformed's clouds): each case writes its inputs into a fresh folder, runs one scantour
// command on them and checks the exit code (1 for a bad input, 2 for a bad option, 0 where the
// input is odd but valid), that stderr names the input and the problem, that --json output
// stays JSON, that nothing aborts, hangs or reaches the last handler, and that no run takes
// more than a few seconds.

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "../unit/test_helpers.hpp"

#ifndef SCANTOUR_SOURCE_DIR
#error "SCANTOUR_SOURCE_DIR must name the source folder"
#endif

namespace scantour {
namespace {

namespace fs = std::filesystem;

const std::string kSrc = SCANTOUR_SOURCE_DIR;
const std::string kScan = kSrc + "/datasets/cross-room.pcd";
const std::string kScenario = kSrc + "/datasets/cross-room.scenario.yaml";
const std::string kLatin1 = "\xE9";  // "é" in Latin-1: not UTF-8 on its own

/// The bundled cross-room scenario with `from` replaced by `to` (which must occur).
std::string scenario_with(const std::string& from, const std::string& to) {
  std::string s = test::read_bytes(kScenario);
  const auto at = s.find(from);
  if (at == std::string::npos) throw std::runtime_error("no '" + from + "' in the scenario");
  return s.replace(at, from.size(), to);
}

struct Case {
  std::string name;
  /// Writes the inputs into the folder (its path is the argument).
  std::function<void(const std::string&)> setup;
  /// The arguments; "{d}" stands for the folder.
  std::string args;
  int code;
  /// What stderr must hold (safe_text forms of the names); for codes 1 and 2 it must also hold
  /// "scantour: error: ".
  std::vector<std::string> err_has;
  /// Checks afterwards on the folder and the run (optional).
  std::function<void(const std::string&, const test::Run&)> after;
  /// s, the longest the run may take in the release build (kSlowdown times that under the
  /// sanitizers).
  double seconds = 10.0;
};

void add(std::vector<Case>& c, std::string name, std::function<void(const std::string&)> setup,
         std::string args, int code, std::vector<std::string> err_has,
         std::function<void(const std::string&, const test::Run&)> after = {},
         double seconds = 10.0) {
  c.push_back({std::move(name), std::move(setup), std::move(args), code, std::move(err_has),
               std::move(after), seconds});
}

std::string expand(std::string s, const std::string& dir) {
  for (std::size_t at; (at = s.find("{d}")) != std::string::npos;) s.replace(at, 3, dir);
  return s;
}

void write(const std::string& path, const std::string& bytes) {
  test::write_bytes(path, bytes);
  ASSERT_TRUE(fs::is_regular_file(path)) << path;
}

void fifo(const std::string& path) {
  ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0) << "mkfifo " << path;
}

nlohmann::json parse_json(const std::string& text) {
  auto j = nlohmann::json::parse(text, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << "not JSON:\n" << text;
  return j;
}

const std::string kPath = "path " + kScan + " --scenario " + kScenario + " -o {d}/out";
const std::string kPlan = "plan " + kScan + " --scenario " + kScenario + " -o {d}/out";

/// The bundled cross-room scenario with `key: value` (a vehicle key) in place of its default.
std::string vehicle_with(const std::string& key, const std::string& value) {
  const std::string defaults = "length: 1.2, width: 0.8, height: 1.6, min_turning_radius: 1.5";
  std::string v = defaults;
  const auto at = v.find(key + ": ");
  if (at == std::string::npos) return scenario_with(defaults, defaults + ", " + key + ": " + value);
  const auto end = v.find(',', at);
  v.replace(at, (end == std::string::npos ? v.size() : end) - at, key + ": " + value);
  return scenario_with(defaults, v);
}

/// The incidence (rad) at which plan.json in `dir` observes POI `id`; -1 when it does not.
double incidence_of(const std::string& dir, const std::string& id) {
  const auto j = nlohmann::json::parse(test::read_bytes(dir + "/plan.json"));
  for (const auto& o : j["observations"])
    if (o["poi"] == id && o["incidence_rad"].is_number()) return o["incidence_rad"];
  return -1.0;
}

/// Issue 28: the vehicle checked against what the curves can compute (item 5), and values that
/// were taken silently refused with a message naming the key or option (item 10).
void issue28_cases(std::vector<Case>& c) {
  const auto nothing = [](const std::string&) {};
  const std::string plan_s = "plan " + kScan + " --scenario {d}/s.yaml -o {d}/out";
  const std::string info_s = "info " + kScan + " --scenario {d}/s.yaml";
  auto scenario = [](std::string yaml) {
    return [yaml](const std::string& d) { write(d + "/s.yaml", yaml); };
  };
  // ---- item 5: a turning radius OMPL's curves can compute (SIGABRT in ReedsSheppStateSpace)
  for (const char* r : {"1e-9", "1e-12", "1e-300", "0.0009"})
    add(c, std::string("plan_turning_radius_") + r, scenario(vehicle_with("min_turning_radius", r)),
        plan_s, 1, {"s.yaml: ", "vehicle.min_turning_radius must be within [0.001, 1000] m"});
  add(c, "path_turning_radius_1e-9", scenario(vehicle_with("min_turning_radius", "1e-9")),
      "path " + kScan + " --scenario {d}/s.yaml -o {d}/out --from 0,-8.5,0 --to 1,1", 1,
      {"vehicle.min_turning_radius must be within [0.001, 1000] m"});
  add(c, "plan_turning_radius_1e-3_plans", scenario(vehicle_with("min_turning_radius", "0.001")),
      plan_s, 0, {});
  // A radius the vehicle cannot turn on within the map (cross-room: 23 x 21 m).
  add(c, "plan_turning_radius_beyond_the_map", scenario(vehicle_with("min_turning_radius", "500")),
      plan_s, 1, {"vehicle.min_turning_radius", "500", "cannot turn"});
  // Curves are computed to 1e8 turning radii from the local origin: a scan 150 km long (within
  // the octree's reach at 5 m) is too large for a 1 mm radius.
  add(c, "plan_turning_radius_small_for_the_scan",
      [](const std::string& d) {
        write(d + "/far.xyz", "0 0 0\n1 0 0\n150000 0 0\n");
        write(d + "/s.yaml",
              "start: {x: 0.5, y: 0}\nvehicle: {min_turning_radius: 0.001}\nsensor: {max_range: "
              "10000}\nmap: {resolution: 5}\npois:\n  - {id: P, x: 1, y: 0, z: 0.5}\n");
      },
      "plan {d}/far.xyz --scenario {d}/s.yaml -o {d}/out", 1,
      {"vehicle.min_turning_radius 0.001 m is too small", "turning radii", "at least 0.0015"});
  // Sizes and rates below any vehicle or scanner (denormal ones included).
  for (const auto& [key, value] : std::vector<std::pair<std::string, std::string>>{
           {"width", "1e-308"}, {"length", "4.9e-324"}, {"height", "1e-5"}, {"speed", "1e-310"}})
    add(c, "scenario_vehicle_" + key + "_" + value, scenario(vehicle_with(key, value)), info_s, 1,
        {"vehicle." + key + " must be within"});
  add(c, "scenario_line_rate_denormal",
      scenario(scenario_with("max_range: 3.5", "max_range: 3.5, line_rate: 4.9e-324")), info_s, 1,
      {"sensor.line_rate must be within"});
  add(c, "scenario_angular_resolution_denormal",
      scenario(scenario_with("max_range: 3.5", "max_range: 3.5, angular_resolution: 1e-320")),
      info_s, 1, {"sensor.angular_resolution must be within"});
  add(c, "scenario_beam_spacing_denormal",
      scenario(scenario_with("max_step: 0.1}", "max_step: 0.1, beam_spacing: 1e-310}")), info_s, 1,
      {"map.beam_spacing"});
  add(c, "scenario_max_point_spacing_denormal",
      scenario(scenario_with("max_range: 3.5", "max_range: 3.5, max_point_spacing: 1e-320")),
      info_s, 1, {"sensor.max_point_spacing", "denormal"});
  add(c, "scenario_sensor_height_1e-300",
      scenario(scenario_with("height: 1.2, max_range", "height: 1e-300, max_range")), info_s, 1,
      {"sensor.height must be within"});

  // ---- item 10: normals normalised without overflow, the same direction at any scale
  for (const char* n : {"[1e308, 1e308, 0]", "[1e-154, 1e-154, 0]", "[4.9e-324, 4.9e-324, 0]"})
    add(
        c, std::string("plan_normal_") + n,
        [n](const std::string& d) {
          for (const auto& [name, normal] : {std::pair{"s", std::string(n)}, {"ref", "[1, 1, 0]"}})
            write(d + "/" + name + ".yaml",
                  scenario_with("x: 1.0, y: 1.0, z: 0.8}",
                                "x: 1.0, y: 1.0, z: 0.8, normal: " + normal + "}"));
        },
        plan_s + " --observe drive", 0, {},
        [](const std::string& d, const test::Run&) {
          const std::string ref = "timeout 60 " + std::string(SCANTOUR_CLI) + " plan " + kScan +
                                  " --scenario " + d + "/ref.yaml -o " + d +
                                  "/ref --observe drive >/dev/null 2>&1";
          ASSERT_EQ(std::system(ref.c_str()), 0);
          const double want = incidence_of(d + "/ref", "A1");
          ASSERT_GE(want, 0.0);
          EXPECT_NEAR(incidence_of(d + "/out", "A1"), want, 1e-9);
        });
  add(c, "scenario_normal_zero",
      scenario(scenario_with("x: 1.0, y: 1.0, z: 0.8}",
                             "x: 1.0, y: 1.0, z: 0.8, normal: [0, 0, "
                             "0]}")),
      info_s, 1, {"pois[0].normal"});

  // ---- item 10: integers in range and decimal, as documented
  for (const char* seed : {"-1", "18446744073709551616", "0x10", "0b1", "1e3", "+-1", "1.5"})
    add(c, std::string("plan_seed_") + seed, nothing, kPlan + " --seed " + seed, 2, {"--seed"});
  add(c, "plan_seed_2pow64_minus_1_is_recorded", nothing, kPlan + " --seed 18446744073709551615", 0,
      {}, [](const std::string& d, const test::Run&) {
        const auto j = nlohmann::json::parse(test::read_bytes(d + "/out/plan.json"));
        EXPECT_EQ(j["seed"].get<std::uint64_t>(), 18446744073709551615u);
      });
  // Decimal, as documented: 010 is ten (CLI11 alone read it as octal 8).
  add(c, "plan_seed_010_is_ten", nothing, kPlan + " --seed 010", 0, {},
      [](const std::string& d, const test::Run&) {
        const auto j = nlohmann::json::parse(test::read_bytes(d + "/out/plan.json"));
        EXPECT_EQ(j["seed"].get<std::uint64_t>(), 10u);
      });
  add(c, "solve_seed_negative", nothing, "solve " + kSrc + "/tests/data/tsplib/tri.tsp --seed -1",
      2, {"--seed"});
  add(c, "plan_threads_hex", nothing, kPlan + " --threads 0x2", 2, {"--threads"});
  add(c, "dataset_blocks_too_large_for_int", nothing,
      "dataset district --blocks 4294967298 -o {d}/out", 2, {"--blocks"});
  add(c, "plan_time_limit_hex", nothing, kPlan + " --time-limit 0x10", 2, {"--time-limit"});
  add(c, "path_to_hex", nothing, kPath + " --from 0,-8.5,0 --to 0x5,-8.5", 2, {"--to"});
  add(c, "plan_time_limit_exponent_is_decimal", nothing, kPlan + " --time-limit 6e1", 0, {});

  // ---- item 10: an empty output path names the option (it wrote into the current folder)
  for (const char* cmd : {"plan", "map", "path"})
    add(c, std::string(cmd) + "_output_empty", nothing,
        std::string(cmd) + " " + kScan + " --scenario " + kScenario + " -o ''" +
            (std::string(cmd) == "path" ? " --from 0,-8.5,0 --to 5,-8.5" : ""),
        2, {"--output", "empty"});
  add(c, "plan_scenario_empty", nothing, "plan " + kScan + " --scenario '' -o {d}/out", 2,
      {"--scenario", "empty"});

  // ---- item 10: numbers in YAML are plain scalars; a quoted '7' is a string
  add(c, "scenario_quoted_number", scenario(scenario_with("x: 1.0, y: 1.0", "x: '1.0', y: 1.0")),
      info_s, 1, {"s.yaml:9: pois[0].x: ", "quoted"});
  add(c, "scenario_double_quoted_number",
      scenario(scenario_with("max_range: 3.5", "max_range: \"3.5\"")), info_s, 1,
      {"sensor.max_range: ", "quoted"});
  add(c, "scenario_quoted_boolean",
      scenario(scenario_with("can_reverse: true", "can_reverse: 'true'")), info_s, 1,
      {"vehicle.can_reverse: ", "quoted"});
  add(c, "scenario_hex_number", scenario(scenario_with("x: 1.0, y: 1.0", "x: 0x1, y: 1.0")), info_s,
      1, {"pois[0].x: ", "not a number"});
}

/// Issue 28, item 4: memory bounded by the data, not by the values. Each case runs under the
/// table's 4 GiB limit (AddressLimit below) and its own time limit.
void issue28_memory_cases(std::vector<Case>& c) {
  const std::string plan_s = "plan " + kScan + " --scenario {d}/s.yaml -o {d}/out";
  auto scenario = [](std::string yaml) {
    return [yaml](const std::string& d) { write(d + "/s.yaml", yaml); };
  };
  // A sweep's sensor far from its scan sized the ring-gap tables by its distance: 1e7 m took
  // 2.4 GB and 11 s, 3e7 m ran out of memory, 1e308 asked for a vector beyond max_size().
  for (const char* x : {"1e7", "3e7", "1e308", "-1e308", "1100"})
    add(c, std::string("plan_sweep_sensor_origin_") + x,
        scenario(scenario_with("max_step: 0.1}", std::string("max_step: 0.1, ground: sweep, "
                                                             "sensor_origin: [") +
                                                     x + ", 0, 0]}")),
        plan_s, 1, {"map.sensor_origin", "from the scan's extent", "within 1000 m"});
  // Within the limit (and as map.ground auto, where a far sensor is no sweep): plans.
  for (const char* g : {"sweep, sensor_origin: [900, 0, 0]", "auto, sensor_origin: [1e308, 0, 0]"})
    add(c, std::string("plan_sensor_origin_") + g,
        scenario(scenario_with("max_step: 0.1}", std::string("max_step: 0.1, ground: ") + g + "}")),
        plan_s, 0, {});
  // map.max_voxels: the documented maximum (2^40) with a 67-byte tree of 2^36 voxels ran out
  // of memory in 0.1 s; the maximum is now 2^26 and the tree is refused before it is expanded.
  const auto tree67 = [](const std::string& d) {
    std::string bt = "# Octomap OcTree binary file\nid OcTree\nsize 5\nres 0.1\ndata\n";
    for (int k = 1; k < 4; ++k) bt += std::string("\x03\x00", 2);
    bt += std::string("\x02\x00", 2);  // an occupied leaf at depth 4: 8^12 voxels
    ASSERT_EQ(bt.size(), 67u);
    write(d + "/t.bt", bt);
  };
  const std::string bt_scenario =
      "start: {x: 0, y: 0}\nvehicle: {length: 1.2, width: 0.8, height: 1.6, min_turning_radius: "
      "1.5}\nmap: {resolution: 0.1, max_voxels: ";
  const std::string pois = "}\npois:\n  - {id: P, x: 1, y: 1, z: 0.5}\n";
  add(c, "map_max_voxels_2pow40_bt_67_bytes",
      [=](const std::string& d) {
        tree67(d);
        write(d + "/s.yaml", bt_scenario + "1099511627776" + pois);
      },
      "map {d}/t.bt --scenario {d}/s.yaml -o {d}/out", 1, {"s.yaml", "map.max_voxels", "67108864"});
  add(c, "map_max_voxels_2pow26_bt_67_bytes",
      [=](const std::string& d) {
        tree67(d);
        write(d + "/s.yaml", bt_scenario + "67108864" + pois);
      },
      "map {d}/t.bt --scenario {d}/s.yaml -o {d}/out", 1,
      {"t.bt", "expands to more than 67108864", "map.max_voxels"});
  // Colocated POIs: a picture draws one sight line per place seen from and POI place (1,000
  // POIs at one point of the 2 x 2 district wrote a 206 MB plan.svg of a million paths).
  add(
      c, "plan_300_colocated_pois_svg_bounded",
      [](const std::string& d) {
        std::string more;
        for (int k = 0; k < 300; ++k)
          more += "\n  - {id: C" + std::to_string(k) + ", x: 1.0, y: 1.0, z: 0.8}";
        write(d + "/s.yaml",
              scenario_with("x: 1.0, y: 1.0, z: 0.8}", "x: 1.0, y: 1.0, z: 0.8}" + more));
      },
      plan_s, 0, {},
      [](const std::string& d, const test::Run&) {
        const std::string svg = test::read_bytes(d + "/out/plan.svg");
        std::size_t paths = 0;
        for (auto at = svg.find("<path"); at != std::string::npos; at = svg.find("<path", at + 1))
          ++paths;
        // The room, the drive and the markers, plus at most one line per stop and POI place.
        EXPECT_LT(paths, 2000u) << "plan.svg holds " << paths << " paths";
        const auto j = nlohmann::json::parse(test::read_bytes(d + "/out/plan.json"));
        EXPECT_TRUE(j["unobserved"].empty()) << "each POI keeps its id and is observed";
      },
      30.0);
  // 2,000 POIs at one point of the 2 x 2 district with --time-limit 10: out of memory after
  // 54 s (issue 28), then 7.5 s and 330 MB; merged into one node, 0.9 s and 118 MB. Within the
  // limit + 10% + 0.5 s, every id observed.
  add(
      c, "plan_district_2000_colocated_pois_merged",
      [](const std::string& d) {
        const std::string gen = std::string(SCANTOUR_CLI) +
                                " dataset district --blocks 2 --pois 1 " + "--seed 1 -o " + d +
                                "/dist >/dev/null 2>&1";
        ASSERT_EQ(std::system(gen.c_str()), 0) << gen;
        std::string sc = test::read_bytes(d + "/dist/district.scenario.yaml");
        const auto at = sc.find("  - {id: ");
        ASSERT_NE(at, std::string::npos);
        const std::string place = sc.substr(sc.find(", x: ", at));  // ", x: .., z: ..}\n"
        sc.resize(at);
        for (int k = 0; k < 2000; ++k) sc += "  - {id: C" + std::to_string(k) + place;
        write(d + "/s.yaml", sc);
      },
      "plan {d}/dist/district.ply --scenario {d}/s.yaml -o {d}/out --time-limit 10", 0, {},
      [](const std::string& d, const test::Run&) {
        const auto j = nlohmann::json::parse(test::read_bytes(d + "/out/plan.json"));
        std::size_t observed = 0;
        for (const auto& s : j["stops"]) observed += s["observes"].size();
        EXPECT_EQ(observed, 2000u) << "each POI keeps its id and is observed";
        ASSERT_TRUE(j.contains("merged_pois"));
        ASSERT_EQ(j["merged_pois"]["sets"].size(), 1u);
        EXPECT_EQ(j["merged_pois"]["sets"][0].size(), 2000u);
        EXPECT_LT(test::read_bytes(d + "/out/plan.svg").size(), 2'000'000u);
      },
      11.5);
  // `map` with 2,000 POIs at one point: 2,000 direct viewpoints that each saw 2,000 POIs (a
  // 122 MB viewpoints.json and 1.25 GB on the district); now one POI listing the others.
  add(
      c, "map_2000_colocated_pois_merged",
      [](const std::string& d) {
        std::string more;
        for (int k = 0; k < 2000; ++k)
          more += "\n  - {id: C" + std::to_string(k) + ", x: 1.0, y: 1.0, z: 0.8}";
        write(d + "/s.yaml",
              scenario_with("x: 1.0, y: 1.0, z: 0.8}", "x: 1.0, y: 1.0, z: 0.8}" + more));
      },
      "map " + kScan + " --scenario {d}/s.yaml -o {d}/out", 0, {},
      [](const std::string& d, const test::Run&) {
        const std::string text = test::read_bytes(d + "/out/viewpoints.json");
        EXPECT_LT(text.size(), 1'000'000u);
        const auto j = nlohmann::json::parse(text);
        ASSERT_EQ(j["pois"].size(), 4u);
        EXPECT_EQ(j["pois"][0]["id"], "A1");
        EXPECT_EQ(j["pois"][0]["merged"].size(), 2000u);
        EXPECT_EQ(j["viewpoints"].size(), 4u);
      });
  // The district's documented maximum ran out of memory after 21 s; see docs/cli.md.
  add(c, "dataset_district_blocks_over_the_maximum", [](const std::string&) {},
      "dataset district --blocks 30 -o {d}/out", 2, {"--blocks", "not in range 1 to 20"});
}

std::vector<Case> cases() {
  std::vector<Case> c;
  const auto nothing = [](const std::string&) {};

  // ---- defect 1: text that is not UTF-8, in messages and in JSON -----------------------------
  add(
      c, "json_info_non_utf8_name_and_quoted_bytes",
      [](const std::string& d) { write(d + "/bad" + kLatin1 + ".pcd", "garbage\xE9\xFF\n"); },
      "--json info {d}/bad" + kLatin1 + ".pcd", 1, {"bad\\xE9.pcd: ", "'garbage\\xE9\\xFF'"},
      [](const std::string&, const test::Run& r) {
        const auto j = parse_json(r.out);
        EXPECT_NE(j["files"][0]["error"].get<std::string>().find("garbage\\xE9\\xFF"),
                  std::string::npos);
      });
  add(
      c, "json_info_cloud_with_a_latin1_name",
      [](const std::string& d) { fs::copy_file(kScan, d + "/x" + kLatin1 + ".pcd"); },
      "--json info {d}/x" + kLatin1 + ".pcd", 0, {},
      [](const std::string&, const test::Run& r) {
        const auto j = parse_json(r.out);
        const std::string p = j["files"][0]["path"];
        EXPECT_NE(p.find("x\\xE9.pcd"), std::string::npos) << p;
      });
  add(
      c, "json_solve_tsplib_name_in_latin1",
      [](const std::string& d) {
        write(d + "/cafe.tsp",
              "NAME : caf\xE9\nTYPE : TSP\nDIMENSION : 4\nEDGE_WEIGHT_TYPE : EXPLICIT\n"
              "EDGE_WEIGHT_FORMAT : UPPER_ROW\nEDGE_WEIGHT_SECTION\n1 5 2\n1 5\n1\nEOF\n");
      },
      "--json solve {d}/cafe.tsp", 0, {},
      [](const std::string&, const test::Run& r) {
        EXPECT_EQ(parse_json(r.out)["name"], "caf\\xE9");
      });
  c.push_back({"plan_latin1_scenario_name_and_poi_id",
               [](const std::string& d) {
                 std::string s = scenario_with("name: cross-room", "name: caf" + kLatin1);
                 write(d + "/s.yaml", s.replace(s.find("id: A1,"), 7,
                                                "id: A" + kLatin1 + "\x01,"));  // and a control
               },
               "--json plan " + kScan + " --scenario {d}/s.yaml -o {d}/out",
               0,
               {},
               [](const std::string& d, const test::Run& r) {
                 EXPECT_EQ(parse_json(r.out)["status"], "complete");
                 const auto plan = parse_json(test::read_bytes(d + "/out/plan.json"));
                 EXPECT_NE(plan.dump().find("A\\\\xE9\\\\x01"), std::string::npos);
                 EXPECT_FALSE(fs::exists(d + "/out/route.geojson"));  // not georeferenced
                 EXPECT_GT(fs::file_size(d + "/out/plan.svg"), 1000u);
                 EXPECT_GT(fs::file_size(d + "/out/plan.png"), 1000u);
               }});
  add(
      c, "json_scenario_error_quoting_latin1",
      [](const std::string& d) {
        write(d + "/s.yaml", scenario_with("pois:", "observe: st" + kLatin1 + "ps\npois:"));
      },
      "--json info " + kScan + " --scenario {d}/s.yaml", 1, {"s.yaml:", "'st\\xE9ps'"},
      [](const std::string&, const test::Run& r) {
        EXPECT_NE(parse_json(r.out)["error"]["message"].get<std::string>().find("st\\xE9ps"),
                  std::string::npos);
      });
  add(c, "json_usage_error_with_a_latin1_value", nothing,
      "--json info " + kScan + " --voxel 1" + kLatin1, 2, {"--voxel"},
      [](const std::string&, const test::Run& r) {
        EXPECT_TRUE(parse_json(r.out).contains("error"));
      });

  // ---- defect 7: inputs that are not regular files, for the commands test_malformed skips ----
  add(c, "solve_a_folder", [](const std::string& d) { fs::create_directory(d + "/x.tsp"); },
      "solve {d}/x.tsp", 1, {"{d}/x.tsp: is a folder"});
  add(
      c, "solve_a_fifo", [](const std::string& d) { fifo(d + "/x.tsp"); }, "--json solve {d}/x.tsp",
      1, {"{d}/x.tsp: is a FIFO"},
      [](const std::string&, const test::Run& r) { parse_json(r.out); });
  add(c, "solve_coverage_json_fifo", [](const std::string& d) { fifo(d + "/x.json"); },
      "solve {d}/x.json", 1, {"{d}/x.json: is a FIFO"});
  add(c, "solve_a_device", nothing, "solve /dev/zero", 1, {"/dev/zero: is a device"});
  add(c, "path_scan_fifo", [](const std::string& d) { fifo(d + "/x.pcd"); },
      "path {d}/x.pcd --scenario " + kScenario + " --from 0,-8.5,0 --to 5,-8.5 -o {d}/out", 1,
      {"{d}/x.pcd: is a FIFO"});
  add(c, "path_scenario_fifo", [](const std::string& d) { fifo(d + "/s.yaml"); },
      "path " + kScan + " --scenario {d}/s.yaml --from 0,-8.5,0 --to 5,-8.5 -o {d}/out", 1,
      {"{d}/s.yaml: is a FIFO"});
  add(c, "path_bt_folder", [](const std::string& d) { fs::create_directory(d + "/x.bt"); },
      "path {d}/x.bt --scenario " + kScenario + " --from 0,-8.5,0 --to 5,-8.5 -o {d}/out", 1,
      {"{d}/x.bt: is a folder"});
  add(c, "info_scenario_fifo", [](const std::string& d) { fifo(d + "/s.yaml"); },
      "info " + kScan + " --scenario {d}/s.yaml", 1, {"{d}/s.yaml: is a FIFO"});
  add(c, "info_scenario_device", nothing, "info " + kScan + " --scenario /dev/null", 1,
      {"/dev/null: is a device"});
  add(c, "bench_datasets_scenario_fifo",
      [](const std::string& d) {
        fs::create_directory(d + "/ds");
        fs::copy_file(kSrc + "/datasets/cross-room.ply", d + "/ds/cross-room.ply");
        fifo(d + "/ds/cross-room.scenario.yaml");
      },
      "bench paper --datasets {d}/ds -o {d}/out", 1,
      {"{d}/ds/cross-room.scenario.yaml: is a FIFO"});

  // ---- defect 8: angles wrapped, non-finite refused ------------------------------------------
  add(c, "path_from_yaw_1e10", nothing, kPath + " --from 0,-8.5,1e10 --to 5,-8.5,-1e10", 0, {},
      [](const std::string&, const test::Run& r) {
        EXPECT_NE(r.out.find("found"), std::string::npos) << r.out;
      });
  add(c, "path_from_yaw_nan", nothing, kPath + " --from 0,-8.5,nan --to 5,-8.5", 2,
      {"--from", "not a finite number"});
  add(c, "path_to_x_inf", nothing, kPath + " --from 0,-8.5,0 --to inf,-8.5", 2,
      {"--to", "not a finite number"});
  add(c, "plan_scenario_start_yaw_1e10",
      [](const std::string& d) { write(d + "/s.yaml", scenario_with("yaw: 0.0}", "yaw: 1e10}")); },
      "plan " + kScan + " --scenario {d}/s.yaml -o {d}/out", 0, {});
  add(c, "scenario_start_yaw_nan",
      [](const std::string& d) { write(d + "/s.yaml", scenario_with("yaw: 0.0}", "yaw: .nan}")); },
      "info " + kScan + " --scenario {d}/s.yaml", 1, {"s.yaml: ", "start.yaw"});

  // ---- defect 10 and 12: scenario values range-checked, the key named --------------------------
  add(c, "scenario_max_range_1e9",
      [](const std::string& d) {
        write(d + "/s.yaml", scenario_with("max_range: 3.5", "max_range: 1e9"));
      },
      "plan " + kScan + " --scenario {d}/s.yaml -o {d}/out", 1,
      {"s.yaml: ", "sensor.max_range must be at most 10000"});
  add(c, "scenario_sensor_height_1e6",
      [](const std::string& d) {
        write(d + "/s.yaml", scenario_with("height: 1.2, max_range", "height: 1e6, max_range"));
      },
      "info " + kScan + " --scenario {d}/s.yaml", 1, {"sensor.height must be at most"});
  add(c, "scenario_vehicle_height_1e9",
      [](const std::string& d) {
        write(d + "/s.yaml", scenario_with("height: 1.6", "height: 1e9"));
      },
      "info " + kScan + " --scenario {d}/s.yaml", 1, {"vehicle.height must be at most"});
  add(c, "scenario_line_rate_inf",
      [](const std::string& d) {
        write(d + "/s.yaml", scenario_with("max_range: 3.5", "max_range: 3.5, line_rate: .inf"));
      },
      "info " + kScan + " --scenario {d}/s.yaml", 1, {"sensor.line_rate"});
  add(c, "scenario_duplicate_top_level_key",
      [](const std::string& d) {
        write(d + "/s.yaml", scenario_with("pois:", "start: {x: 5, y: 5}\npois:"));
      },
      "info " + kScan + " --scenario {d}/s.yaml", 1,
      {"s.yaml:8: start: is given twice (first on line 4)"});
  add(c, "scenario_duplicate_nested_key",
      [](const std::string& d) {
        write(d + "/s.yaml", scenario_with("max_range: 3.5", "max_range: 3.5, max_range: 50"));
      },
      "info " + kScan + " --scenario {d}/s.yaml", 1, {"sensor.max_range: is given twice"});
  add(c, "scenario_duplicate_poi_key",
      [](const std::string& d) {
        write(d + "/s.yaml", scenario_with("x: 1.0, y: 1.0", "x: 1.0, x: 2.0, y: 1.0"));
      },
      "info " + kScan + " --scenario {d}/s.yaml", 1, {"pois[0].x: is given twice"});

  // ---- defect 12: options range-checked (exit 2, the option named) --------------------------
  add(c, "voxel_1e-300", nothing, "info " + kScan + " --voxel 1e-300", 1,
      {kScan + ": a voxel size of 1e-300 m gives", "use a larger voxel"});
  add(c, "voxel_nan", nothing, "info " + kScan + " --voxel nan", 2, {"--voxel"});
  add(c, "resolution_negative", nothing, kPlan + " --resolution -1", 2,
      {"--resolution", "outside 0.01 to 5"});
  add(c, "resolution_nan", nothing, kPlan + " --resolution nan", 2, {"--resolution"});
  add(c, "resolution_below_documented", nothing, kPlan + " --resolution 0.001", 2,
      {"--resolution", "outside 0.01 to 5"});
  add(c, "fill_radius_nan", nothing,
      "map " + kScan + " --scenario " + kScenario + " -o {d}/out --fill-radius nan", 2,
      {"--fill-radius"});
  add(c, "time_limit_nan_plan", nothing, kPlan + " --time-limit nan", 2, {"--time-limit"});
  add(c, "time_limit_inf_solve", nothing,
      "solve " + kSrc + "/tests/data/tsplib/tri.tsp --time-limit inf", 2, {"--time-limit"});
  add(c, "min_range_inf", nothing, "info " + kScan + " --min-range inf", 2, {"--min-range"});
  add(c, "max_range_nan", nothing, "info " + kScan + " --max-range nan", 2, {"--max-range"});
  add(c, "crop_with_nan", nothing, "info " + kScan + " --crop 0,0,0,nan,1,1", 2, {"--crop"});
  add(c, "origin_inf", nothing, "info " + kScan + " --origin 0,-inf,0", 2, {"--origin"});
  add(c, "ray_origin_nan", nothing, "map " + kScan + " -o {d}/out --ray-origin 0,0,nan", 2,
      {"--ray-origin"});
  add(c, "revisit_dt_nan", nothing, "revisit --dt nan -o {d}/out", 2, {"--dt"});
  add(c, "revisit_dt_tiny", nothing, "revisit --dt 1e-300 -o {d}/out", 2, {"--dt"});
  add(c, "revisit_sigma_inf", nothing, "revisit --sigma-range inf -o {d}/out", 2,
      {"--sigma-range"});

  // ---- defect 11: a user's own timings.json stays ---------------------------------------------
  add(
      c, "plan_keeps_a_users_timings_json",
      [](const std::string& d) {
        fs::create_directory(d + "/out");
        write(d + "/out/timings.json", "my own timings\n");
      },
      kPlan, 1, {"{d}/out/timings.json: exists already"},
      [](const std::string& d, const test::Run&) {
        EXPECT_EQ(test::read_bytes(d + "/out/timings.json"), "my own timings\n");
        EXPECT_FALSE(fs::exists(d + "/out/plan.json")) << "a refused run writes nothing";
      });
  add(
      c, "plan_rerun_replaces_its_own_timings_json",
      [](const std::string& d) {
        // The first run, as the case's own run will be (its output beside the inputs).
        const std::string cmd = "timeout 60 " + std::string(SCANTOUR_CLI) + " " + expand(kPlan, d) +
                                " >/dev/null 2>" + d + "/first.err";
        ASSERT_EQ(std::system(cmd.c_str()), 0) << test::read_bytes(d + "/first.err");
        ASSERT_TRUE(fs::is_regular_file(d + "/out/timings.json"));
      },
      // The folder is checked before the work now (docs/cli.md): a rerun needs --overwrite.
      kPlan, 1, {"plan.json: exists already"},
      [](const std::string& d, const test::Run&) {
        EXPECT_TRUE(parse_json(test::read_bytes(d + "/out/timings.json")).contains("total"));
      });
  add(
      c, "revisit_keeps_a_users_timings_json",
      [](const std::string& d) {
        fs::create_directory(d + "/out");
        write(d + "/out/timings.json", "{\"mine\": 1}\n");
      },
      "revisit --states 1 --runs 1 --no-controls --dt 1 -o {d}/out", 1,
      {"{d}/out/timings.json: exists already"},
      [](const std::string& d, const test::Run&) {
        EXPECT_EQ(test::read_bytes(d + "/out/timings.json"), "{\"mine\": 1}\n");
        EXPECT_FALSE(fs::exists(d + "/out/summary.json"));
      });
  issue28_cases(c);
  issue28_memory_cases(c);
  return c;
}

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name;
}

// The time limit is for the release build; the sanitizers run about four times slower.
using test::kSlowdown;

/// Every run of the table gets at most 4 GiB of address space (issue 28: a value must not
/// size the memory), set on the test process around the run and inherited by the CLI. Not
/// under the sanitizers, whose shadow memory is address space of its own; there the peak RSS
/// is checked instead (as it is in every build).
constexpr rlim_t kMemoryLimit = rlim_t{4} << 30;
class AddressLimit {
 public:
  AddressLimit() {
    if (kSlowdown != 1.0 || ::getrlimit(RLIMIT_AS, &old_) != 0) return;
    rlimit lim = old_;
    lim.rlim_cur = std::min(old_.rlim_max, kMemoryLimit);
    set_ = ::setrlimit(RLIMIT_AS, &lim) == 0;
  }
  ~AddressLimit() {
    if (set_) ::setrlimit(RLIMIT_AS, &old_);
  }
  AddressLimit(const AddressLimit&) = delete;
  AddressLimit& operator=(const AddressLimit&) = delete;

 private:
  rlimit old_{};
  bool set_ = false;
};

class Commands : public ::testing::TestWithParam<Case> {};

TEST_P(Commands, ExitCodeMessageAndNoCrash) {
  const Case& c = GetParam();
  test::TempDir tmp;
  const std::string d = tmp.file("in");
  fs::create_directories(d);
  c.setup(d);
  if (HasFatalFailure()) return;
  const auto t0 = std::chrono::steady_clock::now();
  const test::Run r = [&] {
    AddressLimit limit;
    return test::run_cli(expand(c.args, d), tmp);
  }();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  SCOPED_TRACE("scantour " + expand(c.args, d) + "\nstderr:\n" + r.err);
  EXPECT_EQ(r.code, c.code);
  EXPECT_LT(seconds, c.seconds * kSlowdown) << "the run took " << seconds << " s";
  // The largest child waited for (the setup's runs included): under the limit either way.
  rusage use{};
  ASSERT_EQ(::getrusage(RUSAGE_CHILDREN, &use), 0);
  EXPECT_LT(static_cast<double>(use.ru_maxrss) * 1024.0, static_cast<double>(kMemoryLimit))
      << "a run's peak RSS was " << use.ru_maxrss / 1024 << " MB";
  for (const char* bad : {"internal:", "Sanitizer", "runtime error", "Assertion", "terminate"})
    EXPECT_EQ(r.err.find(bad), std::string::npos) << "stderr holds '" << bad << "'";
  if (c.code == 1 || c.code == 2) {
    EXPECT_NE(r.err.find("scantour: error: "), std::string::npos);
  }
  for (const auto& needle : c.err_has)
    EXPECT_NE(r.err.find(expand(needle, d)), std::string::npos)
        << "stderr does not hold '" << expand(needle, d) << "'";
  if (c.args.rfind("--json", 0) == 0 && c.code != 0) {
    const auto j = parse_json(r.out);
    EXPECT_TRUE(j.contains("error") || j.contains("files")) << r.out;
  }
  if (c.after) c.after(d, r);
}

INSTANTIATE_TEST_SUITE_P(Malformed, Commands, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           std::string n = i.param.name;
                           for (char& ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

TEST(CommandsTable, HoldsAtLeastFortyCases) {
  EXPECT_GE(cases().size(), 40u);
}

}  // namespace
}  // namespace scantour
