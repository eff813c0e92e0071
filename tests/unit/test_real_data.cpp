// scantour's intake on the real scans in ../shared/data/real. The expected point counts are
// those of ../shared/data/real/SOURCES.md. Skips when ../shared is not beside the repo.

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>

#include "scantour/cloud/cloud.hpp"

namespace scantour {
namespace {

struct Expected {
  std::uint64_t read;
  std::uint64_t zeros;  ///< returns at exactly (0,0,0) (SOURCES.md, data-quality notes)
};

// From SOURCES.md.
const std::map<std::string, Expected> kCounts = {
    {"pcl-room/room_scan1.pcd", {112586, 0}},
    {"pcl-room/room_scan2.pcd", {112624, 0}},
    {"fr079-corridor/geb079_occupied_voxels.pcd", {185673, 0}},
    {"pjlab-indoor-hall/factory_calib_1.pcd", {113255, 0}},
    {"pjlab-street/lidar2camera_manual_calib_0.pcd", {78238, 0}},
    {"pjlab-street/top_center_lidar_2021-10-26-16-21-29-468.pcd", {80787, 0}},
    {"smrt-velodyne/251370668.pcd", {69088, 5032}},
    {"smrt-velodyne/251371071.pcd", {69792, 5107}},
    {"smrt-velodyne/target_251370668.ply", {69088, 5032}},
    {"smrt-velodyne/merged_2frames.pcd", {128741, 0}},
    {"kitti00/000000.bin", {124668, 0}},
    {"kitti00/000000.pcd", {124668, 0}},
    {"kitti00/frames0-5_merged_voxel10cm.pcd", {186130, 0}},
    {"isprs-airborne/samp11-utm.pcd", {38010, 0}},
    {"las/simple.las", {1065, 0}},
    {"las/vegetation_1_3.las", {10683, 0}},
};
// Files there that are not point clouds.
const std::set<std::string> kNotClouds = {"SOURCES.md", "fr079-corridor/geb079.bt",
                                          "smrt-velodyne/T_target_source.txt"};

std::string real_dir() {
  return std::string(SCANTOUR_SHARED_DIR) + "/data/real";
}

TEST(RealData, PointCountsMatchSourcesMd) {
  if (!std::filesystem::exists(real_dir() + "/SOURCES.md"))
    GTEST_SKIP() << "no real scans at " << real_dir() << " (../shared is not beside the repo)";
  std::set<std::string> on_disk;
  for (const auto& e : std::filesystem::recursive_directory_iterator(real_dir()))
    if (e.is_regular_file())
      on_disk.insert(std::filesystem::relative(e.path(), real_dir()).string());
  for (const auto& f : on_disk)
    EXPECT_TRUE(kCounts.count(f) || kNotClouds.count(f)) << f << " is new: add it to this test";
  for (const auto& [rel, want] : kCounts) {
    SCOPED_TRACE(rel);
    auto c = cloud::load_cloud(real_dir() + "/" + rel);
    ASSERT_TRUE(c.ok()) << c.status().message();
    EXPECT_EQ(c->stats.points_read, want.read);
    EXPECT_EQ(c->stats.dropped_zero, want.zeros);
    EXPECT_EQ(c->stats.dropped_nonfinite, 0u);  // SOURCES.md: "No NaNs were found"
    EXPECT_EQ(c->stats.kept, want.read - want.zeros);
  }
}

TEST(RealData, OctomapHeaderAndGeoreferencedWarnings) {
  if (!std::filesystem::exists(real_dir() + "/SOURCES.md")) GTEST_SKIP() << "no ../shared";
  auto h = cloud::read_octomap_header(real_dir() + "/fr079-corridor/geb079.bt");
  ASSERT_TRUE(h.ok()) << h.status().message();
  EXPECT_EQ(h->id, "OcTree");
  EXPECT_DOUBLE_EQ(h->resolution, 0.08);

  // Airborne UTM in float32: recentred, and warned about (SOURCES.md: 0.5 m quantisation).
  auto a = cloud::load_cloud(real_dir() + "/isprs-airborne/samp11-utm.pcd");
  ASSERT_TRUE(a.ok());
  EXPECT_GT(a->origin.y(), 5.4e6);
  ASSERT_FALSE(a->warnings.empty());
  EXPECT_NE(a->warnings[0].find("0.500 m"), std::string::npos);
  // The extent matches SOURCES.md (133.9 x 302.5 x 108.8 m).
  EXPECT_NEAR(a->bounds.size().x(), 133.9, 0.1);
  EXPECT_NEAR(a->bounds.size().y(), 302.5, 0.5);
  EXPECT_NEAR(a->bounds.size().z(), 108.8, 0.1);
}

TEST(RealData, ExtentOfTheOfficeFloor) {
  if (!std::filesystem::exists(real_dir() + "/SOURCES.md")) GTEST_SKIP() << "no ../shared";
  auto c = cloud::load_cloud(real_dir() + "/fr079-corridor/geb079_occupied_voxels.pcd");
  ASSERT_TRUE(c.ok());
  // SOURCES.md: x -7.96..30.92, y -7.48..7.40, z -0.28..2.76.
  EXPECT_NEAR(c->bounds.min.x(), -7.96, 0.01);
  EXPECT_NEAR(c->bounds.max.x(), 30.92, 0.01);
  EXPECT_NEAR(c->bounds.min.y(), -7.48, 0.01);
  EXPECT_NEAR(c->bounds.max.z(), 2.76, 0.01);
}

}  // namespace
}  // namespace scantour
