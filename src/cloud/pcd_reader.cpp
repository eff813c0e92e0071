// PCD: our own header and size check, then PCL's loader.

#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <sstream>

#include "readers.hpp"

namespace scantour::cloud::detail {
namespace {

struct PcdHeader {
  std::vector<std::string> fields;
  std::vector<std::uint64_t> sizes;
  std::vector<char> types;
  std::vector<std::uint64_t> counts;
  std::uint64_t width = 0, height = 0, points = 0;
  bool has_points = false, has_width = false, has_height = false;
  std::string data;
  std::size_t data_offset = 0;  ///< first byte after the DATA line
};

Result<PcdHeader> parse_header(const std::string& path, const std::string& bytes) {
  PcdHeader h;
  std::size_t pos = 0;
  int line_no = 0;
  std::set<std::string> seen;
  auto bad = [&](const std::string& what) {
    return Status::Invalid(path + ": PCD header line " + std::to_string(line_no) + ": " + what);
  };
  while (pos < bytes.size()) {
    const std::size_t eol = bytes.find('\n', pos);
    const std::size_t end = eol == std::string::npos ? bytes.size() : eol;
    std::string_view line(bytes.data() + pos, end - pos);
    pos = eol == std::string::npos ? bytes.size() : eol + 1;
    ++line_no;
    if (line_no > 1000) return bad("no DATA line in the first 1000 lines");
    auto tok = split_whitespace(line);
    if (tok.empty() || tok[0].front() == '#') continue;
    const std::string key(tok[0]);
    // PCL keeps only the last of a repeated line, so a repeat would make it read another layout.
    if (!seen.insert(key == "COLUMNS" ? "FIELDS" : key).second)
      return bad(key + " appears twice in the header");
    auto nums = [&](std::vector<std::uint64_t>& out) -> Status {
      for (std::size_t i = 1; i < tok.size(); ++i) {
        std::uint64_t v;
        if (!parse_u64(tok[i], v))
          return bad(key + " value '" + std::string(tok[i]) + "' is not a non-negative integer");
        out.push_back(v);
      }
      return Status::Ok();
    };
    auto one = [&](std::uint64_t& out) -> Status {
      if (tok.size() != 2) return bad(key + " needs exactly one value");
      if (!parse_u64(tok[1], out))
        return bad(key + " value '" + std::string(tok[1]) + "' is not a non-negative integer");
      return Status::Ok();
    };
    if (key == "VERSION") {
      continue;
    } else if (key == "VIEWPOINT") {
      double v;
      bool numeric = tok.size() == 8;
      for (std::size_t i = 1; numeric && i < tok.size(); ++i) numeric = parse_double(tok[i], v);
      if (!numeric) return bad("VIEWPOINT needs 7 numbers (tx ty tz qw qx qy qz)");
    } else if (key == "FIELDS" || key == "COLUMNS") {
      for (std::size_t i = 1; i < tok.size(); ++i) h.fields.emplace_back(tok[i]);
    } else if (key == "SIZE") {
      if (auto s = nums(h.sizes); !s.ok()) return s;
    } else if (key == "TYPE") {
      for (std::size_t i = 1; i < tok.size(); ++i) {
        if (tok[i].size() != 1 || (tok[i][0] != 'F' && tok[i][0] != 'I' && tok[i][0] != 'U'))
          return bad("TYPE '" + std::string(tok[i]) + "' is not F, I or U");
        h.types.push_back(tok[i][0]);
      }
    } else if (key == "COUNT") {
      if (auto s = nums(h.counts); !s.ok()) return s;
    } else if (key == "WIDTH") {
      if (auto s = one(h.width); !s.ok()) return s;
      h.has_width = true;
    } else if (key == "HEIGHT") {
      if (auto s = one(h.height); !s.ok()) return s;
      h.has_height = true;
    } else if (key == "POINTS") {
      if (auto s = one(h.points); !s.ok()) return s;
      h.has_points = true;
    } else if (key == "DATA") {
      if (tok.size() != 2) return bad("DATA needs one of ascii, binary, binary_compressed");
      h.data = std::string(tok[1]);
      if (h.data != "ascii" && h.data != "binary" && h.data != "binary_compressed")
        return bad("DATA '" + h.data + "' is not ascii, binary or binary_compressed");
      h.data_offset = pos;
      if (eol == std::string::npos && h.data != "ascii")
        return bad("the file ends on the DATA line: no point data follows");
      return h;
    } else {
      return bad("unknown header key '" + key + "'");
    }
  }
  return Status::Invalid(path + ": PCD header has no DATA line (truncated or not a PCD file)");
}

Status check_header(const std::string& path, PcdHeader& h, std::uint64_t& point_size) {
  auto bad = [&](const std::string& what) {
    return Status::Invalid(path + ": PCD header: " + what);
  };
  const std::size_t n = h.fields.size();
  if (n == 0) return bad("FIELDS is missing or empty");
  if (n > 4096) return bad("more than 4096 fields");
  if (h.sizes.size() != n)
    return bad("SIZE lists " + std::to_string(h.sizes.size()) + " values for " + std::to_string(n) +
               " fields");
  if (h.types.size() != n)
    return bad("TYPE lists " + std::to_string(h.types.size()) + " values for " + std::to_string(n) +
               " fields");
  if (h.counts.empty()) h.counts.assign(n, 1);
  if (h.counts.size() != n)
    return bad("COUNT lists " + std::to_string(h.counts.size()) + " values for " +
               std::to_string(n) + " fields");
  if (!h.has_width || !h.has_height) return bad("WIDTH or HEIGHT is missing");
  point_size = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto s = h.sizes[i];
    const char t = h.types[i];
    if (t == 'F' ? (s != 4 && s != 8) : (s != 1 && s != 2 && s != 4))
      return bad("field '" + h.fields[i] + "' has TYPE " + std::string(1, t) + " with SIZE " +
                 std::to_string(s) + " (supported: F 4/8, I and U 1/2/4)");
    if (h.counts[i] == 0 || h.counts[i] > 1000000)
      return bad("field '" + h.fields[i] + "' has COUNT " + std::to_string(h.counts[i]) +
                 " (must be 1 to 1000000)");
    point_size += s * h.counts[i];
  }
  if (point_size > 100000000) return bad("a point record would exceed 100 MB");
  if (h.width > 0 && h.height > std::numeric_limits<std::uint64_t>::max() / h.width)
    return bad("WIDTH x HEIGHT overflows");
  const std::uint64_t wh = h.width * h.height;
  if (!h.has_points) h.points = wh;
  if (h.points != wh)
    return bad("POINTS " + std::to_string(h.points) +
               " differs from WIDTH x HEIGHT = " + std::to_string(wh));
  for (int a = 0; a < 3; ++a) {
    bool found = false;
    for (const auto& f : h.fields) found = found || f == std::string(1, "xyz"[a]);
    if (!found) return bad("no '" + std::string(1, "xyz"[a]) + "' field, so no 3-D points");
  }
  return Status::Ok();
}

Status check_ascii_body(const std::string& path, const PcdHeader& h, const std::string& bytes) {
  std::uint64_t expected_tokens = 0;
  for (auto c : h.counts) expected_tokens += c;
  // Per token: its type, so integers can be range-checked. Filled once a row has shown that
  // the data really holds that many values (the header alone may declare 10^8 per point).
  std::vector<std::pair<char, std::uint64_t>> token_type;
  std::size_t pos = h.data_offset;
  std::uint64_t rows = 0;
  // Header lines before the data, for line numbers in messages.
  std::uint64_t line_no = 1;
  for (std::size_t i = 0; i < h.data_offset; ++i) line_no += bytes[i] == '\n';
  while (pos < bytes.size() && rows < h.points) {
    const std::size_t eol = bytes.find('\n', pos);
    const std::size_t end = eol == std::string::npos ? bytes.size() : eol;
    std::string_view line(bytes.data() + pos, end - pos);
    pos = eol == std::string::npos ? bytes.size() : eol + 1;
    auto tok = split_whitespace(line);
    if (tok.empty()) {
      ++line_no;
      continue;
    }
    auto bad = [&](const std::string& what) {
      return Status::Invalid(path + ": line " + std::to_string(line_no) + ": " + what);
    };
    if (tok.size() != expected_tokens)
      return bad("has " + std::to_string(tok.size()) + " values, the header declares " +
                 std::to_string(expected_tokens));
    if (token_type.empty()) {
      token_type.reserve(expected_tokens);
      for (std::size_t i = 0; i < h.fields.size(); ++i)
        for (std::uint64_t c = 0; c < h.counts[i]; ++c)
          token_type.emplace_back(h.types[i], h.sizes[i]);
    }
    for (std::size_t k = 0; k < tok.size(); ++k) {
      double v;
      if (!parse_double(tok[k], v)) return bad("'" + std::string(tok[k]) + "' is not a number");
      const auto [type, size] = token_type[k];
      if (type != 'F') {
        const double lim = std::ldexp(1.0, static_cast<int>(8 * size));
        const bool fits = std::isfinite(v) && v == std::floor(v) &&
                          (type == 'U' ? (v >= 0 && v < lim) : (v >= -lim / 2 && v < lim / 2));
        if (!fits)
          return bad("'" + std::string(tok[k]) + "' does not fit its integer field (" +
                     std::string(1, type) + std::to_string(size) + ")");
      }
    }
    ++rows;
    ++line_no;
  }
  if (rows < h.points)
    return Status::Invalid(path + ": the header promises " + std::to_string(h.points) +
                           " points, the ascii data holds only " + std::to_string(rows));
  // Rows beyond POINTS would be dropped by PCL without a word: the header and the data
  // disagree. Blank lines (a trailing newline) are no rows.
  for (std::size_t at = pos; at < bytes.size();) {
    const std::size_t eol = bytes.find('\n', at);
    const std::size_t end = eol == std::string::npos ? bytes.size() : eol;
    if (!split_whitespace(std::string_view(bytes.data() + at, end - at)).empty())
      return Status::Invalid(path + ": line " + std::to_string(line_no) +
                             ": a row beyond the header's POINTS " + std::to_string(h.points) +
                             " (the data holds more rows than the header says)");
    ++line_no;
    at = eol == std::string::npos ? bytes.size() : eol + 1;
  }
  return Status::Ok();
}

// Walks a binary_compressed LZF stream (liblzf's format, which PCL's lzfDecompress reads) without
// writing it out, so that a corrupt stream gets a precise message and never reaches PCL.
Status check_lzf(const std::string& path, const unsigned char* in, std::uint32_t in_len,
                 std::uint64_t expected) {
  std::uint64_t out = 0;
  std::uint32_t i = 0;
  auto corrupt = [&](const std::string& what) {
    return Status::Invalid(path + ": the binary_compressed LZF stream is corrupt at byte " +
                           std::to_string(i) + " of " + std::to_string(in_len) + ": " + what);
  };
  while (i < in_len) {
    const std::uint32_t ctrl = in[i++];
    if (ctrl < 32) {
      const std::uint32_t run = ctrl + 1;
      if (run > in_len - i)
        return corrupt("a literal run of " + std::to_string(run) +
                       " bytes passes the end of the stream");
      out += run;
      i += run;
    } else {
      std::uint32_t len = ctrl >> 5;
      if (i >= in_len) return corrupt("a back-reference is cut off");
      if (len == 7) {
        len += in[i++];
        if (i >= in_len) return corrupt("a back-reference is cut off");
      }
      const std::uint64_t distance = ((ctrl & 0x1fu) << 8) + 1u + in[i++];
      if (distance > out) return corrupt("a back-reference points before the start of the data");
      out += len + 2;
    }
    if (out > expected) break;
  }
  if (out != expected)
    return Status::Invalid(path + ": the binary_compressed LZF stream decompresses to " +
                           std::string(out > expected ? "more than " : "") +
                           std::to_string(out > expected ? expected : out) +
                           " bytes, its size word promises " + std::to_string(expected));
  return Status::Ok();
}

Status check_binary_body(const std::string& path, const PcdHeader& h, const std::string& bytes,
                         std::uint64_t point_size) {
  const std::uint64_t avail = bytes.size() - h.data_offset;
  // PCL's header reader takes a line of the data that starts with COLUMNS as a header line and
  // then reads past its buffers (a 241-byte file found by fuzz_pcd crashed it): refused here,
  // at the cost of a binary file whose bytes happen to spell it.
  const std::string_view body(bytes.data() + h.data_offset, avail);
  if (body.rfind("COLUMNS", 0) == 0 || body.find("\nCOLUMNS") != std::string_view::npos)
    return Status::Invalid(path + ": the binary data holds a line that starts with COLUMNS, " +
                           "which PCL's reader would take for a header line");
  if (h.data == "binary") {
    if (h.points > avail / point_size || h.points * point_size > avail)
      return Status::Invalid(path + ": the header promises " + std::to_string(h.points) +
                             " points of " + std::to_string(point_size) + " bytes, but only " +
                             std::to_string(avail) + " bytes of data follow");
    // No tolerance the other way either: extra bytes mean a wrong SIZE, COUNT or POINTS, and
    // PCL would read shifted records without a word.
    if (h.points * point_size != avail)
      return Status::Invalid(path + ": " + std::to_string(avail - h.points * point_size) +
                             " bytes follow the " + std::to_string(h.points) + " points of " +
                             std::to_string(point_size) +
                             " bytes the header declares (the binary data is longer than its "
                             "header says)");
    return Status::Ok();
  }
  // binary_compressed: two uint32 size words, then the LZF stream.
  if (avail < 8) return Status::Invalid(path + ": binary_compressed data lacks its two size words");
  std::uint32_t compressed = 0, uncompressed = 0;
  std::memcpy(&compressed, bytes.data() + h.data_offset, 4);
  std::memcpy(&uncompressed, bytes.data() + h.data_offset + 4, 4);
  if (h.points > std::numeric_limits<std::uint32_t>::max() / point_size ||
      uncompressed != h.points * point_size)
    return Status::Invalid(path + ": binary_compressed size word says " +
                           std::to_string(uncompressed) + " bytes uncompressed, the header needs " +
                           std::to_string(h.points) + " x " + std::to_string(point_size));
  if (compressed == 0 || compressed > avail - 8)
    return Status::Invalid(path + ": binary_compressed size word says " +
                           std::to_string(compressed) + " compressed bytes, the file holds " +
                           std::to_string(avail - 8));
  // Bytes after the stream are allowed: its size words frame it (nothing can shift), and PCL's
  // own writer leaves a few kilobytes of padding there.
  return check_lzf(path, reinterpret_cast<const unsigned char*>(bytes.data() + h.data_offset + 8),
                   compressed, uncompressed);
}

/// PCL's field type code (pcl::PCLPointField) of a PCD TYPE and SIZE that check_header passed.
std::uint8_t pcl_datatype(char type, std::uint64_t size) {
  if (type == 'F') return size == 8 ? 8 : 7;
  const std::uint8_t by_size = size == 1 ? 1 : size == 2 ? 3 : 5;  // INT8, INT16, INT32
  return type == 'U' ? static_cast<std::uint8_t>(by_size + 1) : by_size;
}

/// The table of a `binary` body that check_binary_body passed, read here and not by PCL: the
/// records are the file's bytes, one of `point_size` per point, fields in header order. (PCL's
/// reader crashed on bodies our checks accept, e.g. regressions/pcd/binary-body-*.pcd.)
PclTable binary_table(const PcdHeader& h, const std::string& bytes, std::uint64_t point_size) {
  PclTable t;
  std::uint64_t offset = 0;
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    t.fields.push_back({h.fields[i], static_cast<std::uint32_t>(offset),
                        pcl_datatype(h.types[i], h.sizes[i]),
                        static_cast<std::uint32_t>(h.counts[i])});
    offset += h.sizes[i] * h.counts[i];
  }
  t.point_step = static_cast<std::uint32_t>(point_size);
  t.points = h.points;
  t.data.assign(bytes.begin() + static_cast<std::ptrdiff_t>(h.data_offset), bytes.end());
  return t;
}

}  // namespace

Result<RawCloud> read_pcd(const std::string& path, const std::string& bytes) {
  auto hr = parse_header(path, bytes);
  if (!hr.ok()) return hr.status();
  PcdHeader& h = *hr;
  std::uint64_t point_size = 0;
  if (auto s = check_header(path, h, point_size); !s.ok()) return s;
  RawCloud raw;
  raw.path = path;
  raw.format = Format::kPcd;
  raw.encoding = h.data;
  if (h.points == 0) return raw;  // PCL crashes on an empty PCD; clean() reports it
  Status body = h.data == "ascii" ? check_ascii_body(path, h, bytes)
                                  : check_binary_body(path, h, bytes, point_size);
  if (!body.ok()) return body;
  auto table = h.data == "binary" ? Result<PclTable>(binary_table(h, bytes, point_size))
                                  : pcl_load_pcd(path);
  if (!table.ok()) return table.status();
  if (table->points != h.points)
    return Status::Invalid(path + ": PCL read " + std::to_string(table->points) +
                           " points where the header promises " + std::to_string(h.points));
  if (auto s = extract_xyz(path, *table, raw); !s.ok()) return s;
  return raw;
}

}  // namespace scantour::cloud::detail
