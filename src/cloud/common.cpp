#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "readers.hpp"
#include "scantour/core/input_file.hpp"

namespace scantour::cloud::detail {

Result<std::string> read_file(const std::string& path) {
  return read_input_file(path, "point-cloud file");
}

std::vector<std::string_view> split_whitespace(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

bool parse_double(std::string_view tok, double& out) {
  if (tok.empty()) return false;
  std::string_view t = tok;
  if (t.front() == '+') t.remove_prefix(1);
  const char* b = t.data();
  const char* e = t.data() + t.size();
  auto [p, ec] = std::from_chars(b, e, out);
  if (ec == std::errc::result_out_of_range) {
    // Denormals and overflow: from_chars refuses them; treat overflow as infinity.
    std::string copy(t);
    out = std::strtod(copy.c_str(), nullptr);
    return true;
  }
  return ec == std::errc() && p == e;
}

bool parse_u64(std::string_view tok, std::uint64_t& out) {
  if (tok.empty()) return false;
  auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), out);
  return ec == std::errc() && p == tok.data() + tok.size();
}

Status extract_xyz(const std::string& path, const PclTable& t, RawCloud& raw) {
  const PclField* axes[3] = {nullptr, nullptr, nullptr};
  static constexpr const char* kTypeNames[] = {"?",     "int8",   "uint8",   "int16",  "uint16",
                                               "int32", "uint32", "float32", "float64"};
  static constexpr std::uint32_t kTypeSizes[] = {0, 1, 1, 2, 2, 4, 4, 4, 8};
  for (const PclField& f : t.fields) {
    if (f.datatype < 1 || f.datatype > 8)
      return Status::Invalid(path + ": field '" + f.name + "' has an unknown type");
    if (f.name == "_") continue;  // padding
    raw.fields.push_back({f.name, kTypeNames[f.datatype], static_cast<int>(f.count)});
    for (int a = 0; a < 3; ++a)
      if (f.name == std::string(1, "xyz"[a])) axes[a] = &f;
  }
  for (int a = 0; a < 3; ++a)
    if (!axes[a])
      return Status::Invalid(path + ": the file has no '" + std::string(1, "xyz"[a]) +
                             "' field, so it holds no 3-D points");
  for (int a = 0; a < 3; ++a) {
    const PclField& f = *axes[a];
    if (f.offset + kTypeSizes[f.datatype] > t.point_step)
      return Status::Invalid(path + ": field '" + f.name + "' lies outside the point record");
  }
  if (t.data.size() < t.points * t.point_step)
    return Status::Invalid(path + ": the data holds fewer bytes than its points need");
  raw.float32_coordinates = axes[0]->datatype == 7;
  raw.xyz.resize(t.points * 3);
  for (std::uint64_t i = 0; i < t.points; ++i) {
    const std::uint8_t* rec = t.data.data() + i * t.point_step;
    for (int a = 0; a < 3; ++a) {
      const std::uint8_t* p = rec + axes[a]->offset;
      double v = 0.0;
      switch (axes[a]->datatype) {
        case 1: {
          std::int8_t x;
          std::memcpy(&x, p, 1);
          v = x;
          break;
        }
        case 2: {
          std::uint8_t x;
          std::memcpy(&x, p, 1);
          v = x;
          break;
        }
        case 3: {
          std::int16_t x;
          std::memcpy(&x, p, 2);
          v = x;
          break;
        }
        case 4: {
          std::uint16_t x;
          std::memcpy(&x, p, 2);
          v = x;
          break;
        }
        case 5: {
          std::int32_t x;
          std::memcpy(&x, p, 4);
          v = x;
          break;
        }
        case 6: {
          std::uint32_t x;
          std::memcpy(&x, p, 4);
          v = x;
          break;
        }
        case 7: {
          float x;
          std::memcpy(&x, p, 4);
          v = x;
          break;
        }
        case 8: {
          std::memcpy(&v, p, 8);
          break;
        }
        default:
          break;
      }
      raw.xyz[i * 3 + static_cast<std::uint64_t>(a)] = v;
    }
  }
  return Status::Ok();
}

}  // namespace scantour::cloud::detail
