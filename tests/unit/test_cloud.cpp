#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "scantour/cloud/cloud.hpp"
#include "scantour/io/files.hpp"
#include "test_helpers.hpp"

namespace scantour {
namespace {

using cloud::CleanOptions;
using cloud::load_cloud;
using test::append;
using test::TempDir;
using test::write_bytes;

const std::vector<Vec3d> kPts = {{1.0, 2.0, 3.0}, {-4.5, 0.25, 8.0}, {10.0, -2.0, 0.5}};

void expect_points(const cloud::PointCloud& c, const std::vector<Vec3d>& want) {
  ASSERT_EQ(c.points.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i)
    EXPECT_LT(((c.origin + c.points[i].cast<double>()) - want[i]).norm(), 1e-5) << "point " << i;
}

std::string pcd_header(const std::string& data, std::size_t n,
                       const std::string& extra_field = "") {
  const std::string fields = extra_field.empty() ? "x y z" : "x y z " + extra_field;
  const std::string sizes = extra_field.empty() ? "4 4 4" : "4 4 4 2";
  const std::string types = extra_field.empty() ? "F F F" : "F F F U";
  const std::string counts = extra_field.empty() ? "1 1 1" : "1 1 1 1";
  return "# .PCD v0.7\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " + sizes + "\nTYPE " + types +
         "\nCOUNT " + counts + "\nWIDTH " + std::to_string(n) +
         "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) + "\nDATA " + data +
         "\n";
}

TEST(Pcd, AsciiWithExtraField) {
  TempDir tmp;
  std::string s = pcd_header("ascii", 3, "ring");
  for (std::size_t i = 0; i < kPts.size(); ++i)
    s += std::to_string(kPts[i].x()) + " " + std::to_string(kPts[i].y()) + " " +
         std::to_string(kPts[i].z()) + " " + std::to_string(i) + "\n";
  write_bytes(tmp.file("a.pcd"), s);
  auto c = load_cloud(tmp.file("a.pcd"));
  ASSERT_TRUE(c.ok()) << c.status().message();
  expect_points(*c, kPts);
  EXPECT_EQ(c->encoding, "ascii");
  ASSERT_EQ(c->fields.size(), 4u);
  EXPECT_EQ(c->fields[3].name, "ring");
  EXPECT_EQ(c->fields[3].type, "uint16");
}

TEST(Pcd, Binary) {
  TempDir tmp;
  std::string s = pcd_header("binary", 3);
  for (const auto& p : kPts)
    for (int a = 0; a < 3; ++a) append(s, static_cast<float>(p[a]));
  write_bytes(tmp.file("b.pcd"), s);
  auto c = load_cloud(tmp.file("b.pcd"));
  ASSERT_TRUE(c.ok()) << c.status().message();
  expect_points(*c, kPts);
}

TEST(Pcd, BinaryCompressedWithLiteralLzfRuns) {
  // binary_compressed stores the fields one after another (all x, all y, all z), LZF coded.
  // An LZF stream of literal runs only (control byte = run length - 1, at most 32) is valid.
  TempDir tmp;
  std::string raw;
  for (int a = 0; a < 3; ++a)
    for (const auto& p : kPts) append(raw, static_cast<float>(p[a]));
  std::string lzf;
  for (std::size_t i = 0; i < raw.size(); i += 32) {
    const std::size_t n = std::min<std::size_t>(32, raw.size() - i);
    lzf.push_back(static_cast<char>(n - 1));
    lzf.append(raw, i, n);
  }
  std::string s = pcd_header("binary_compressed", 3);
  append(s, static_cast<std::uint32_t>(lzf.size()));
  append(s, static_cast<std::uint32_t>(raw.size()));
  s += lzf;
  write_bytes(tmp.file("c.pcd"), s);
  auto c = load_cloud(tmp.file("c.pcd"));
  ASSERT_TRUE(c.ok()) << c.status().message();
  expect_points(*c, kPts);
  EXPECT_EQ(c->encoding, "binary_compressed");
}

TEST(Pcd, WriterRoundTrip) {
  TempDir tmp;
  std::vector<Vec3f> pts;
  for (const auto& p : kPts) pts.push_back(p.cast<float>());
  write_bytes(tmp.file("w.pcd"), io::encode_pcd_binary(pts));
  write_bytes(tmp.file("w.ply"), io::encode_ply_binary(pts, "test"));
  for (const char* f : {"w.pcd", "w.ply"}) {
    auto c = load_cloud(tmp.file(f));
    ASSERT_TRUE(c.ok()) << c.status().message();
    expect_points(*c, kPts);
  }
}

TEST(Ply, AsciiWithFaces) {
  TempDir tmp;
  std::string s =
      "ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 3\nproperty double x\n"
      "property double y\nproperty double z\nproperty uchar red\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n";
  for (const auto& p : kPts)
    s += std::to_string(p.x()) + " " + std::to_string(p.y()) + " " + std::to_string(p.z()) +
         " 255\n";
  s += "3 0 1 2\n";
  write_bytes(tmp.file("a.ply"), s);
  auto c = load_cloud(tmp.file("a.ply"));
  ASSERT_TRUE(c.ok()) << c.status().message();
  expect_points(*c, kPts);
  EXPECT_EQ(c->fields.size(), 4u);
}

TEST(Ply, BinaryBigEndian) {
  TempDir tmp;
  std::string s =
      "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n";
  for (const auto& p : kPts) {
    for (int a = 0; a < 3; ++a) {
      const float f = static_cast<float>(p[a]);
      std::uint32_t u;
      std::memcpy(&u, &f, 4);
      for (int k = 3; k >= 0; --k) s.push_back(static_cast<char>((u >> (8 * k)) & 0xff));
    }
  }
  write_bytes(tmp.file("be.ply"), s);
  auto c = load_cloud(tmp.file("be.ply"));
  ASSERT_TRUE(c.ok()) << c.status().message();
  expect_points(*c, kPts);
}

/// A binary little-endian PLY of kPts with the vertex properties `props` ("type name" each,
/// x y z among them), every other property 0.
std::string binary_ply(const std::vector<std::pair<std::string, std::string>>& props) {
  std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex 3\n";
  for (const auto& [type, name] : props) s += "property " + type + " " + name + "\n";
  s += "end_header\n";
  for (const auto& p : kPts)
    for (const auto& [type, name] : props) {
      const int axis = name == "x" ? 0 : name == "y" ? 1 : name == "z" ? 2 : -1;
      const double v = axis >= 0 ? p[axis] : 0.0;
      if (type == "double") append(s, v);
      if (type == "float") append(s, static_cast<float>(v));
      if (type == "int") append(s, static_cast<std::int32_t>(v));
      if (type == "short") append(s, static_cast<std::int16_t>(v));
      if (type == "uchar") append(s, static_cast<std::uint8_t>(v));
    }
  return s;
}

TEST(Ply, BinaryFixedRecordsOfMixedTypes) {
  // Read straight from the checked bytes (no PCL): the same points and fields PCL gives.
  TempDir tmp;
  write_bytes(tmp.file("m.ply"), binary_ply({{"short", "label"},
                                             {"double", "x"},
                                             {"double", "y"},
                                             {"uchar", "flags"},
                                             {"double", "z"},
                                             {"float", "intensity_f"}}));
  auto c = load_cloud(tmp.file("m.ply"));
  ASSERT_TRUE(c.ok()) << c.status().message();
  expect_points(*c, kPts);
  ASSERT_EQ(c->fields.size(), 6u);
  const std::vector<std::pair<std::string, std::string>> want = {
      {"label", "int16"}, {"x", "float64"}, {"y", "float64"},
      {"flags", "uint8"}, {"z", "float64"}, {"intensity_f", "float32"}};
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(c->fields[i].name, want[i].first);
    EXPECT_EQ(c->fields[i].type, want[i].second);
  }
  // Colours go through PCL, which packs red, green and blue into one rgb field.
  write_bytes(tmp.file("rgb.ply"), binary_ply({{"float", "x"},
                                               {"float", "y"},
                                               {"float", "z"},
                                               {"uchar", "red"},
                                               {"uchar", "green"},
                                               {"uchar", "blue"}}));
  auto rgb = load_cloud(tmp.file("rgb.ply"));
  ASSERT_TRUE(rgb.ok()) << rgb.status().message();
  expect_points(*rgb, kPts);
  ASSERT_EQ(rgb->fields.size(), 4u);
  EXPECT_EQ(rgb->fields[3].name, "rgb");
}

TEST(Text, XyzCsvAndPts) {
  TempDir tmp;
  write_bytes(tmp.file("a.xyz"), "# comment\n1 2 3\n-4.5 0.25 8\n\n10 -2 0.5\n");
  write_bytes(tmp.file("b.csv"), "intensity,X,Y,Z\n7,1,2,3\n7,-4.5,0.25,8\n7,10,-2,0.5\n");
  write_bytes(tmp.file("c.pts"), "3\n1 2 3 10 20 30\n-4.5 0.25 8 1 1 1\n10 -2 0.5 1 1 1\n");
  write_bytes(tmp.file("d.txt"), "1;2;3\n-4.5;0.25;8\n10;-2;0.5\n");
  for (const char* f : {"a.xyz", "b.csv", "c.pts", "d.txt"}) {
    SCOPED_TRACE(f);
    auto c = load_cloud(tmp.file(f));
    ASSERT_TRUE(c.ok()) << c.status().message();
    expect_points(*c, kPts);
  }
}

TEST(Text, LinesEndAtLfCrLfOrCr) {
  // Old Mac files end lines with CR alone: three rows, not one row of nine values.
  TempDir tmp;
  write_bytes(tmp.file("cr.xyz"), "1 2 3\r-4.5 0.25 8\r10 -2 0.5\r");
  write_bytes(tmp.file("crlf.xyz"), "1 2 3\r\n-4.5 0.25 8\r\n10 -2 0.5\r\n");
  write_bytes(tmp.file("mixed.csv"), "x,y,z\r1,2,3\n-4.5,0.25,8\r\n10,-2,0.5");
  for (const char* f : {"cr.xyz", "crlf.xyz", "mixed.csv"}) {
    SCOPED_TRACE(f);
    auto c = load_cloud(tmp.file(f));
    ASSERT_TRUE(c.ok()) << c.status().message();
    expect_points(*c, kPts);
  }
}

// PLY header lines PCL acts on are accepted when they agree with the vertices, as PCL's own
// writer puts them: obj_info num_cols x num_rows and a camera element whose viewport is the
// cloud's width x height.
TEST(Ply, PclHeaderLinesThatAgreeWithTheVertices) {
  TempDir tmp;
  const std::string xyz_rgb =
      "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n";
  std::string body;
  for (const auto& p : kPts) {
    for (int a = 0; a < 3; ++a) append(body, static_cast<float>(p[a]));
    for (int k = 0; k < 4; ++k) append(body, static_cast<std::uint8_t>(100));
  }
  write_bytes(tmp.file("info.ply"),
              "ply\nformat binary_little_endian 1.0\nobj_info num_cols 3\nobj_info num_rows 1\n" +
                  xyz_rgb + "end_header\n" + body);
  std::string cam = body;
  const char* names[] = {"view_px", "view_py", "view_pz", "x_axisx", "x_axisy", "x_axisz",
                         "y_axisx", "y_axisy", "y_axisz", "z_axisx", "z_axisy", "z_axisz",
                         "focal",   "scalex",  "scaley",  "centerx", "centery"};
  std::string cam_header = "element camera 1\n";
  for (const char* n : names) {
    cam_header += std::string("property float ") + n + "\n";
    append(cam, 0.0f);
  }
  cam_header +=
      "property int viewportx\nproperty int viewporty\nproperty float k1\n"
      "property float k2\n";
  append(cam, std::int32_t{3});
  append(cam, std::int32_t{1});
  append(cam, 0.0f);
  append(cam, 0.0f);
  write_bytes(tmp.file("camera.ply"), "ply\nformat binary_little_endian 1.0\n" + xyz_rgb +
                                          cam_header + "end_header\n" + cam);
  for (const char* f : {"info.ply", "camera.ply"}) {
    SCOPED_TRACE(f);
    auto c = load_cloud(tmp.file(f));
    ASSERT_TRUE(c.ok()) << c.status().message();
    expect_points(*c, kPts);
  }
  // The same camera with a viewport of 3 x 2 is refused before PCL reads it.
  cam.replace(cam.size() - 12, 4, std::string("\x02\x00\x00\x00", 4));
  write_bytes(tmp.file("camera32.ply"), "ply\nformat binary_little_endian 1.0\n" + xyz_rgb +
                                            cam_header + "end_header\n" + cam);
  auto bad = load_cloud(tmp.file("camera32.ply"));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("viewport 3 x 2 does not match the 3 vertices"),
            std::string::npos)
      << bad.status().message();
}

// Binary bodies end exactly where the header says; ascii PCD rows stop at POINTS (blank lines
// after them are fine); binary_compressed may carry padding after its stream, as PCL writes it.
TEST(Pcd, BodyLengthMatchesTheHeader) {
  TempDir tmp;
  std::string b = pcd_header("binary", 3);
  for (const auto& p : kPts)
    for (int a = 0; a < 3; ++a) append(b, static_cast<float>(p[a]));
  write_bytes(tmp.file("exact.pcd"), b);
  write_bytes(tmp.file("long.pcd"), b + std::string(4, '\0'));
  std::string a = pcd_header("ascii", 3) + "1 2 3\n-4.5 0.25 8\n10 -2 0.5\n";
  write_bytes(tmp.file("blank_tail.pcd"), a + "\n  \n");
  write_bytes(tmp.file("extra_row.pcd"), a + "7 7 7\n");
  EXPECT_TRUE(load_cloud(tmp.file("exact.pcd")).ok());
  EXPECT_TRUE(load_cloud(tmp.file("blank_tail.pcd")).ok());
  auto l = load_cloud(tmp.file("long.pcd"));
  ASSERT_FALSE(l.ok());
  EXPECT_NE(l.status().message().find("4 bytes follow the 3 points"), std::string::npos)
      << l.status().message();
  auto e = load_cloud(tmp.file("extra_row.pcd"));
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.status().message().find("a row beyond the header's POINTS 3"), std::string::npos)
      << e.status().message();
}

TEST(Kitti, Bin) {
  TempDir tmp;
  std::string s;
  for (const auto& p : kPts) {
    for (int a = 0; a < 3; ++a) append(s, static_cast<float>(p[a]));
    append(s, 0.5f);
  }
  write_bytes(tmp.file("k.bin"), s);
  auto c = load_cloud(tmp.file("k.bin"));
  ASSERT_TRUE(c.ok()) << c.status().message();
  expect_points(*c, kPts);
  EXPECT_EQ(c->format, cloud::Format::kKittiBin);
}

std::string las_file(int minor, int format, std::uint16_t record_length,
                     const std::vector<Vec3d>& pts, double scale, const Vec3d& offset) {
  const std::uint16_t header = minor >= 4 ? 375 : (minor == 3 ? 235 : 227);
  std::string h(header, '\0');
  std::memcpy(h.data(), "LASF", 4);
  h[24] = 1;
  h[25] = static_cast<char>(minor);
  std::memcpy(&h[94], &header, 2);
  const std::uint32_t offset_to_points = header;
  std::memcpy(&h[96], &offset_to_points, 4);
  h[104] = static_cast<char>(format);
  std::memcpy(&h[105], &record_length, 2);
  const std::uint32_t legacy = format >= 6 ? 0 : static_cast<std::uint32_t>(pts.size());
  std::memcpy(&h[107], &legacy, 4);
  for (int a = 0; a < 3; ++a) {
    std::memcpy(&h[131 + 8 * a], &scale, 8);
    std::memcpy(&h[155 + 8 * a], &offset[a], 8);
  }
  if (minor >= 4) {
    const std::uint64_t n = pts.size();
    std::memcpy(&h[247], &n, 8);
  }
  for (const auto& p : pts) {
    std::string rec(record_length, '\0');
    for (int a = 0; a < 3; ++a) {
      const auto v = static_cast<std::int32_t>(std::llround((p[a] - offset[a]) / scale));
      std::memcpy(&rec[4 * a], &v, 4);
    }
    h += rec;
  }
  return h;
}

TEST(Las, Version12Format3AndVersion14Format6) {
  TempDir tmp;
  const std::vector<Vec3d> utm = {{512701.25, 5403550.5, 300.125}, {512835.0, 5403850.75, 404.0}};
  const Vec3d off(512000, 5403000, 0);
  write_bytes(tmp.file("a.las"), las_file(2, 3, 34, utm, 0.001, off));
  write_bytes(tmp.file("b.las"), las_file(4, 6, 30, utm, 0.001, off));
  for (const char* f : {"a.las", "b.las"}) {
    SCOPED_TRACE(f);
    auto c = load_cloud(tmp.file(f));
    ASSERT_TRUE(c.ok()) << c.status().message();
    expect_points(*c, utm);
    // UTM coordinates are far from zero: the origin moves to the multiple of 32 m nearest
    // the lower corner of the bounds.
    EXPECT_EQ(c->origin, Vec3d(512704.0, 5403552.0, 288.0));
    // Local floats keep millimetres, which a float at 5.4e6 could not.
    EXPECT_NEAR(c->origin.y() + c->points[0].y(), 5403550.5, 1e-3);
  }
}

TEST(Las, LazIsRefusedWithAConversionRoute) {
  TempDir tmp;
  std::string f = las_file(2, 3, 34, kPts, 0.01, Vec3d::Zero());
  f[104] = static_cast<char>(3 | 0x80);
  write_bytes(tmp.file("c.las"), f);
  auto c = load_cloud(tmp.file("c.las"));
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.status().code(), StatusCode::kUnsupported);
  EXPECT_NE(c.status().message().find("laszip"), std::string::npos);
}

TEST(Clean, DropsNonFiniteAndZeroAndCounts) {
  cloud::RawCloud raw;
  raw.path = "mem";
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  raw.xyz = {1, 2, 3, nan, 0, 0, 0, 0, 0, 4, inf, 1, 0, 0, 1e-9, 5, 5, 5};
  auto c = cloud::clean(raw);
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->stats.points_read, 6u);
  EXPECT_EQ(c->stats.dropped_nonfinite, 2u);
  EXPECT_EQ(c->stats.dropped_zero, 1u);
  EXPECT_EQ(c->stats.kept, 3u);
  EXPECT_EQ(c->bounds.max, Vec3d(5, 5, 5));
}

TEST(Clean, AllInvalidIsAnErrorNamingTheCounts) {
  cloud::RawCloud raw;
  raw.path = "all-nan.xyz";
  raw.xyz = {NAN, 1, 1, 0, 0, 0};
  auto c = cloud::clean(raw);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("all-nan.xyz"), std::string::npos);
  EXPECT_NE(c.status().message().find("1 NaN/Inf"), std::string::npos) << c.status().message();
}

TEST(Clean, CropRangeAndVoxel) {
  cloud::RawCloud raw;
  raw.path = "mem";
  // Four points in voxel [0,1)^3, one in [1,2) x [0,1) x [0,1), one far away.
  raw.xyz = {0.1, 0.1, 0.1, 0.3, 0.1, 0.1, 0.1, 0.5, 0.1, 0.3, 0.5, 0.9, 1.5, 0.5, 0.5, 50, 0, 0};
  CleanOptions o;
  o.range_origin = Vec3d::Zero();
  o.max_range = 10.0;
  o.voxel_size = 1.0;
  auto c = cloud::clean(raw, o);
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->stats.dropped_range, 1u);
  EXPECT_EQ(c->stats.merged_by_voxel, 3u);
  ASSERT_EQ(c->points.size(), 2u);
  EXPECT_LT((c->points[0].cast<double>() - Vec3d(0.2, 0.3, 0.3)).norm(), 1e-6);
  EXPECT_LT((c->points[1].cast<double>() - Vec3d(1.5, 0.5, 0.5)).norm(), 1e-6);

  Box3d crop;
  crop.min = Vec3d(1, -1, -1);
  crop.max = Vec3d(100, 1, 1);
  CleanOptions oc;
  oc.crop = crop;
  auto d = cloud::clean(raw, oc);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->stats.dropped_crop, 4u);
  EXPECT_EQ(d->stats.kept, 2u);
}

TEST(Clean, VoxelKeysAre64BitBeyondTwoToThe31Voxels) {
  // 1 km x 1 km x 100 m at 2 cm is 2.5e5 * ... = 1.25e14 voxels: far beyond PCL's int32 limit.
  cloud::RawCloud raw;
  raw.path = "mem";
  raw.xyz = {0, 0, 0.01, 0.005, 0.005, 0.015, 1000, 1000, 100, 999.99, 999.99, 99.99};
  CleanOptions o;
  o.voxel_size = 0.02;
  auto c = cloud::clean(raw, o);
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->stats.kept, 3u);  // the first two share a voxel, the last two do not
  CleanOptions tiny;
  tiny.voxel_size = 1e-4;  // 1e7 voxels along x: over the 2^21 limit per axis
  auto t = cloud::clean(raw, tiny);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.status().message().find("2^21"), std::string::npos);
}

TEST(Clean, OriginStaysZeroForLocalDataAndCanBeForced) {
  cloud::RawCloud raw;
  raw.path = "mem";
  raw.xyz = {1, 2, 3, 500, -300, 2};
  auto c = cloud::clean(raw);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->origin, Vec3d::Zero());
  CleanOptions o;
  o.origin = Vec3d(100, 100, 0);
  auto d = cloud::clean(raw, o);
  ASSERT_TRUE(d.ok());
  EXPECT_FLOAT_EQ(d->points[0].x(), -99.0f);
}

TEST(Clean, Float32UtmGetsAPrecisionWarning) {
  cloud::RawCloud raw;
  raw.path = "mem";
  raw.float32_coordinates = true;
  raw.xyz = {512701, 5403550, 300, 512835, 5403850, 404};
  auto c = cloud::clean(raw);
  ASSERT_TRUE(c.ok());
  ASSERT_EQ(c->warnings.size(), 1u);
  EXPECT_NE(c->warnings[0].find("0.500 m"), std::string::npos) << c->warnings[0];
}

TEST(Read, UnknownAndMissingFiles) {
  TempDir tmp;
  auto missing = load_cloud(tmp.file("nope.pcd"));
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kIoError);
  write_bytes(tmp.file("x.e57"), "ASTM-E57 whatever");
  auto e57 = load_cloud(tmp.file("x.e57"));
  ASSERT_FALSE(e57.ok());
  EXPECT_EQ(e57.status().code(), StatusCode::kUnsupported);
  EXPECT_NE(e57.status().message().find("pdal"), std::string::npos);
  write_bytes(tmp.file("x.foo"), "1 2 3\n");
  auto foo = load_cloud(tmp.file("x.foo"));
  ASSERT_FALSE(foo.ok());
  EXPECT_NE(foo.status().message().find("unknown point-cloud format"), std::string::npos);
}

}  // namespace
}  // namespace scantour
