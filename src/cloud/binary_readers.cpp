// KITTI Velodyne .bin and ASPRS LAS 1.0 to 1.4 (uncompressed). Debian has no LAS library, so
// this is our own reader, written from the ASPRS specification.

#include <algorithm>
#include <cmath>
#include <cstring>

#include "readers.hpp"

namespace scantour::cloud::detail {
namespace {

template <class T>
T get(const std::string& b, std::size_t off) {
  T v;
  std::memcpy(&v, b.data() + off, sizeof(T));
  return v;  // LAS and KITTI are little-endian, as is every platform scantour builds on
}

}  // namespace

Result<RawCloud> read_kitti(const std::string& path, const std::string& bytes) {
  if (bytes.size() % 16 != 0)
    return Status::Invalid(path +
                           ": a KITTI .bin file holds 16-byte records (x y z reflectance "
                           "as float32); its size " +
                           std::to_string(bytes.size()) + " is not a multiple of 16");
  RawCloud raw;
  raw.path = path;
  raw.format = Format::kKittiBin;
  raw.encoding = "binary";
  raw.float32_coordinates = true;
  raw.fields = {
      {"x", "float32", 1}, {"y", "float32", 1}, {"z", "float32", 1}, {"reflectance", "float32", 1}};
  const std::size_t n = bytes.size() / 16;
  raw.xyz.resize(n * 3);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t a = 0; a < 3; ++a) raw.xyz[i * 3 + a] = get<float>(bytes, i * 16 + a * 4);
  return raw;
}

Result<RawCloud> read_las(const std::string& path, const std::string& b) {
  auto bad = [&](const std::string& what) { return Status::Invalid(path + ": LAS " + what); };
  if (b.size() < 227)
    return bad("header is truncated: the file has only " + std::to_string(b.size()) +
               " bytes (a header needs 227)");
  if (b.compare(0, 4, "LASF") != 0) return bad("signature 'LASF' is missing");
  const int major = static_cast<unsigned char>(b[24]);
  const int minor = static_cast<unsigned char>(b[25]);
  const std::string version = std::to_string(major) + "." + std::to_string(minor);
  if (major != 1 || minor > 4) return bad("version " + version + " is not 1.0 to 1.4");
  const auto header_size = get<std::uint16_t>(b, 94);
  const auto offset = get<std::uint32_t>(b, 96);
  const auto format_byte = static_cast<unsigned char>(b[104]);
  const auto record_length = get<std::uint16_t>(b, 105);
  const auto legacy_count = get<std::uint32_t>(b, 107);
  if (format_byte & 0xC0)
    return Status::Unsupported(path + ": the LAS points are LAZ-compressed (point format byte " +
                               std::to_string(format_byte) +
                               "); convert the file first, e.g. `laszip -i in.laz -o out.las` or "
                               "`pdal translate in.laz out.las`");
  const int fmt = format_byte;
  static constexpr int kMinLength[] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
  if (fmt > 10) return bad("point data format " + std::to_string(fmt) + " is not 0 to 10");
  if (record_length < kMinLength[fmt])
    return bad("point record length " + std::to_string(record_length) + " is shorter than format " +
               std::to_string(fmt) + " needs (" + std::to_string(kMinLength[fmt]) + ")");
  if (header_size < 227 || header_size > b.size())
    return bad("header size " + std::to_string(header_size) + " is impossible for a file of " +
               std::to_string(b.size()) + " bytes");
  std::uint64_t count = legacy_count;
  if (minor >= 4 && header_size >= 255) {
    const auto count64 = get<std::uint64_t>(b, 247);
    if (count64 != 0 && legacy_count != 0 && count64 != legacy_count)
      return bad("header's two point counts disagree: " + std::to_string(legacy_count) +
                 " (legacy) and " + std::to_string(count64) + " (64-bit)");
    if (count64 != 0) count = count64;
  }
  if (offset < header_size || offset > b.size())
    return bad("offset to point data " + std::to_string(offset) + " lies outside the file (" +
               std::to_string(b.size()) + " bytes, header " + std::to_string(header_size) + ")");
  const std::uint64_t avail = b.size() - offset;
  if (count > avail / record_length)
    return bad("header promises " + std::to_string(count) + " point records of " +
               std::to_string(record_length) + " bytes, but only " + std::to_string(avail) +
               " bytes follow the header");
  // Bytes after the records are refused unless the header puts something there (1.3's
  // waveform data, 1.4's extended variable-length records): otherwise the count or the record
  // length is wrong.
  const std::uint64_t points_end = offset + count * record_length;
  if (points_end < b.size()) {
    std::uint64_t next = b.size();  // where the header's next structure starts
    if (minor >= 3 && header_size >= 235) {
      const auto waveform = get<std::uint64_t>(b, 227);
      if (waveform != 0) next = std::min(next, waveform);
    }
    if (minor >= 4 && header_size >= 247 && get<std::uint32_t>(b, 243) > 0)
      next = std::min(next, get<std::uint64_t>(b, 235));
    if (next == b.size() || next < points_end)
      return bad(std::to_string(b.size() - points_end) + " bytes follow the " +
                 std::to_string(count) + " point records of " + std::to_string(record_length) +
                 " bytes the header declares" +
                 (next < points_end ? " (and the header's waveform data or extended records "
                                      "start inside the points)"
                                    : ", and the header declares nothing after them"));
  }
  double scale[3], off[3];
  for (int a = 0; a < 3; ++a) {
    scale[a] = get<double>(b, 131 + 8 * static_cast<std::size_t>(a));
    off[a] = get<double>(b, 155 + 8 * static_cast<std::size_t>(a));
    if (!std::isfinite(scale[a]) || scale[a] == 0.0 || !std::isfinite(off[a]))
      return bad(std::string("scale or offset of ") + "xyz"[a] + " is zero or not finite");
  }
  RawCloud raw;
  raw.path = path;
  raw.format = Format::kLas;
  raw.encoding = "LAS " + version + ", point format " + std::to_string(fmt);
  raw.fields = {{"x", "int32 (scaled)", 1},   {"y", "int32 (scaled)", 1},
                {"z", "int32 (scaled)", 1},   {"intensity", "uint16", 1},
                {"return_number", "bits", 1}, {"classification", "uint8", 1}};
  if (fmt == 1 || fmt >= 3) raw.fields.push_back({"gps_time", "float64", 1});
  if (fmt == 2 || fmt == 3 || fmt == 5 || fmt == 7 || fmt == 8 || fmt == 10)
    raw.fields.push_back({"rgb", "uint16", 3});
  if (fmt == 8 || fmt == 10) raw.fields.push_back({"nir", "uint16", 1});
  raw.xyz.resize(count * 3);
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::size_t rec = offset + i * record_length;
    for (std::size_t a = 0; a < 3; ++a)
      raw.xyz[i * 3 + a] = off[a] + scale[a] * get<std::int32_t>(b, rec + 4 * a);
  }
  return raw;
}

}  // namespace scantour::cloud::detail
