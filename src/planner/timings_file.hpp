#pragma once
// timings.json, the one output that differs between two identical runs (plan, revisit): the
// overwrite rule it follows (private to the planner layer).

#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "scantour/io/files.hpp"

namespace scantour::planner {

/// True when `a` and `b` have the same shape: objects with the same keys, arrays of the same
/// length, element by element of the same shape; numbers match numbers of any value, other
/// scalars match their own type.
inline bool same_json_shape(const nlohmann::json& a, const nlohmann::json& b) {
  if (a.is_number() && b.is_number()) return true;
  if (a.type() != b.type()) return false;
  if (a.is_object()) {
    if (a.size() != b.size()) return false;
    for (auto it = a.begin(); it != a.end(); ++it) {
      const auto other = b.find(it.key());
      if (other == b.end() || !same_json_shape(it.value(), *other)) return false;
    }
    return true;
  }
  if (a.is_array()) {
    if (a.size() != b.size()) return false;
    for (std::size_t k = 0; k < a.size(); ++k)
      if (!same_json_shape(a[k], b[k])) return false;
    return true;
  }
  return a.is_string() || a.is_boolean() || a.is_null();
}

/// The overwrite rule for writing `bytes` to the timings file `path`: `ow` (the rule of every
/// other output), except that a timings file scantour wrote itself (a regular file up to 1 MB
/// holding JSON of the same shape as `bytes`: the same keys, numbers where `bytes` has numbers)
/// may be replaced without --overwrite, so that an identical run into the same folder goes
/// through. A user's own timings.json, anything else, stays unless --overwrite is given.
inline io::Overwrite timings_overwrite(const std::string& path, const std::string& bytes,
                                       io::Overwrite ow) {
  if (ow == io::Overwrite::kYes) return ow;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return ow;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size > (1u << 20)) return ow;
  std::ifstream in(path, std::ios::binary);
  const std::string old((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto was = nlohmann::json::parse(old, nullptr, false);
  const auto now = nlohmann::json::parse(bytes, nullptr, false);
  if (was.is_discarded() || now.is_discarded() || !now.is_object()) return ow;
  return same_json_shape(was, now) ? io::Overwrite::kYes : ow;
}

}  // namespace scantour::planner
