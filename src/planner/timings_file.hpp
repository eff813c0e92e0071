#pragma once
// timings.json, the one output that differs between two identical runs (plan, revisit): the
// overwrite rule it follows (private to the planner layer). The rule lives with the writer:
// io::OutputSet::add_timings applies it; write_plan uses that. This forward stays only until
// revisit_study.cpp writes its timings.json through add_timings too.

#include <string>

#include "scantour/io/files.hpp"

namespace scantour::planner {

/// io::timings_rule: `ow`, except that a timings file scantour wrote itself may be replaced.
inline io::Overwrite timings_overwrite(const std::string& path, const std::string& bytes,
                                       io::Overwrite ow) {
  return io::timings_rule(path, bytes, ow);
}

}  // namespace scantour::planner
