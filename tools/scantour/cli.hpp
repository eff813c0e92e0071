#pragma once
// Shared by the subcommands of the scantour command.

#include <CLI/CLI.hpp>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "scantour/core/status.hpp"

namespace scantour::cli {

enum ExitCode : int { kExitOk = 0, kExitError = 1, kExitUsage = 2, kExitPartial = 3 };

struct GlobalOptions {
  bool quiet = false;
  bool json = false;
};

/// Prints "scantour: error: MESSAGE" on stderr (or a JSON object on stdout with --json).
inline void report_error(const GlobalOptions& g, const Status& s) {
  if (g.json) {
    std::cout << nlohmann::json{{"error",
                                 {{"kind", to_string(s.code())}, {"message", s.message()}}}}
                     .dump(2)
              << "\n";
  }
  std::cerr << "scantour: error: " << s.message() << "\n";
}

/// A subcommand registers its options on `app` and returns the function that runs it.
using Runner = std::function<int()>;
Runner add_info(CLI::App& app, const GlobalOptions& g);
Runner add_dataset(CLI::App& app, const GlobalOptions& g);
Runner add_map(CLI::App& app, const GlobalOptions& g);
Runner add_path(CLI::App& app, const GlobalOptions& g);
Runner add_solve(CLI::App& app, const GlobalOptions& g);
Runner add_plan(CLI::App& app, const GlobalOptions& g);
Runner add_bench(CLI::App& app, const GlobalOptions& g);
Runner add_revisit(CLI::App& app, const GlobalOptions& g);

}  // namespace scantour::cli
