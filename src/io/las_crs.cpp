// The CRS a LAS file declares: its LASF_Projection records (GeoKeys, OGC WKT), read from the
// header and the variable-length records only, never the points.

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "scantour/io/georef.hpp"
#include "scantour/io/las.hpp"

namespace scantour::io {
namespace {

constexpr std::uint16_t kGeoKeys = 34735;
constexpr std::uint16_t kWkt = 2112;

template <class T>
T get(const std::string& b, std::size_t off) {
  T v{};
  if (off + sizeof(T) <= b.size()) std::memcpy(&v, b.data() + off, sizeof(T));
  return v;
}

/// The bytes [at, at + n) of the file, or fewer at its end.
std::string read_at(std::ifstream& in, std::uint64_t at, std::uint64_t n) {
  std::string b(n, '\0');
  in.clear();
  in.seekg(static_cast<std::streamoff>(at));
  in.read(b.data(), static_cast<std::streamsize>(n));
  b.resize(static_cast<std::size_t>(std::max<std::streamsize>(in.gcount(), 0)));
  return b;
}

struct Found {
  std::optional<std::string> wkt;
  std::optional<std::string> geokeys;
};

/// GeoKeys (GeoTIFF 1.0, 2.4): ProjectedCSTypeGeoKey, else GeographicTypeGeoKey; 32767 is
/// "user-defined" (no code). Unset: neither key.
std::optional<LasCrs> from_geokeys(const std::string& b) {
  const auto n = get<std::uint16_t>(b, 6);
  std::optional<LasCrs> projected, geographic;
  for (std::size_t k = 0; k < n && 8 * (k + 2) <= b.size(); ++k) {
    const std::size_t at = 8 * (k + 1);
    const auto id = get<std::uint16_t>(b, at);
    const auto location = get<std::uint16_t>(b, at + 2);
    const auto value = get<std::uint16_t>(b, at + 6);
    if ((id != 3072 && id != 2048) || location != 0) continue;
    LasCrs c;
    c.source = "GeoKey " + std::to_string(id);
    if (value != 32767 && value != 0) c.epsg = value;
    c.name = c.epsg ? "EPSG:" + std::to_string(*c.epsg) : "a user-defined CRS";
    (id == 3072 ? projected : geographic) = c;
  }
  return projected ? projected : geographic;
}

Result<LasCrs> from_wkt(const std::string& path, std::string wkt) {
  if (const auto nul = wkt.find('\0'); nul != std::string::npos) wkt.resize(nul);
  auto id = identify_crs(wkt);
  if (!id.ok()) return id.status().with_context(path + ": LAS WKT VLR (record 2112)");
  LasCrs c;
  c.source = "WKT VLR (record 2112)";
  c.epsg = id->epsg;
  c.name = id->name;
  c.wkt = std::move(wkt);
  return c;
}

}  // namespace

Result<std::optional<LasCrs>> read_las_crs(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return std::optional<LasCrs>();  // no FIFO
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::optional<LasCrs>();  // the scan's reader says why
  const std::string h = read_at(in, 0, 375);
  if (h.size() < 227 || h.compare(0, 4, "LASF") != 0) return std::optional<LasCrs>();
  const auto global_encoding = get<std::uint16_t>(h, 6);
  const int minor = static_cast<unsigned char>(h[25]);
  const auto header_size = get<std::uint16_t>(h, 94);
  const auto point_offset = get<std::uint32_t>(h, 96);
  const auto vlrs = get<std::uint32_t>(h, 100);
  auto bad = [&](const std::string& what) { return Status::Invalid(path + ": LAS " + what); };
  Found found;
  auto keep = [&](const std::string& user, std::uint16_t record, std::string body) {
    if (user.compare(0, 15, "LASF_Projection") != 0) return;
    if (record == kWkt) found.wkt = std::move(body);
    if (record == kGeoKeys) found.geokeys = std::move(body);
  };
  std::uint64_t at = header_size;
  for (std::uint32_t i = 0; i < vlrs; ++i) {
    const std::string v = read_at(in, at, 54);
    const auto length = get<std::uint16_t>(v, 20);
    if (v.size() < 54 || at + 54 + length > point_offset)
      return bad("variable-length record " + std::to_string(i + 1) + " of " + std::to_string(vlrs) +
                 " runs past the start of the points (byte " + std::to_string(point_offset) + ")");
    keep(v.substr(2, 16), get<std::uint16_t>(v, 18), read_at(in, at + 54, length));
    at += 54 + length;
  }
  if (minor >= 4 && h.size() >= 247) {  // LAS 1.4's extended VLRs, after the points
    std::uint64_t e = get<std::uint64_t>(h, 235);
    const auto count = get<std::uint32_t>(h, 243);
    for (std::uint32_t i = 0; i < count; ++i) {
      const std::string v = read_at(in, e, 60);
      const auto length = get<std::uint64_t>(v, 20);
      if (v.size() < 60 || length > (1u << 24))
        return bad("extended variable-length record " + std::to_string(i + 1) + " of " +
                   std::to_string(count) + " runs past the end of the file");
      const std::string body = read_at(in, e + 60, length);
      if (body.size() != length)
        return bad("extended variable-length record " + std::to_string(i + 1) +
                   " runs past the end of the file");
      keep(v.substr(2, 16), get<std::uint16_t>(v, 18), body);
      e += 60 + length;
    }
  }
  std::optional<LasCrs> keys = found.geokeys ? from_geokeys(*found.geokeys) : std::nullopt;
  const bool wkt_first = (global_encoding & 16) != 0 || !keys;
  if (found.wkt && wkt_first) {
    auto c = from_wkt(path, *found.wkt);
    if (!c.ok()) return c.status();
    return std::optional<LasCrs>(std::move(c).value());
  }
  return keys;
}

Result<std::string> adopt_scan_crs(Scenario& scenario, const std::string& scenario_file,
                                   const std::string& scan) {
  auto crs = read_las_crs(scan);
  if (!crs.ok()) return crs.status();
  if (!*crs) return std::string();
  const LasCrs& c = **crs;
  const std::string where = scan + "'s " + c.source;
  if (!c.epsg)
    return std::string(where + " names " + c.name + ", which has no EPSG code" +
                       (scenario.epsg ? "; the scenario's epsg: " + std::to_string(*scenario.epsg) +
                                            " is taken as the scan's CRS"
                                      : "; the plan stays in the scan's frame (give the "
                                        "scenario's epsg: to georeference it)"));
  if (!scenario.epsg) {
    scenario.epsg = c.epsg;
    return std::string();
  }
  if (*scenario.epsg == *c.epsg) return std::string();
  auto name = [](int code) {
    auto id = identify_crs("EPSG:" + std::to_string(code));
    return "EPSG:" + std::to_string(code) + (id.ok() ? " (" + id->name + ")" : "");
  };
  return Status::Invalid(scenario_file + ": epsg: " + name(*scenario.epsg) +
                         " differs from the scan's CRS, " + name(*c.epsg) + " in " + where +
                         "; give the scan's code or remove epsg: from the scenario");
}

}  // namespace scantour::io
