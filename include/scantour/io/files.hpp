#pragma once
// Writing files safely: whole or not at all (a temporary file renamed into place), and never
// over a file the user has unless asked to.

#include <span>
#include <string>
#include <vector>

#include "scantour/core/geometry.hpp"
#include "scantour/core/status.hpp"

namespace scantour::io {

enum class Overwrite { kNo, kYes };

/// Writes `bytes` to `path` through a temporary file in the same folder. With Overwrite::kNo
/// an existing file at `path` is an error (unless it already holds exactly these bytes).
Status write_file_atomic(const std::string& path, const std::string& bytes, Overwrite overwrite);

/// The check write_file_atomic makes before it writes: may `bytes` go to `path`?
Status check_target(const std::string& path, const std::string& bytes, Overwrite overwrite);

/// Creates the folder (and its parents) if it does not exist.
Status ensure_directory(const std::string& path);

/// Binary little-endian PLY with float x y z, as bytes.
std::string encode_ply_binary(std::span<const Vec3f> points, const std::string& comment);
/// Binary PCD v0.7 with float x y z, as bytes.
std::string encode_pcd_binary(std::span<const Vec3f> points);

/// Shortest text that reads back as the same double.
std::string format_double(double v);

}  // namespace scantour::io
