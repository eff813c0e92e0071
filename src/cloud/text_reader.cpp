// XYZ / CSV / TXT / PTS text: one point a line (lines end at LF, CR LF or CR), columns split
// by spaces, tabs, commas or semicolons; an optional header line naming the columns; '#', '//' and
// '%' start comments.

#include <algorithm>
#include <cctype>

#include "readers.hpp"

namespace scantour::cloud::detail {
namespace {

std::vector<std::string_view> split(std::string_view line, char delim) {
  if (delim == ' ') return split_whitespace(line);
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= line.size(); ++i) {
    if (i == line.size() || line[i] == delim) {
      std::string_view t = line.substr(start, i - start);
      while (!t.empty() && std::isspace(static_cast<unsigned char>(t.front()))) t.remove_prefix(1);
      while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.remove_suffix(1);
      out.push_back(t);
      start = i + 1;
    }
  }
  return out;
}

bool is_comment(std::string_view l) {
  while (!l.empty() && (l.front() == ' ' || l.front() == '\t')) l.remove_prefix(1);
  return l.empty() || l.front() == '#' || l.front() == '%' || l.rfind("//", 0) == 0 || l == "\r";
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (auto& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  while (!out.empty() && (out.front() == '"' || out.front() == '\'')) out.erase(0, 1);
  while (!out.empty() && (out.back() == '"' || out.back() == '\'')) out.pop_back();
  return out;
}

}  // namespace

Result<RawCloud> read_text(const std::string& path, const std::string& bytes) {
  RawCloud raw;
  raw.path = path;
  raw.format = Format::kText;
  raw.encoding = "ascii";
  if (bytes.find('\0') != std::string::npos)
    return Status::Invalid(path + ": holds NUL bytes, so it is not a text point file");
  char delim = 0;
  std::size_t ncols = 0;
  int cx = 0, cy = 1, cz = 2;
  bool header_seen = false;
  bool first_data = true;
  std::optional<std::uint64_t> pts_count;
  std::size_t pos = 0;
  std::uint64_t line_no = 0;
  while (pos < bytes.size()) {
    // A line ends at LF, CR LF or a lone CR (old Mac files): a CR is never part of a row.
    const std::size_t eol = bytes.find_first_of("\r\n", pos);
    const std::size_t end = eol == std::string::npos ? bytes.size() : eol;
    std::string_view line(bytes.data() + pos, end - pos);
    pos = eol == std::string::npos                                                 ? bytes.size()
          : bytes[eol] == '\r' && eol + 1 < bytes.size() && bytes[eol + 1] == '\n' ? eol + 2
                                                                                   : eol + 1;
    ++line_no;
    if (is_comment(line)) continue;
    auto bad = [&](const std::string& what) {
      return Status::Invalid(path + ": line " + std::to_string(line_no) + ": " + what);
    };
    if (!delim) {
      delim = line.find(',') != std::string_view::npos   ? ','
              : line.find(';') != std::string_view::npos ? ';'
                                                         : ' ';
    }
    auto tok = split(line, delim);
    if (first_data) {
      // A header line names the columns; a lone integer is a PTS point count.
      double v;
      const bool numeric = std::all_of(tok.begin(), tok.end(),
                                       [&](std::string_view t) { return parse_double(t, v); });
      if (!numeric && !header_seen) {
        header_seen = true;
        int found[3] = {-1, -1, -1};
        for (std::size_t i = 0; i < tok.size(); ++i) {
          const std::string n = lower(tok[i]);
          for (int a = 0; a < 3; ++a)
            if (n == std::string(1, "xyz"[a]) || n == "//" + std::string(1, "xyz"[a]))
              found[a] = static_cast<int>(i);
          raw.fields.push_back({std::string(tok[i]), "float64", 1});
        }
        if (found[0] < 0 || found[1] < 0 || found[2] < 0)
          return bad("the header line names no x, y and z columns");
        cx = found[0];
        cy = found[1];
        cz = found[2];
        ncols = tok.size();
        continue;
      }
      if (!numeric) return bad("'" + std::string(line.substr(0, 60)) + "' is not a row of numbers");
      std::uint64_t n;
      if (tok.size() == 1 && !pts_count && parse_u64(tok[0], n)) {
        pts_count = n;
        continue;
      }
      first_data = false;
      if (ncols == 0) {
        ncols = tok.size();
        if (ncols < 3) return bad("has " + std::to_string(ncols) + " columns; x y z needs 3");
        for (std::size_t i = 0; i < ncols; ++i)
          raw.fields.push_back(
              {i < 3 ? std::string(1, "xyz"[i]) : "col" + std::to_string(i + 1), "float64", 1});
      }
    }
    if (tok.size() != ncols)
      return bad("has " + std::to_string(tok.size()) + " columns, the first row has " +
                 std::to_string(ncols));
    double x, y, z, scratch;
    if (!parse_double(tok[cx], x) || !parse_double(tok[cy], y) || !parse_double(tok[cz], z))
      return bad("x, y or z is not a number");
    for (const auto& t : tok)
      if (!parse_double(t, scratch)) return bad("'" + std::string(t) + "' is not a number");
    raw.xyz.insert(raw.xyz.end(), {x, y, z});
  }
  if (pts_count && *pts_count != raw.size())
    return Status::Invalid(path + ": the PTS count line promises " + std::to_string(*pts_count) +
                           " points, the file holds " + std::to_string(raw.size()));
  return raw;
}

}  // namespace scantour::cloud::detail
