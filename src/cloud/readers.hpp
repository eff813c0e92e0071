#pragma once
// Internal to cloud/: one reader per format, and the helpers they share.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "scantour/cloud/cloud.hpp"

namespace scantour::cloud::detail {

/// The whole file in memory. Fails with a Status naming the path.
Result<std::string> read_file(const std::string& path);

/// The fields of a line split at spaces, tabs and carriage returns (empty fields dropped).
std::vector<std::string_view> split_whitespace(std::string_view line);

/// Parses a decimal number (optionally "nan", "inf", "-inf"). False if `tok` is not one.
bool parse_double(std::string_view tok, double& out);
/// Parses a non-negative decimal integer that fits in 64 bits.
bool parse_u64(std::string_view tok, std::uint64_t& out);

// Each reader takes the file's bytes and the path used in messages.
Result<RawCloud> read_pcd(const std::string& path, const std::string& bytes);
Result<RawCloud> read_ply(const std::string& path, const std::string& bytes);
Result<RawCloud> read_text(const std::string& path, const std::string& bytes);
Result<RawCloud> read_kitti(const std::string& path, const std::string& bytes);
Result<RawCloud> read_las(const std::string& path, const std::string& bytes);

/// A point table loaded by PCL (PCD or PLY) after our own header check passed.
struct PclField {
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;  ///< pcl::PCLPointField::PointFieldTypes
  std::uint32_t count = 1;
};
struct PclTable {
  std::vector<PclField> fields;
  std::uint32_t point_step = 0;
  std::uint64_t points = 0;
  std::vector<std::uint8_t> data;
};
/// PCL's loaders (the only place cloud/ includes PCL). Messages name the path.
Result<PclTable> pcl_load_pcd(const std::string& path);
Result<PclTable> pcl_load_ply(const std::string& path);

/// Copies x, y, z (any numeric type) out of a PCL table into `raw`, and lists its fields.
Status extract_xyz(const std::string& path, const PclTable& table, RawCloud& raw);

}  // namespace scantour::cloud::detail
