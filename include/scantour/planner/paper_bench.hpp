#pragma once
// The counterpart of Gehrung et al.'s Tables 1 and 2 and Figure 3: on the cross-room and
// nine-rooms scenes, the paper's method, ours, and the exhaustive search (ground truth).

#include <string>

#include "scantour/core/status.hpp"

namespace scantour::planner {

struct PaperBenchOptions {
  /// Where cross-room.ply, nine-rooms.ply and their scenarios live; empty: the scenes are
  /// generated in memory (synthetic::cross_room, nine_rooms: the same points as the bundled
  /// files), so that the benchmark runs from any folder.
  std::string datasets_dir;
  std::string out_dir;  ///< results JSON and pictures; empty: print only
  /// Replace paper_bench.json and the pictures when they exist (else such a file is an error,
  /// checked before any work).
  bool overwrite = false;
  double exhaustive_seconds = 120.0;
  bool histogram = true;  ///< also enumerate every valid tour (no pruning) for Figure 3
  double histogram_seconds = 120.0;
};

/// Runs the study, prints the tables on stdout, writes paper_bench.json and the pictures.
Status run_paper_bench(const PaperBenchOptions& options);

}  // namespace scantour::planner
