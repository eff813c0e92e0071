#include "scantour/io/files.hpp"

#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace scantour::io {

std::string format_double(double v) {
  char buf[64];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
  if (ec != std::errc()) return "nan";
  std::string s(buf, p);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // keep it visibly a float
  return s;
}

Status ensure_directory(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) return Status::Io(path + ": cannot create the folder (" + ec.message() + ")");
  if (!std::filesystem::is_directory(path, ec))
    return Status::Io(path + ": exists and is not a folder");
  return Status::Ok();
}

Status check_target(const std::string& path, const std::string& bytes, Overwrite overwrite) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return Status::Ok();
  if (std::filesystem::is_directory(path, ec))
    return Status::Io(path + ": is a folder, not a file");
  if (overwrite == Overwrite::kYes) return Status::Ok();
  std::ifstream in(path, std::ios::binary);
  const std::string old((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (old == bytes) return Status::Ok();
  return Status::Io(path +
                    ": exists already; scantour does not overwrite it (use --overwrite, "
                    "or another output folder)");
}

Status write_file_atomic(const std::string& path, const std::string& bytes, Overwrite overwrite) {
  if (auto s = check_target(path, bytes, overwrite); !s.ok()) return s;
  std::error_code ec;
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return Status::Io(tmp + ": cannot create (" + std::strerror(errno) + ")");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) {
      std::filesystem::remove(tmp, ec);
      return Status::Io(path + ": write failed (disk full?)");
    }
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return Status::Io(path + ": cannot move the new file into place (" + ec.message() + ")");
  }
  return Status::Ok();
}

std::string encode_ply_binary(std::span<const Vec3f> points, const std::string& comment) {
  std::string s = "ply\nformat binary_little_endian 1.0\n";
  if (!comment.empty()) s += "comment " + comment + "\n";
  s += "element vertex " + std::to_string(points.size()) +
       "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  const std::size_t head = s.size();
  s.resize(head + points.size() * 12);
  for (std::size_t i = 0; i < points.size(); ++i)
    std::memcpy(&s[head + 12 * i], points[i].data(), 12);
  return s;
}

std::string encode_pcd_binary(std::span<const Vec3f> points) {
  const std::string n = std::to_string(points.size());
  std::string s =
      "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\n"
      "SIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " +
      n + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + n + "\nDATA binary\n";
  const std::size_t head = s.size();
  s.resize(head + points.size() * 12);
  for (std::size_t i = 0; i < points.size(); ++i)
    std::memcpy(&s[head + 12 * i], points[i].data(), 12);
  return s;
}

}  // namespace scantour::io
