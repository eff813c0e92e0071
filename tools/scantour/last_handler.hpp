#pragma once
// The last handler of the scantour command: no exception leaves main. Commands report bad
// input as a Status, so an exception that escapes one is a bug of scantour; it is reported as
// "scantour: error: internal: WHAT" (and as JSON on stdout under --json) with exit code 1.
// Header-only and free of CLI11 so that a unit test can drive it (tests/unit/test_cli.cpp).

#include <exception>
#include <functional>
#include <new>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "scantour/core/text.hpp"

namespace scantour::cli {

/// Prints the report of an exception that escaped a command: "scantour: error: internal: WHAT
/// (please report this as a bug)" on `err` and, when `json`, {"error": {"kind": "internal",
/// "message": ...}} on `out`; WHAT through safe_text. Returns 1 (kExitError).
inline int report_internal(const std::string& what, bool json, std::ostream& out,
                           std::ostream& err) {
  const std::string message = "internal: " + safe_text(what) + " (please report this as a bug)";
  if (json)
    out << json_text(nlohmann::json{{"error", {{"kind", "internal"}, {"message", message}}}}, 2)
        << "\n";
  err << "scantour: error: " << message << "\n";
  return 1;
}

/// Runs `command` and returns its exit code; an exception that leaves it is reported by
/// report_internal (a bad_alloc as running out of memory) and gives 1. `json` is read when the
/// report is made (the command may set it while it parses its options). Never throws, unless
/// writing the report to the streams does.
inline int run_guarded(const std::function<int()>& command, const bool& json, std::ostream& out,
                       std::ostream& err) {
  try {
    return command();
  } catch (const std::bad_alloc&) {
    return report_internal(
        "out of memory (std::bad_alloc); scantour checks its inputs' sizes, so this should "
        "not happen with a small input",
        json, out, err);
  } catch (const std::exception& e) {
    return report_internal(e.what(), json, out, err);
  } catch (...) {
    return report_internal("an exception of unknown type", json, out, err);
  }
}

}  // namespace scantour::cli
