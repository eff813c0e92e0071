#include <gtest/gtest.h>

#include "scantour/io/scenario_io.hpp"

namespace scantour {
namespace {

const char* kGood = R"(format: scantour-scenario/1
name: test
epsg: 25832
start: {x: 1.5, y: -2, yaw: 0.25}
vehicle: {length: 2.0, width: 1.0, min_turning_radius: 3.0, can_reverse: false}
sensor: {height: 1.5, max_range: 20}
map: {resolution: 0.2}
pois:
  - {id: P1, x: 1, y: 2, z: 0.5}
  - {id: P2, x: 4, y: 5, z: 1.5}
)";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

TEST(Scenario, ParsesAllSections) {
  auto r = io::parse_scenario(kGood, "good.yaml");
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->name, "test");
  EXPECT_EQ(r->epsg, 25832);
  EXPECT_DOUBLE_EQ(r->start.y, -2.0);
  EXPECT_DOUBLE_EQ(r->vehicle.min_turning_radius, 3.0);
  EXPECT_FALSE(r->vehicle.can_reverse);
  EXPECT_DOUBLE_EQ(r->vehicle.height, VehicleParams{}.height);  // default kept
  EXPECT_DOUBLE_EQ(r->map.resolution, 0.2);
  ASSERT_EQ(r->pois.size(), 2u);
  EXPECT_EQ(r->pois[1].id, "P2");
  EXPECT_DOUBLE_EQ(r->pois[1].position.z(), 1.5);
}

TEST(Scenario, FormatRoundTrips) {
  auto r = io::parse_scenario(kGood, "good.yaml");
  ASSERT_TRUE(r.ok());
  const std::string text = io::format_scenario(*r, "round trip");
  auto again = io::parse_scenario(text, "again.yaml");
  ASSERT_TRUE(again.ok()) << again.status().message();
  EXPECT_EQ(io::format_scenario(*again, "round trip"), text);
}

struct BadCase {
  const char* from;
  const char* to;
  const char* expect;  // a part of the message
};

class ScenarioRejects : public ::testing::TestWithParam<BadCase> {};

TEST_P(ScenarioRejects, WithAMessageNamingTheKey) {
  const BadCase& c = GetParam();
  auto r = io::parse_scenario(replace(kGood, c.from, c.to), "bad.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("bad.yaml"), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find(c.expect), std::string::npos) << r.status().message();
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ScenarioRejects,
    ::testing::Values(
        BadCase{"min_turning_radius: 3.0", "min_turning_radius: -1", "vehicle.min_turning_radius"},
        BadCase{"width: 1.0", "width: 1.0, wheels: 4", "vehicle.wheels"},
        BadCase{"map: {resolution: 0.2}", "map: {resolution: 0.2}\ncolour: red", "colour"},
        BadCase{"max_range: 20", "max_range: .nan", "sensor.max_range"},
        BadCase{"max_range: 20", "max_range: twenty", "sensor.max_range"},
        BadCase{"resolution: 0.2", "resolution: 0", "map.resolution"},
        BadCase{"id: P2", "id: P1", "used twice"}, BadCase{"z: 1.5", "z: .inf", "pois[1].z"},
        BadCase{"start: {x: 1.5, y: -2, yaw: 0.25}", "", "start"},
        BadCase{"can_reverse: false", "can_reverse: maybe", "vehicle.can_reverse"},
        BadCase{"format: scantour-scenario/1", "format: scantour-scenario/9", "format"},
        BadCase{"pois:", "pois: 3\nunused:", "unused"},
        BadCase{"  - {id: P1", "  - {id: P1 ]", "not valid YAML"},
        BadCase{"resolution: 0.2", "resolution: 0.2, max_voxels: 2.5", "map.max_voxels"},
        BadCase{"resolution: 0.2", "resolution: 0.2, max_voxels: 0", "map.max_voxels"},
        BadCase{"width: 1.0", "width: 1.0, max_reverse: 0", "vehicle.max_reverse"},
        BadCase{"width: 1.0", "width: 1.0, max_reverse: -2", "vehicle.max_reverse"},
        BadCase{"width: 1.0", "width: 1.0, max_reverse: .inf", "vehicle.max_reverse"},
        BadCase{"width: 1.0", "width: 1.0, max_reverse: 1e-310", "vehicle.max_reverse"},
        BadCase{"width: 1.0", "width: 1.0, max_reverse: ten", "vehicle.max_reverse"},
        BadCase{"width: 1.0", "width: 1.0, reverse_cost: -0.5", "vehicle.reverse_cost"},
        BadCase{"width: 1.0", "width: 1.0, reverse_cost: .nan", "vehicle.reverse_cost"}));

TEST(Scenario, ReverseLimitsAreReadAndWrittenBack) {
  auto plain = io::parse_scenario(kGood, "good.yaml");
  ASSERT_TRUE(plain.ok()) << plain.status().message();
  EXPECT_FALSE(plain->vehicle.max_reverse.has_value());  // unlimited by default
  EXPECT_EQ(plain->vehicle.reverse_cost, 1.0);
  const std::string text = io::format_scenario(*plain);
  EXPECT_EQ(text.find("max_reverse"), std::string::npos) << "defaults are not written";
  EXPECT_EQ(text.find("reverse_cost"), std::string::npos) << "defaults are not written";
  auto r = io::parse_scenario(
      replace(kGood, "width: 1.0", "width: 1.0, max_reverse: 10, reverse_cost: 0.25"), "good.yaml");
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_TRUE(r->vehicle.max_reverse.has_value());
  EXPECT_EQ(*r->vehicle.max_reverse, 10.0);
  EXPECT_EQ(r->vehicle.reverse_cost, 0.25);
  auto again = io::parse_scenario(io::format_scenario(*r), "again.yaml");
  ASSERT_TRUE(again.ok()) << again.status().message();
  EXPECT_EQ(again->vehicle.max_reverse, r->vehicle.max_reverse);
  EXPECT_EQ(again->vehicle.reverse_cost, 0.25);
}

TEST(Scenario, NamesAndIdsThatNeedQuotesRoundTrip) {
  for (const std::string name : {"\tfr079", " lead", "trail ", "a: b", "#x", "q\"uote", "back\\s",
                                 "-dash", "caf\xc3\xa9", "true", "1e3"}) {
    auto r = io::parse_scenario(kGood, "good.yaml");
    ASSERT_TRUE(r.ok());
    r->name = name;
    r->pois[0].id = name;
    const std::string once = io::format_scenario(*r);
    auto again = io::parse_scenario(once, "again.yaml");
    ASSERT_TRUE(again.ok()) << name << ": " << again.status().message() << "\n" << once;
    EXPECT_EQ(again->name, name);
    EXPECT_EQ(again->pois[0].id, name);
    EXPECT_EQ(io::format_scenario(*again), once);
  }
}

TEST(Scenario, MaxVoxelsIsReadAndWrittenBack) {
  auto r = io::parse_scenario(
      replace(kGood, "resolution: 0.2", "resolution: 0.2, max_voxels: 5000"), "good.yaml");
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_TRUE(r->map.max_voxels.has_value());
  EXPECT_EQ(*r->map.max_voxels, 5000u);
  auto again = io::parse_scenario(io::format_scenario(*r), "again.yaml");
  ASSERT_TRUE(again.ok()) << again.status().message();
  EXPECT_EQ(again->map.max_voxels, r->map.max_voxels);
}

TEST(Scenario, UnknownKeyMessageHasTheLine) {
  auto r = io::parse_scenario(replace(kGood, "width: 1.0", "width: 1.0, wheels: 4"), "s.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("s.yaml:5"), std::string::npos) << r.status().message();
}

TEST(Scenario, PoiFarOutsideTheScanIsRejected) {
  auto r = io::parse_scenario(kGood, "good.yaml");
  ASSERT_TRUE(r.ok());
  Box3d scan;
  scan.extend(Vec3d(-5, -5, 0));
  scan.extend(Vec3d(10, 10, 3));
  EXPECT_TRUE(r->validate_against(scan, 1.0).ok());
  r->pois[0].position = Vec3d(500, 2, 0.5);
  const Status s = r->validate_against(scan, 1.0);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("POI 'P1'"), std::string::npos) << s.message();
}

TEST(Scenario, ReadMissingFileIsAnIoError) {
  auto r = io::read_scenario("/nonexistent/scenario.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kIoError);
  EXPECT_NE(r.status().message().find("/nonexistent/scenario.yaml"), std::string::npos);
}

}  // namespace
}  // namespace scantour
