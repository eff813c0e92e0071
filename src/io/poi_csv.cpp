// POIs from a CSV file: `id,x,y,z[,priority][,nx,ny,nz]`, the header by name (docs/formats.md,
// "POI layers"). Our own reader: a CSV has no CRS of its own (a `.prj` beside it may name one).

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "poi_layer_readers.hpp"
#include "scantour/core/input_file.hpp"

namespace scantour::io::detail {
namespace {

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

/// The fields of one line: separated by commas, each optionally in double quotes ("" inside
/// quotes is one quote). False on an unclosed quote.
bool split(const std::string& line, std::vector<std::string>& out) {
  out.clear();
  std::string cur;
  bool quoted = false, was_quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cur += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cur += c;
      }
    } else if (c == '"' && trim(cur).empty()) {
      quoted = was_quoted = true;
      cur.clear();
    } else if (c == ',') {
      out.push_back(was_quoted ? cur : trim(cur));
      cur.clear();
      was_quoted = false;
    } else {
      cur += c;
    }
  }
  if (quoted) return false;
  out.push_back(was_quoted ? cur : trim(cur));
  return true;
}

/// A number in full (C locale), or an error naming the line and the column.
Result<std::optional<double>> number(const std::string& text, const std::string& where,
                                     const std::string& column, bool required) {
  if (text.empty()) {
    if (required) return Status::Invalid(where + ": field '" + column + "' is empty");
    return std::optional<double>();
  }
  double v = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data() + (text[0] == '+' ? 1 : 0), end, v);
  if (ec != std::errc() || ptr != end)
    return Status::Invalid(where + ": field '" + column + "': '" + text + "' is not a number");
  if (!std::isfinite(v))
    return Status::Invalid(where + ": field '" + column + "': '" + text +
                           "' is not a finite number");
  return std::optional<double>(v);
}

/// The CRS of `path` from a `.prj` beside it (its name with .prj for .csv), if there is one.
Result<std::string> sidecar_crs(const std::string& path) {
  std::filesystem::path prj(path);
  prj.replace_extension(".prj");
  std::error_code ec;
  if (!std::filesystem::exists(prj, ec)) return std::string();
  auto text = read_input_file(prj.string(), "CRS file");
  if (!text.ok()) return text.status();
  return trim(*text);
}

}  // namespace

Result<RawLayer> read_csv_layer(const std::string& path) {
  auto text = read_input_file(path, "POI file");
  if (!text.ok()) return text.status();
  RawLayer out;
  auto crs = sidecar_crs(path);
  if (!crs.ok()) return crs.status();
  out.crs = *crs;
  std::istringstream in(*text);
  std::string line;
  std::vector<std::string> f;
  std::map<std::string, std::size_t> col;  // lower-case name -> column
  std::size_t columns = 0;
  for (int n = 1; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trim(line).empty() || trim(line)[0] == '#') continue;
    const std::string where = path + ":" + std::to_string(n);
    if (!split(line, f)) return Status::Invalid(where + ": a quote is not closed");
    if (columns == 0) {  // the header
      for (std::size_t i = 0; i < f.size(); ++i) {
        std::string name = f[i];
        std::transform(name.begin(), name.end(), name.begin(),
                       [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
        if (!col.emplace(name, i).second)
          return Status::Invalid(where + ": the header names column '" + name + "' twice");
      }
      for (const char* need : {"id", "x", "y"})
        if (!col.count(need))
          return Status::Invalid(where + ": the header has no column '" + need +
                                 "' (a POI CSV's header: id,x,y,z[,priority][,nx,ny,nz])");
      const int normals = static_cast<int>(col.count("nx") + col.count("ny") + col.count("nz"));
      if (normals != 0 && normals != 3)
        return Status::Invalid(where + ": the header has some of nx, ny, nz but not all three");
      columns = f.size();
      continue;
    }
    if (f.size() != columns)
      return Status::Invalid(where + ": " + std::to_string(f.size()) + " fields, the header has " +
                             std::to_string(columns));
    RawPoi p;
    p.feature = "line " + std::to_string(n);
    auto field = [&](const char* name) {
      const auto it = col.find(name);
      return it == col.end() ? std::string() : f[it->second];
    };
    p.id = field("id");
    if (p.id.empty()) return Status::Invalid(where + ": field 'id' is empty");
    double xy[2];
    for (int a = 0; a < 2; ++a) {
      auto v = number(field(a ? "y" : "x"), where, a ? "y" : "x", true);
      if (!v.ok()) return v.status();
      xy[a] = **v;
    }
    p.xy = Vec2d(xy[0], xy[1]);
    auto z = number(field("z"), where, "z", false);
    if (!z.ok()) return z.status();
    p.z = *z;
    auto pr = number(field("priority"), where, "priority", false);
    if (!pr.ok()) return pr.status();
    p.priority = *pr;
    if (col.count("nx")) {
      Vec3d nrm;
      int set = 0;
      const char* names[3] = {"nx", "ny", "nz"};
      for (int a = 0; a < 3; ++a) {
        auto v = number(field(names[a]), where, names[a], false);
        if (!v.ok()) return v.status();
        set += v->has_value() ? 1 : 0;
        nrm[a] = v->value_or(0.0);
      }
      if (set != 0 && set != 3)
        return Status::Invalid(where +
                               ": fields 'nx', 'ny', 'nz' are set only in part (all "
                               "three or none)");
      if (set == 3) p.normal = nrm;
    }
    out.pois.push_back(std::move(p));
  }
  if (columns == 0) return Status::Invalid(path + ": is empty (a header id,x,y,z is needed)");
  return out;
}

}  // namespace scantour::io::detail
